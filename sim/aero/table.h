// Gridded N-D tables: multilinear and smooth (C¹ cubic Hermite) interpolation over T.
//
// A table has d axes (any d ≤ kMaxTableAxes), each with strictly increasing
// breakpoints x_k[0] < … < x_k[n_k − 1], and values stored row-major with the LAST axis
// changing fastest (the DAVE-ML convention): index = ((i_0 n_1 + i_1) n_2 + i_2) ….
//
// Cell lookup is value-based (ValueOf(x)), so a Jet takes the cell of its value; the
// derivatives flow through the interpolation weights, which are functions of T.
//   * Multilinear: on the cell [x_i, x_{i+1}], t = (x − x_i)/(x_{i+1} − x_i) and the value
//     is Σ over the 2^d corners of Π_k w_k with w = (1 − t, t). Exact for functions that
//     are linear in each variable (multilinear). At a breakpoint x = x_i the cell to the
//     right is used, so the derivative there is the one-sided (right) slope; at the last
//     breakpoint it is the left slope.
//   * Cubic: per axis the cubic Hermite basis h00, h10, h01, h11 on the cell, with node
//     slopes m_i from Lagrange polynomials through 4 nodes: the mean of the derivatives of
//     the cubics through nodes (i−2…i+1) and (i−1…i+2) where both exist, else the one that
//     exists (one-sided at the ends); 3 nodes: quadratic, 2 nodes: linear. Each slope is a
//     fixed linear combination of node values (weights precomputed from the breakpoints),
//     so the interpolant is C¹ in x, exact at nodes, and reproduces any function that is a
//     cubic polynomial in each variable exactly (tensor product). Not monotone-preserving.
//     (Ceres' CubicInterpolator is Catmull-Rom on a unit grid, exact only for quadratics;
//     this scheme accepts non-uniform breakpoints.)
//
// Out of range, per table (never silent):
//   * kClamp: the input is clamped to [x_0, x_{n−1}] (derivative zero beyond), and a
//     warning naming the table, axis and value is logged ONCE per table via glog.
//   * kError: Evaluate returns a TableStatus with ok = false naming the axis and value.
// An axis may also be marked `extrapolate` (DAVE-ML extrapolate="min|max|both"): the end
// cell's interpolant is then continued beyond the breakpoints on that axis.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

inline constexpr int kMaxTableAxes = 8;

enum class TableInterpolation { kLinear, kCubic };
enum class TableOutOfRange { kClamp, kError };

struct TableAxis {
  std::string name;                 ///< e.g. "alpha"
  std::string units;                ///< e.g. "deg" (informative; callers convert)
  std::vector<double> breakpoints;  ///< strictly increasing, at least 1
  bool extrapolate_below = false;   ///< continue the first cell below x_0 (DAVE-ML)
  bool extrapolate_above = false;   ///< continue the last cell above x_{n−1}
};

/// Result of a lookup; on error, the first axis that was out of range and its value.
struct TableStatus {
  bool ok = true;
  int axis = -1;
  double value = 0.0;
  double lo = 0.0, hi = 0.0;  ///< the axis range
  std::string Message(const std::string& table_name, const std::vector<TableAxis>& axes) const;
};

/// Where an input lies on one axis: the nodes first … first + count − 1 it weighs and
/// their weights (GriddedTable::LocateAxis). Tables whose axis has the same breakpoints
/// and interpolation share it, so a caller evaluating many tables of one input (DAVE-ML
/// models: the HL-20 has 193 tables of Mach) locates the input once (GriddedTable::Combine).
template <typename T>
struct TableAxisWeights {
  static constexpr int kMaxNodes = 6;  ///< cubic: cell nodes plus the slope stencils
  int first = 0;
  int count = 0;
  std::array<T, kMaxNodes> w;
};

/// An immutable N-D table. Build with Create (validates), evaluate with Evaluate<T>.
class GriddedTable {
 public:
  GriddedTable() = default;

  /// @param axes   d ≥ 1 axes with strictly increasing breakpoints
  /// @param values Π n_k values, row-major, last axis fastest
  /// @throws std::invalid_argument naming the table and the offending axis / size
  static GriddedTable Create(std::string name, std::vector<TableAxis> axes,
                             std::vector<double> values, TableInterpolation interpolation,
                             TableOutOfRange out_of_range);

  /// Interpolated value at x (d values, each in the axis' own units).
  /// @tparam T double or Jet8
  /// @param x pointer to d inputs
  /// @param y the value (left unchanged when the status is an error)
  template <typename T>
  TableStatus Evaluate(const T* x, T* y) const { return EvaluateValues(x, values_.data(), y); }

  /// As Evaluate, with the node values given by the caller (same count and
  /// order as values()), so that table values can be parameters (Jets): the result is
  /// linear in the values, y = Σ_j w_j(x) values[j], with the weights of this table.
  /// @tparam V double or T
  template <typename T, typename V>
  TableStatus EvaluateValues(const T* x, const V* values, T* y) const;

  /// The first half of EvaluateValues: the weights of input x on axis k (range policy
  /// applied; a non-finite x or, with kError, an x out of range is a failed status).
  template <typename T>
  TableStatus LocateAxis(int k, const T& x, TableAxisWeights<T>* out) const;
  /// The second half: Σ over the node box of Π_k w_k · values (axes[k] for axis k, as
  /// LocateAxis made them for THIS table's axis k or one with equal breakpoints and
  /// interpolation). Evaluate ≡ LocateAxis on every axis, then Combine, bit for bit.
  template <typename T, typename V>
  T Combine(const TableAxisWeights<T>* const* axes, const V* values) const;

  const std::string& name() const { return name_; }
  const std::vector<TableAxis>& axes() const { return axes_; }
  const std::vector<double>& values() const { return values_; }
  int dimension() const { return static_cast<int>(axes_.size()); }
  TableInterpolation interpolation() const { return interpolation_; }
  TableOutOfRange out_of_range() const { return out_of_range_; }
  /// True once a clamp warning has been logged for this table.
  bool warned() const { return warned_ && warned_->load(); }

 private:
  // Node slope m_i = Σ_j slope_w[i][j] y_{slope_first[i] + j} (cubic option), per axis.
  struct SlopeStencil {
    int first = 0;
    int count = 0;
    std::array<double, 5> w{};
  };
  std::string name_;
  std::vector<TableAxis> axes_;
  std::vector<double> values_;
  std::vector<int> strides_;
  std::vector<std::vector<SlopeStencil>> slopes_;  ///< per axis, per node
  TableInterpolation interpolation_ = TableInterpolation::kLinear;
  TableOutOfRange out_of_range_ = TableOutOfRange::kClamp;
  std::shared_ptr<std::atomic<bool>> warned_;  ///< shared: copies warn once together
};

#define SEPSIM_DECLARE_TABLE(T)                                                              \
  extern template TableStatus GriddedTable::LocateAxis(int, const T&, TableAxisWeights<T>*) const; \
  extern template T GriddedTable::Combine(const TableAxisWeights<T>* const*, const double*) const; \
  extern template TableStatus GriddedTable::EvaluateValues(const T*, const double*, T*) const;
// Jet lookups at Jet-valued nodes (tables whose values are parameters).
#define SEPSIM_DECLARE_TABLE_JET_VALUES(T)                                                    \
  extern template T GriddedTable::Combine(const TableAxisWeights<T>* const*, const T*) const; \
  extern template TableStatus GriddedTable::EvaluateValues(const T*, const T*, T*) const;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_TABLE)
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DECLARE_TABLE_JET_VALUES)
#undef SEPSIM_DECLARE_TABLE
#undef SEPSIM_DECLARE_TABLE_JET_VALUES

/// Parse "linear"/"cubic" and "clamp"/"error"; false on an unknown word.
bool ParseInterpolation(const std::string& word, TableInterpolation* out);
bool ParseOutOfRange(const std::string& word, TableOutOfRange* out);
const char* ToString(TableInterpolation i);
const char* ToString(TableOutOfRange o);

/// Several dependent variables on one grid (one file of our table format, TABLES.md),
/// with the provenance written in the file.
struct TableSet {
  std::string name;
  std::string description;
  std::vector<std::pair<std::string, std::string>> provenance;  ///< key, text (ordered)
  std::vector<TableAxis> axes;
  TableInterpolation interpolation = TableInterpolation::kLinear;
  TableOutOfRange out_of_range = TableOutOfRange::kClamp;
  struct Output {
    std::string name;   ///< e.g. "CL"
    std::string units;  ///< e.g. "nd"
    GriddedTable table;
  };
  std::vector<Output> outputs;
  /// [m] reference lengths the damping outputs (Clp, Clr, Cnp, Cnr, Cmq) are normalised by:
  /// per p·span/2V, q·chord/2V. 0: the body's reference span and chord.
  double damping_span = 0.0, damping_chord = 0.0;
  /// Index of an output by name, −1 if absent.
  int FindOutput(const std::string& output_name) const;
  /// Index of an axis by name, −1 if absent.
  int FindAxis(const std::string& axis_name) const;
};

}  // namespace sepsim::sim
