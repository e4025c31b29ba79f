// Random numbers for Monte Carlo studies: a counter-based engine and our own distributions.
//
// Engine: Philox4x32-10 (Salmon, Moraes, Dror, Shaw, "Parallel random numbers: as easy as
// 1, 2, 3", SC'11; reference implementation Random123 1.14, philox.h). One call maps a
// 128-bit counter and a 64-bit key through ten rounds of
//   (c0, c1, c2, c3) -> (hi(M1*c2) ^ c1 ^ k0, lo(M1*c2), hi(M0*c0) ^ c3 ^ k1, lo(M0*c0))
// with M0 = 0xD2511F53, M1 = 0xCD9E8D57, and the key bumped by the Weyl constants
// (0x9E3779B9, 0xBB67AE85) between rounds. It is a bijection of the counter for each key and
// passes BigCrush; being stateless, the numbers of any (sample, path, draw) are computed
// directly, with no sequential state shared between threads or MPI ranks.
//
// Streams: a Stream is identified by (master seed, stream id, sample index). The key is the
// 64-bit master seed; the counter is (block, stream id, index lo, index hi), where `block`
// counts the 4-word blocks drawn so far. So sample i's numbers depend only on
// (master seed, i) — bit-identical on any thread or rank count and after a resume — and the
// stream id (a hash of a dispersion's path, see StreamId) keeps each dispersion's numbers
// unchanged when other dispersions are added to or removed from a study.
//
// Distributions (never std:: distributions, whose algorithms differ between standard
// libraries):
// * uniform [0,1): the top 53 bits of a 64-bit word (two engine words) times 2^-53;
// * standard normal: inverse CDF by Wichura's AS241 (PPND16, Applied Statistics 37(3),
//   1988, 477-484), relative accuracy about 1e-16, applied to an open-interval uniform
//   (k + 1/2) 2^-53. Chosen over Box–Muller because it takes exactly one uniform per normal
//   (draw k of a stream is normal k, so no cached second value), it is monotone (quantile
//   k of the uniforms is quantile k of the normals), and its central region |u - 1/2| ≤
//   0.425 (85 % of draws) is a rational function evaluated with + - * / only, bit-identical
//   on any IEEE-754 machine; the tails use log and sqrt, which are correctly rounded in
//   glibc. (random.cc is compiled with -ffp-contract=off so that FMA contraction cannot
//   change the last bit between builds for different instruction sets.)
// * truncated normal: redraw until inside [lower, upper] (never clip: clipping piles
//   probability on the bounds), up to a redraw limit, past which a SamplingError is thrown;
// * discrete choice with weights: inverse of the cumulative weights;
// * multivariate normal: x = mean + L z with L L^T = Σ (optimize/dispersion.h factors Σ).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sepsim::optimize {

/// A sampling failure (e.g. a truncated normal that exceeded its redraw limit). The batch
/// runner records it as the sample's failure reason.
class SamplingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Philox4x32-10 block function: the 4 output words for `counter` under `key`.
std::array<uint32_t, 4> Philox4x32_10(const std::array<uint32_t, 4>& counter,
                                      const std::array<uint32_t, 2>& key);

/// 32-bit stream id of a name (FNV-1a, 32 bits): fixed forever, documented here so that a
/// study written today replays with a future version.
uint32_t StreamId(const std::string& name);

/// The random numbers of one (master seed, stream id, sample index). Cheap to construct
/// (no state beyond a 4-word buffer); not shared between threads.
class Stream {
 public:
  Stream(uint64_t master_seed, uint32_t stream_id, uint64_t sample_index);

  /// Next 32-bit engine word.
  uint32_t NextUint32();
  /// Next 64-bit word: (word_k << 32) | word_{k+1}.
  uint64_t NextUint64();
  /// Uniform on [0, 1): top 53 bits of NextUint64() times 2^-53.
  double Uniform();
  /// Uniform on the open interval (0, 1): (k + 1/2) 2^-53 with k the top 53 bits.
  double UniformOpen();
  /// Uniform on [a, b): a + (b - a) Uniform(). @pre a ≤ b.
  double Uniform(double a, double b);
  /// Standard normal: InverseNormalCdf(UniformOpen()), one uniform per normal.
  double Normal();
  /// Normal with mean `mean` and standard deviation `sigma` (same unit as mean).
  double Normal(double mean, double sigma);
  /// Normal conditioned on [lower, upper] by redraw. @param max_redraws draws allowed
  /// after the first. @throws SamplingError when all draws fall outside.
  double TruncatedNormal(double mean, double sigma, double lower, double upper,
                         int max_redraws);
  /// Index in [0, weights.size()) chosen with probability weights[k] / Σ weights.
  /// @pre weights non-negative with a positive sum (checked: std::invalid_argument).
  size_t Discrete(const std::vector<double>& weights);

  /// Number of 32-bit words consumed so far (for tests and diagnostics).
  uint64_t words_used() const { return words_used_; }

 private:
  std::array<uint32_t, 2> key_;
  std::array<uint32_t, 4> counter_;  ///< (block, stream id, index lo, index hi)
  std::array<uint32_t, 4> buffer_{};
  int next_ = 4;  ///< next unused word of buffer_; 4 = empty
  uint64_t words_used_ = 0;
};

/// Φ^-1(p), the standard normal quantile, by Wichura's AS241 PPND16 (relative error about
/// 1e-16). @pre 0 < p < 1; returns ∓infinity at p = 0 or 1 and NaN outside [0, 1].
double InverseNormalCdf(double p);

/// Φ(x), the standard normal CDF, as erfc(-x/√2)/2 (used for acceptance probabilities of
/// truncated normals and for the KS tests).
double NormalCdf(double x);

}  // namespace sepsim::optimize
