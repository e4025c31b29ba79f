// The ILLUSTRATIVE interference tables (data/aero/interference_illustrative.yaml,
// data/aero/interference_lgbb_illustrative.yaml) against the hand values of the slender-body
// estimate they are made from (sim/aero/TABLES.md, scripts/make_interference_illustrative.py):
// in O's near field a closed body B feels a pure Munk couple
//   ΔCm = 1/(π ρ S c̄) ∫ S_B(x) S_O′(stagger + x) dx,   ΔCN = 0,
// which is +π R_B² R_O²/(S c̄ ρ) when B's cylinder spans O's whole nose cap (B ahead, its nose
// turns away from O), −π R_B² R_O²/(S c̄ ρ) over O's whole tail cap (B aft), 0 for equal
// capsules level with each other and 0 without axial overlap. Lengths in L.
//
// Tolerance 5e-6 relative: the file prints 6 significant digits (≤ 5e-6 relative) and the
// checked nodes are grid nodes, so no interpolation error enters.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io/aero_table_file.h"

namespace sepsim {
namespace {

struct Geometry {
  const char* file;
  double R_O, R_B, S, c;  // [L], [L], [L²], [L]
};

double At(const sim::TableSet& set, const char* out, double stagger, double dz) {
  const int k = set.FindOutput(out);
  EXPECT_GE(k, 0) << out;
  double x[2] = {0.0, 0.0};
  for (size_t a = 0; a < set.axes.size(); ++a) x[a] = set.axes[a].name == "stagger" ? stagger : dz;
  double v = 0.0;
  EXPECT_TRUE(set.outputs[k].table.Evaluate(x, &v).ok);
  return v;
}

TEST(InterferenceEstimate, TablesEqualTheSlenderBodyHandValues) {
  const Geometry geometries[] = {
      // The first paper's 110 ft cluster: core capsule R 8 ft, auxiliary 6.5 ft, S 4346 ft², c̄ 110 ft.
      {"interference_illustrative.yaml", 8.0 / 110.0, 6.5 / 110.0, 4346.0 / (110.0 * 110.0), 1.0},
      // The LGBB pair: capsules of R 12 ft over 260.1 ft, S 24,300 ft², c̄ 260.1 ft.
      {"interference_lgbb_illustrative.yaml", 12.0 / 260.1, 12.0 / 260.1, 24300.0 / (260.1 * 260.1), 1.0}};
  for (const Geometry& g : geometries) {
    const sim::TableSet set =
        io::ReadAeroTableFile(std::string(SEPSIM_SOURCE_DIR) + "/data/aero/" + g.file);
    ASSERT_EQ(set.axes.size(), 2u) << g.file;
    EXPECT_LT(set.FindOutput("dCN"), 0) << "a closed body has no slender-body normal force";
    for (double dz : {-0.14, -0.5, -2.1}) {
      const double rho = -dz;
      const double hand = M_PI * g.R_B * g.R_B * g.R_O * g.R_O / (g.S * g.c * rho);
      // B 0.3 L ahead: its cylinder over O's nose cap, O's tail cap behind B.
      EXPECT_NEAR(At(set, "dCm", -0.3, dz), hand, 5e-6 * hand) << g.file << " dz " << dz;
      // B 0.3 L aft: its cylinder over O's tail cap, O's nose cap ahead of B.
      EXPECT_NEAR(At(set, "dCm", 0.3, dz), -hand, 5e-6 * hand) << g.file << " dz " << dz;
      // Level, equal capsules: the two caps cancel.
      EXPECT_NEAR(At(set, "dCm", 0.0, dz), 0.0, 5e-6 * hand) << g.file;
      // No axial overlap (B a full length aft or ahead).
      EXPECT_EQ(At(set, "dCm", 1.05, dz), 0.0) << g.file;
      EXPECT_EQ(At(set, "dCm", -1.05, dz), 0.0) << g.file;
    }
  }
}

}  // namespace
}  // namespace sepsim
