#include "sim/environment/atmosphere.h"
#include "sim/core/default_scalars.h"

#include <glog/logging.h>

#include <array>
#include <cmath>

namespace sepsim::sim {
namespace {

// Defining constants of the 1976 standard (Tables 2–4).
constexpr double kR0 = 6356766.0;         // [m] effective Earth radius for H
constexpr double kG0 = kStandardGravity;  // [m²/(s² m')]
constexpr double kRStar = 8314.32;        // [J/(kmol K)]
constexpr double kM0 = 28.9644;           // [kg/kmol] sea-level mean molecular weight
constexpr double kGamma = 1.4;
constexpr double kT0 = 288.15;                       // [K]
constexpr double kP0 = 101325.0;                     // [Pa]
constexpr double kHydrostatic = kG0 * kM0 / kRStar;  // [K/m'] g0 M0 / R*

// [m'] geopotential altitude of the 86 km top of the domain (84852.05 m').
constexpr double kTopAltitude = kR0 * kUs1976MaxAltitude / (kR0 + kUs1976MaxAltitude);

constexpr int kLayerCount = 7;
// Table 4: base geopotential altitude [m'] and lapse rate [K/m'] of each layer.
constexpr std::array<double, kLayerCount + 1> kBaseAltitude = {0.0,     11000.0, 20000.0, 32000.0,
                                                               47000.0, 51000.0, 71000.0, 84852.0};
constexpr std::array<double, kLayerCount> kLapseRate = {-6.5e-3, 0.0,     1.0e-3, 2.8e-3,
                                                        0.0,     -2.8e-3, -2.0e-3};

// Table 8: M/M0 at Z = 80.0, 80.5, …, 86.0 km geometric.
constexpr double kRatioStart = 80000.0;  // [m]
constexpr double kRatioStep = 500.0;     // [m]
constexpr std::array<double, 13> kMolecularWeightRatio = {
    1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870,
    0.999829, 0.999786, 0.999741, 0.999694, 0.999641, 0.999579};

struct LayerBases {
  std::array<double, kLayerCount + 1> temperature;  // [K] molecular-scale T_b
  std::array<double, kLayerCount + 1> pressure;     // [Pa] P_b
};

double LayerPressure(double p_b, double t_b, double lapse, double dh) {
  if (lapse == 0.0) return p_b * std::exp(-kHydrostatic * dh / t_b);
  return p_b * std::pow(t_b / (t_b + lapse * dh), kHydrostatic / lapse);
}

// T_b and P_b chained upward from sea level with the standard's own equations.
const LayerBases& Bases() {
  static const LayerBases bases = [] {
    LayerBases b;
    b.temperature[0] = kT0;
    b.pressure[0] = kP0;
    for (int i = 0; i < kLayerCount; ++i) {
      const double dh = kBaseAltitude[i + 1] - kBaseAltitude[i];
      b.temperature[i + 1] = b.temperature[i] + kLapseRate[i] * dh;
      b.pressure[i + 1] = LayerPressure(b.pressure[i], b.temperature[i], kLapseRate[i], dh);
    }
    return b;
  }();
  return bases;
}

// M/M0 at geometric altitude z [m], linear between the Table 8 points.
template <typename T>
T MolecularWeightRatio(const T& z) {
  const double zv = ValueOf(z);
  if (!(zv > kRatioStart)) return T(1.0);  // below the table (and NaN: no index from it)
  const int last = static_cast<int>(kMolecularWeightRatio.size()) - 1;
  // Compared in double before the cast: an altitude far above the table has no int index.
  if (zv >= kRatioStart + last * kRatioStep) return T(kMolecularWeightRatio[last]);
  const int i = static_cast<int>((zv - kRatioStart) / kRatioStep);
  if (i >= last) return T(kMolecularWeightRatio[last]);
  const T s = (z - (kRatioStart + i * kRatioStep)) / kRatioStep;
  return kMolecularWeightRatio[i] + s * (kMolecularWeightRatio[i + 1] - kMolecularWeightRatio[i]);
}

}  // namespace

template <typename T>
T GeopotentialAltitude(const T& geometric_altitude) {
  return kR0 * geometric_altitude / (kR0 + geometric_altitude);
}

template <typename T>
AtmosphereState<T> Us1976(const T& geometric_altitude, Us1976OutOfRange out_of_range,
                          bool* in_range) {
  using std::exp;
  using std::pow;
  using std::sqrt;
  const double zv = ValueOf(geometric_altitude);
  const bool inside = zv >= kUs1976MinAltitude && zv <= kUs1976MaxAltitude;
  if (in_range != nullptr) *in_range = inside;
  const T z = out_of_range == Us1976OutOfRange::kClamp
                  ? Clamp(geometric_altitude, kUs1976MinAltitude, kUs1976MaxAltitude)
                  : geometric_altitude;
  const T h = GeopotentialAltitude(z);
  // Layer selection from a double evaluation: Jet division rounds differently (a·(1/b)),
  // and a Jet run must select the same layer as the double run.
  const double hv = GeopotentialAltitude(ValueOf(z));
  const LayerBases& bases = Bases();

  T molecular_temperature;
  T pressure;
  if (hv > kTopAltitude) {
    // Extrapolation only: isothermal, hydrostatic, at the 86 km state.
    const int top = kLayerCount - 1;
    const double dh_top = kTopAltitude - kBaseAltitude[top];
    const double t_top = bases.temperature[top] + kLapseRate[top] * dh_top;
    const double p_top =
        LayerPressure(bases.pressure[top], bases.temperature[top], kLapseRate[top], dh_top);
    molecular_temperature = T(t_top);
    pressure = p_top * exp(-kHydrostatic * (h - kTopAltitude) / t_top);
  } else {
    int i = kLayerCount - 1;
    while (i > 0 && hv < kBaseAltitude[i]) --i;
    const T dh = h - kBaseAltitude[i];
    const double t_b = bases.temperature[i];
    const double p_b = bases.pressure[i];
    const double lapse = kLapseRate[i];
    molecular_temperature = t_b + lapse * dh;
    if (lapse == 0.0) {
      pressure = p_b * exp(-kHydrostatic * dh / t_b);
    } else {
      pressure = p_b * pow(T(t_b / molecular_temperature), kHydrostatic / lapse);
    }
  }
  AtmosphereState<T> state;
  state.pressure = pressure;
  state.density = pressure * (kM0 / kRStar) / molecular_temperature;
  state.temperature = molecular_temperature * MolecularWeightRatio(z);
  state.speed_of_sound = sqrt(molecular_temperature * (kGamma * kRStar / kM0));
  return state;
}

template <typename T>
AtmosphereState<T> ExponentialAtmosphere(const T& altitude,
                                         const ExponentialAtmosphereParams& params) {
  using std::exp;
  using std::sqrt;
  AtmosphereState<T> state;
  state.density =
      params.reference_density * exp(-(altitude - params.reference_altitude) / params.scale_height);
  state.temperature = T(params.temperature);
  state.pressure = state.density * (params.gas_constant * params.temperature);
  state.speed_of_sound =
      T(sqrt(params.ratio_of_specific_heats * params.gas_constant * params.temperature));
  return state;
}

double ReferenceDensityForDynamicPressure(double dynamic_pressure, double speed) {
  CHECK_GT(speed, 0.0) << "dynamic-pressure matching needs a positive speed";
  return 2.0 * dynamic_pressure / (speed * speed);
}

#define SEPSIM_ATMOSPHERE_INSTANTIATE(T)                                    \
  template T GeopotentialAltitude<T>(const T&);                             \
  template AtmosphereState<T> Us1976<T>(const T&, Us1976OutOfRange, bool*); \
  template AtmosphereState<T> ExponentialAtmosphere<T>(const T&,            \
                                                       const ExponentialAtmosphereParams&);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_ATMOSPHERE_INSTANTIATE)
#undef SEPSIM_ATMOSPHERE_INSTANTIATE

}  // namespace sepsim::sim
