#include "sim/environment/atmosphere.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

#include "testing/environment_util.h"

namespace sepsim::sim {
namespace {

using testing::CentralDifference;
using testing::CsvTable;
using testing::HalfUnitInLastDigit;
using testing::OneSidedDifference;
using testing::ReadCsv;
using testing::Seed;

constexpr double kR0 = 6356766.0;  // [m] the standard's r0, for H → Z in the tests
double GeometricFromGeopotential(double h) { return kR0 * h / (kR0 - h); }
constexpr double kPdasEarthRadius = 6369.0e3;  // [m] PDAS atmos program's REARTH

// Scores one column of a reference table: every entry must satisfy
//   |model − table| ≤ units · (half a unit in its last printed digit) + rel · |table|,
// where `units` = 1 for a correctly rounded table (its entries are at most half a unit
// from the exact value) and `rel` is a documented systematic difference of the table's
// generator (0 when none); 1e-12 relative covers our own round-off. The log prints the
// worst ratio to the tolerance and the worst relative error.
struct Score {
  Score(std::string n, double units_in = 1.0, double rel_in = 0.0)
      : name(std::move(n)), units(units_in), rel(rel_in) {}
  std::string name;
  double units;
  double rel;
  double worst = 0.0;
  double worst_rel = 0.0;
  std::string where;
  void Add(double model, const std::string& printed, const std::string& row) {
    const double ref = std::stod(printed);
    const double tol = units * HalfUnitInLastDigit(printed) + std::max(rel, 1e-12) * std::abs(ref);
    const double ratio = std::abs(model - ref) / tol;
    EXPECT_LE(ratio, 1.0) << name << " at " << row << ": model " << model << ", table " << printed
                          << " (tolerance " << tol << ")";
    if (ratio > worst) {
      worst = ratio;
      where = row;
    }
    worst_rel = std::max(worst_rel, std::abs(model / ref - 1.0));
  }
  ~Score() {
    std::printf("  %-16s max rel. err %.2e; worst %.2f of tolerance (at %s)\n", name.c_str(),
                worst_rel, worst, where.c_str());
  }
};

std::string DataFile(const std::string& name) {
  return testing::SharedDataDir() + "/atmosphere/" + name;
}

#define SKIP_WITHOUT_SHARED_DATA() \
  if (!testing::SharedDataPresent()) GTEST_SKIP() << "reference data ../shared/data absent"

// airinnova/ambiance tests/table_data.py: U.S. Standard Atmosphere 1976 Table I rows.
// A row was tabulated either at a round geometric altitude Z or at a round geopotential
// altitude H (the other column then rounded to 1 m): the round one is the argument,
// because a 0.05 m error in Z would move p by more than its last digit.
// Tolerances: Z→H, T: half a unit of the last digit (rounded table). p and ρ: the
// transcription carries 6 digits but its generator differs from the standard's equations
// by up to 1.0e-5 relative, growing with altitude (32 km': 868.014 Pa against 868.0187 from
// the equations, 868.02 in the 5-digit published Table I and 868.01868 in the layer-base
// recomputation, which agrees with this model to 8 digits): 1.5e-5 relative is added.
// a: one unit of the last digit (295.0696 m/s is printed 295.069: truncated, not rounded).
TEST(Us1976Test, MatchesAmbianceTableIEveryRow) {
  SKIP_WITHOUT_SHARED_DATA();
  const CsvTable table = ReadCsv(DataFile("ussa1976_reference_table_ambiance.csv"));
  ASSERT_EQ(table.rows.size(), 21u);
  Score h{"ambiance H"}, t{"ambiance T"}, p{"ambiance p", 1.0, 1.5e-5},
      rho{"ambiance rho", 1.0, 1.5e-5}, a{"ambiance a", 2.0};
  for (const auto& row : table.rows) {
    const double z_printed = std::stod(row.at("z_m"));
    const double h_printed = std::stod(row.at("H_m"));
    const bool z_round = std::fmod(std::abs(z_printed), 500.0) == 0.0;
    const double z = z_round ? z_printed : GeometricFromGeopotential(h_printed);
    bool in_range = false;
    const AtmosphereState<double> s = Us1976(z, Us1976OutOfRange::kClamp, &in_range);
    EXPECT_TRUE(in_range);
    const std::string where = "z = " + row.at("z_m") + " m";
    if (z_round) h.Add(GeopotentialAltitude(z), row.at("H_m"), where);
    t.Add(s.temperature, row.at("T_K"), where);
    p.Add(s.pressure, row.at("p_Pa"), where);
    rho.Add(s.density, row.at("rho_kg_m3"), where);
    a.Add(s.speed_of_sound, row.at("a_m_s"), where);
  }
}

// PDAS 2 km table (Carmichael). That program converts Z to H with an Earth radius of
// 6369.0 km instead of the standard's r0 = 6356.766 km (its atmos source: REARTH=6369.0),
// which shifts H by Z²(1/r0 − 1/6369 km) (2.2 m at 86 km, 4e-4 in p there). The table is
// therefore a function of H_pdas = 6369 km·Z/(6369 km + Z): the test evaluates the
// standard at the Z with that H and then asks for agreement to the printed digits.
// Its theta column is the MOLECULAR-scale temperature ratio
// (its program omits Table 8's M/M0: theta(84 km) = 0.6623 = 190.842/288.15, not the
// kinetic 190.801/288.15 = 0.6622), so theta is compared with T_M/T_0 = (a/a0)².
// Tolerance: half a unit of the last digit plus 1e-5 relative for the program's own
// rounded constants (GMR = 34.163195, 8-digit base pressure ratios; measured 5e-6).
// At 86 km the PDAS H (84854 m') is 1.8 m above the top of the standard's domain: the
// model is asked to extrapolate there (isothermal, continuous at the top).
TEST(Us1976Test, MatchesPdasTwoKmTableEveryRow) {
  SKIP_WITHOUT_SHARED_DATA();
  const CsvTable table = ReadCsv(DataFile("ussa1976_pdas_table_2km_SI.csv"));
  ASSERT_EQ(table.rows.size(), 45u);
  const AtmosphereState<double> s0 = Us1976(0.0);
  Score sigma{"pdas sigma", 1.0, 1e-5}, delta{"pdas delta", 1.0, 1e-5},
      theta{"pdas theta", 1.0, 1e-5}, t{"pdas T", 1.0, 1e-5}, p{"pdas p", 1.0, 1e-5},
      rho{"pdas rho", 1.0, 1e-5}, a{"pdas a", 1.0, 1e-5};
  for (const auto& row : table.rows) {
    const double z_pdas = 1000.0 * std::stod(row.at("alt_km"));
    const double h_pdas = kPdasEarthRadius * z_pdas / (kPdasEarthRadius + z_pdas);
    const AtmosphereState<double> s =
        Us1976(GeometricFromGeopotential(h_pdas), Us1976OutOfRange::kExtrapolate);
    const std::string where = "z = " + row.at("alt_km") + " km";
    sigma.Add(s.density / s0.density, row.at("sigma"), where);
    delta.Add(s.pressure / s0.pressure, row.at("delta"), where);
    const double a_ratio = s.speed_of_sound / s0.speed_of_sound;
    theta.Add(a_ratio * a_ratio, row.at("theta"), where);
    t.Add(s.temperature, row.at("T_K"), where);
    p.Add(s.pressure, row.at("p_Pa"), where);
    rho.Add(s.density, row.at("rho_kg_m3"), where);
    a.Add(s.speed_of_sound, row.at("a_m_s"), where);
  }
}

// COESA.jl test vectors (Table I). Rows above 86 km are outside this model: for them the
// test checks that in_range is false and that clamping returns the 86 km state.
// Tolerance: half a unit of the last digit, except p: one unit, because these vectors
// truncate it (15 km: 12111.8 Pa is given as 1.2111e4; 60 km: 21.9587 as 2.1958e1).
TEST(Us1976Test, MatchesCoesaJlVectorsEveryRow) {
  SKIP_WITHOUT_SHARED_DATA();
  const CsvTable table = ReadCsv(DataFile("coesa_jl_test_vectors.csv"));
  ASSERT_EQ(table.rows.size(), 14u);
  const AtmosphereState<double> top = Us1976(kUs1976MaxAltitude);
  Score t{"coesa T"}, p{"coesa p", 2.0}, rho{"coesa rho"}, a{"coesa a"};
  int outside = 0;
  for (const auto& row : table.rows) {
    const double z = std::stod(row.at("Z_m"));
    bool in_range = true;
    const AtmosphereState<double> s = Us1976(z, Us1976OutOfRange::kClamp, &in_range);
    if (z > kUs1976MaxAltitude) {
      EXPECT_FALSE(in_range) << z;
      EXPECT_EQ(s.density, top.density);
      EXPECT_EQ(s.temperature, top.temperature);
      ++outside;
      continue;
    }
    EXPECT_TRUE(in_range) << z;
    const std::string where = "Z = " + row.at("Z_m") + " m";
    t.Add(s.temperature, row.at("T_K"), where);
    p.Add(s.pressure, row.at("p_Pa"), where);
    rho.Add(s.density, row.at("rho_kg_m3"), where);
    if (!row.at("a_m_s").empty()) a.Add(s.speed_of_sound, row.at("a_m_s"), where);
  }
  EXPECT_EQ(outside, 4);  // 100, 115, 200, 1000 km
}

// Layer bases recomputed from the defining constants (7–8 significant digits). T_K there
// is Table 4's molecular-scale temperature T_M = a² M0 / (γ R*).
// Tolerance: half a unit of the last digit, except p, whose last two printed digits are
// not consistent with the file's own ρ = P M0/(R* T_M): at 71 km' its ρ 6.421099e-5 implies
// p = 3.956420(4) Pa, not 3.9564200; at 84.852 km' ρ 6.957879e-6 implies 0.3733836, not
// 0.3733838 (both as this model computes). p is held to 1e-6 relative (6 digits).
TEST(Us1976Test, MatchesLayerBasesEveryRow) {
  SKIP_WITHOUT_SHARED_DATA();
  const CsvTable table = ReadCsv(DataFile("ussa1976_layer_bases.csv"));
  ASSERT_EQ(table.rows.size(), 8u);
  Score t{"bases T_M"}, p{"bases p", 0.0, 1e-6}, rho{"bases rho"}, a{"bases a"};
  for (const auto& row : table.rows) {
    const double z = GeometricFromGeopotential(std::stod(row.at("H_m")));
    const AtmosphereState<double> s = Us1976(std::min(z, kUs1976MaxAltitude));
    const std::string where = "H = " + row.at("H_m") + " m'";
    const double t_m = s.speed_of_sound * s.speed_of_sound / (1.4 * kAirGasConstant);
    t.Add(t_m, row.at("T_K"), where);
    p.Add(s.pressure, row.at("p_Pa"), where);
    rho.Add(s.density, row.at("rho_kg_m3"), where);
    a.Add(s.speed_of_sound, row.at("a_m_s"), where);
  }
}

// Exact values of the defining constants at sea level, and the Table 8 kinetic
// temperature at 86 km (186.946 K × 0.999579).
TEST(Us1976Test, SeaLevelAndTopAnalytic) {
  const AtmosphereState<double> s = Us1976(0.0);
  EXPECT_DOUBLE_EQ(s.temperature, 288.15);
  EXPECT_DOUBLE_EQ(s.pressure, 101325.0);
  EXPECT_NEAR(s.density, 101325.0 / (kAirGasConstant * 288.15), 1e-15);
  EXPECT_NEAR(s.speed_of_sound, std::sqrt(1.4 * kAirGasConstant * 288.15), 1e-12);
  const AtmosphereState<double> top = Us1976(86000.0);
  const double t_m = top.speed_of_sound * top.speed_of_sound / (1.4 * kAirGasConstant);
  EXPECT_NEAR(top.temperature / t_m, 0.999579, 1e-12);
}

using ScalarFn = std::function<double(double)>;

// The four outputs as scalar functions of Z, and their Jet derivatives at z.
struct Outputs {
  static double Get(const AtmosphereState<double>& s, int k) {
    return k == 0 ? s.density : k == 1 ? s.pressure : k == 2 ? s.temperature : s.speed_of_sound;
  }
  static double Derivative(const AtmosphereState<Jet8>& s, int k) {
    return k == 0   ? s.density.v[0]
           : k == 1 ? s.pressure.v[0]
           : k == 2 ? s.temperature.v[0]
                    : s.speed_of_sound.v[0];
  }
};
const char* const kOutputName[] = {"density", "pressure", "temperature", "speed_of_sound"};

// Tolerance of a step-δ difference of a function varying on a scale L ≥ 5 km: truncation
// ~ (δ/L)² ≈ 4e-8 relative for δ = 1 m, round-off ~ ε L/δ ≈ 1e-12. 1e-6 relative to the
// output's own size per metre leaves margin; the absolute floor 1e-12 |f|/m covers the
// isothermal layers where dT/dZ = 0.
double DerivativeTolerance(double f, double dfdz) {
  return 1e-6 * std::abs(dfdz) + 1e-12 * std::abs(f);
}

TEST(Us1976Test, JetDerivativesMatchCentralDifferencesInsideLayers) {
  const double kStep = 1.0;  // [m]
  for (double z : {-4000.0, 3000.0, 15000.0, 25000.0, 40000.0, 49000.0, 60000.0, 75000.0, 80250.0,
                   83250.0, 85800.0}) {
    const AtmosphereState<Jet8> sj = Us1976(Seed(z));
    for (int k = 0; k < 4; ++k) {
      const ScalarFn f = [k](double x) { return Outputs::Get(Us1976(x), k); };
      const double fd = CentralDifference(f, z, kStep);
      const double jet = Outputs::Derivative(sj, k);
      EXPECT_NEAR(jet, fd, DerivativeTolerance(f(z), fd)) << kOutputName[k] << " at " << z;
      EXPECT_TRUE(IsFiniteScalar(sj.density) && IsFiniteScalar(sj.pressure) &&
                  IsFiniteScalar(sj.temperature) && IsFiniteScalar(sj.speed_of_sound));
    }
  }
}

// At a layer base the value selects the upper layer: the Jet derivative is that layer's
// one-sided derivative (temperature's lapse rate jumps there); just below, the lower
// layer's. Pressure's derivative −ρ g is continuous across the base.
TEST(Us1976Test, JetDerivativesAtLayerBoundaries) {
  const double kStep = 1.0;  // [m]; second-order one-sided differences, same error budget
  for (double h_base : {11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0}) {
    double z_base = GeometricFromGeopotential(h_base);
    while (GeopotentialAltitude(z_base) < h_base) z_base = std::nextafter(z_base, 1e9);
    const double z_below = std::nextafter(z_base, -1e9);
    ASSERT_LT(GeopotentialAltitude(z_below), h_base);
    const AtmosphereState<Jet8> upper = Us1976(Seed(z_base));
    const AtmosphereState<Jet8> lower = Us1976(Seed(z_below));
    for (int k = 0; k < 4; ++k) {
      const ScalarFn f = [k](double x) { return Outputs::Get(Us1976(x), k); };
      const double fd_up = OneSidedDifference(f, z_base, kStep);
      const double fd_down = OneSidedDifference(f, z_below, -kStep);
      EXPECT_NEAR(Outputs::Derivative(upper, k), fd_up, DerivativeTolerance(f(z_base), fd_up))
          << kOutputName[k] << " above " << h_base;
      EXPECT_NEAR(Outputs::Derivative(lower, k), fd_down, DerivativeTolerance(f(z_below), fd_down))
          << kOutputName[k] << " below " << h_base;
    }
    // dp/dZ = −ρ g(Z) on both sides (hydrostatic equation; g = g0 (r0/(r0+Z))²).
    const double g = kStandardGravity * std::pow(kR0 / (kR0 + z_base), 2);
    EXPECT_NEAR(upper.pressure.v[0], -upper.density.a * g, 1e-12 * upper.density.a * g);
    EXPECT_NEAR(lower.pressure.v[0], -lower.density.a * g, 1e-12 * lower.density.a * g);
  }
}

TEST(Us1976Test, OutOfRangePolicies) {
  bool in_range = true;
  const AtmosphereState<Jet8> low = Us1976(Seed(-6000.0), Us1976OutOfRange::kClamp, &in_range);
  EXPECT_FALSE(in_range);
  const AtmosphereState<double> at_min = Us1976(kUs1976MinAltitude);
  EXPECT_EQ(low.density.a, at_min.density);
  EXPECT_EQ(low.density.v[0], 0.0);  // clamped: no altitude sensitivity, and no NaN
  EXPECT_EQ(low.pressure.v[0], 0.0);

  const AtmosphereState<Jet8> high =
      Us1976(Seed(100000.0), Us1976OutOfRange::kExtrapolate, &in_range);
  EXPECT_FALSE(in_range);
  EXPECT_TRUE(IsFiniteScalar(high.density) && IsFiniteScalar(high.pressure));
  // Guard only: isothermal above 86 km gives ρ(100 km) within 4 % of Table I's 5.604e-7.
  EXPECT_NEAR(high.density.a / 5.604e-7, 1.0, 0.04);
  // Continuous at the top of the domain.
  const AtmosphereState<double> top = Us1976(kUs1976MaxAltitude);
  const AtmosphereState<double> above =
      Us1976(std::nextafter(kUs1976MaxAltitude, 1e9), Us1976OutOfRange::kExtrapolate);
  EXPECT_NEAR(above.pressure / top.pressure, 1.0, 1e-12);
  EXPECT_NEAR(above.temperature / top.temperature, 1.0, 1e-12);
  // Below −5 km the first layer continues: T = 288.15 − 6.5e-3 H.
  const AtmosphereState<double> deep = Us1976(-6000.0, Us1976OutOfRange::kExtrapolate);
  EXPECT_NEAR(deep.temperature, 288.15 - 6.5e-3 * GeopotentialAltitude(-6000.0), 1e-10);
  Us1976(50000.0, Us1976OutOfRange::kClamp, &in_range);
  EXPECT_TRUE(in_range);
}

TEST(ExponentialAtmosphereTest, AppendixBModel) {
  ExponentialAtmosphereParams params;
  params.reference_altitude = 10000.0;
  params.reference_density = 0.4;
  const AtmosphereState<double> s0 = ExponentialAtmosphere(10000.0, params);
  EXPECT_DOUBLE_EQ(s0.density, 0.4);
  const AtmosphereState<double> s1 = ExponentialAtmosphere(10000.0 + 23800.0 * 0.3048, params);
  EXPECT_NEAR(s1.density, 0.4 / std::exp(1.0), 1e-15);  // one scale height (23,800 ft)
  EXPECT_NEAR(s1.pressure, s1.density * kAirGasConstant * s1.temperature, 1e-12);
  // Default temperature g0 H / R ≈ 247.83 K, a = sqrt(γ R T).
  EXPECT_NEAR(s1.temperature, 9.80665 * 7254.24 / kAirGasConstant, 1e-10);
  EXPECT_NEAR(s1.speed_of_sound, std::sqrt(1.4 * kAirGasConstant * s1.temperature), 1e-12);
  // With that temperature p = ρRT is hydrostatic: dp/dh = −ρ g0 (exact, via the Jet).
  const AtmosphereState<Jet8> sj = ExponentialAtmosphere(Seed(20000.0), params);
  EXPECT_NEAR(sj.pressure.v[0], -sj.density.a * kStandardGravity,
              1e-12 * sj.density.a * kStandardGravity);
  // Jet derivative vs central difference (step 1 m on a 7.25 km scale: ~2e-9 relative).
  const double fd = CentralDifference(
      [&](double h) { return ExponentialAtmosphere(h, params).density; }, 20000.0, 1.0);
  EXPECT_NEAR(sj.density.v[0], fd, 1e-7 * std::abs(fd));
  EXPECT_EQ(sj.temperature.v[0], 0.0);
}

TEST(ExponentialAtmosphereTest, DynamicPressureMatching) {
  const double q0 = 30000.0;  // [Pa]
  const double v0 = 1500.0;   // [m/s]
  ExponentialAtmosphereParams params;
  params.reference_altitude = 45000.0;
  params.reference_density = ReferenceDensityForDynamicPressure(q0, v0);
  const double rho = ExponentialAtmosphere(45000.0, params).density;
  EXPECT_NEAR(0.5 * rho * v0 * v0, q0, 1e-10 * q0);
}

TEST(Us1976Test, AnyAltitudeExtrapolatesWithoutATableIndexOutOfRange) {
  // Far above 86 km the extrapolation is isothermal (pressure → 0) and the molecular-weight
  // ratio is the table's last value; an altitude whose index does not fit an int (1e308 m)
  // or is NaN must give that, not an out-of-range read.
  bool in_range = true;
  const AtmosphereState<double> top = Us1976(1.0e6, Us1976OutOfRange::kExtrapolate, &in_range);
  EXPECT_FALSE(in_range);
  const AtmosphereState<double> far = Us1976(1.0e308, Us1976OutOfRange::kExtrapolate, &in_range);
  EXPECT_FALSE(in_range);
  EXPECT_EQ(far.pressure, 0.0);
  EXPECT_EQ(far.temperature, top.temperature);  // the last molecular-weight ratio, same T_M
  const AtmosphereState<double> nan =
      Us1976(std::numeric_limits<double>::quiet_NaN(), Us1976OutOfRange::kExtrapolate, &in_range);
  EXPECT_FALSE(in_range);
  EXPECT_TRUE(std::isnan(nan.pressure));
}

}  // namespace
}  // namespace sepsim::sim
