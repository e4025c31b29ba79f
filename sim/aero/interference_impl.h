// Definitions of sim/aero/interference.h; included by interference.cc (double) and
// interference_jet.cc (Jet8).
#pragma once

#include <cmath>
#include <stdexcept>

#include "sim/aero/interference.h"

namespace sepsim::sim {

template <typename T>
T InterferenceWeight(const T& d, const T& inner, const T& outer) {
  if (ValueOf(d) >= ValueOf(outer)) return T(0.0);
  if (ValueOf(d) <= ValueOf(inner)) return T(1.0);
  const T s = (outer - d) / (outer - inner);
  return s * s * (T(3.0) - T(2.0) * s);
}

template <typename T>
PairCoordinates<T> ComputePairCoordinates(const InterferencePlacement<T>& pl, const T& length,
                                          const T& axis_radius) {
  using std::atan2;
  using std::sqrt;
  PairCoordinates<T> c;
  const Vector3<T> r = pl.r_O / length;
  const T rho2 = r[1] * r[1] + r[2] * r[2];
  const double rho_v = std::sqrt(ValueOf(rho2));
  // ρ's derivative is infinite on the axis; there a(ρ) = 0 and the clock is arbitrary (0).
  const T rho = rho_v > 0.0 ? T(sqrt(rho2)) : T(0.0);
  const T sin_clock = rho_v > 0.0 ? T(r[1] / rho) : T(0.0);
  const T cos_clock = rho_v > 0.0 ? T(-r[2] / rho) : T(1.0);
  c.clock = atan2(sin_clock, cos_clock);
  c.dx_over_l = r[0];
  c.dz_over_l = -rho;
  const T d2 = r.squaredNorm();
  c.distance = ValueOf(d2) > 0.0 ? T(sqrt(d2)) : T(0.0);
  if (rho_v < ValueOf(axis_radius)) {
    const T t = rho / axis_radius;
    c.axis_weight = t * t * (T(3.0) - T(2.0) * t);
  }
  const Vector3<T> y_P(T(0.0), cos_clock, sin_clock);
  const Vector3<T> z_P(T(0.0), -sin_clock, cos_clock);
  const Vector3<T> x_B = pl.R_OB.col(0);
  const Vector3<T> y_B = pl.R_OB.col(1);
  // Q: B's axes rolled about x_B until y_Q lies along y_P. Undefined only when B's axis is
  // along y_P (B yawed 90° out of the plane); B's own axes are taken there.
  Vector3<T> y_Q = y_P - y_P.dot(x_B) * x_B;
  const T nq2 = y_Q.squaredNorm();
  if (ValueOf(nq2) > 1e-24) {
    y_Q /= sqrt(nq2);
  } else {
    y_Q = y_B;
  }
  const Vector3<T> z_Q = x_B.cross(y_Q);
  c.cos_droll = y_B.dot(y_Q);
  c.sin_droll = y_B.dot(z_Q);
  c.droll = atan2(c.sin_droll, c.cos_droll);
  const Vector3<T> v_B = pl.R_OB * pl.v_air_B;  // O axes
  const T ub = v_B.dot(x_B), wb = v_B.dot(z_Q);
  c.alpha = ValueOf(ub) != 0.0 || ValueOf(wb) != 0.0 ? T(atan2(wb, ub)) : T(0.0);
  const T uo = pl.v_air_O[0], wo = pl.v_air_O.dot(z_P);
  c.alpha_other = ValueOf(uo) != 0.0 || ValueOf(wo) != 0.0 ? T(atan2(wo, uo)) : T(0.0);
  return c;
}

template <typename T>
InterferenceModel<T> BuildInterference(const InterferenceProblem& p, const std::string& body,
                                       int other, const Parameters<T>& P) {
  InterferenceModel<T> m;
  m.name = p.name;
  m.path = "bodies." + body + ".aero.interference." + p.name;
  const auto fail = [&](const std::string& what) { throw std::invalid_argument(m.path + ": " + what); };
  if (!p.table) fail("the table '" + p.table_file + "' is not loaded");
  if (other < 0) fail("unknown body '" + p.relative_to + "' in relative_to");
  m.other = other;
  m.set = p.table;
  for (const TableAxis& a : p.table->axes) {
    PlacementCoordinate c;
    if (!ParsePlacementCoordinate(a.name, &c))
      fail("table axis '" + a.name + "' is not one of " + PlacementCoordinateNames());
    double scale = 1.0;
    const bool angle = c == PlacementCoordinate::kAlpha || c == PlacementCoordinate::kDeltaAlpha ||
                       c == PlacementCoordinate::kDeltaRoll;
    if (!AeroUnitScale(angle ? AeroQuantity::kAlpha : AeroQuantity::kMach, a.units, &scale))
      fail("table axis '" + a.name + "' has units '" + a.units + "'; expected " +
           (angle ? "deg or rad" : "nd or -"));
    m.coordinates.push_back(c);
    m.axis_scale.push_back(scale);
  }
  const char* const names[6] = {"dCA", "dCY", "dCN", "dCl", "dCm", "dCn"};
  for (size_t k = 0; k < p.table->outputs.size(); ++k) {
    const TableSet::Output& o = p.table->outputs[k];
    const int c = InterferenceOutputIndex(o.name);
    if (c < 0) fail("table output '" + o.name + "' is not one of dCA, dCY, dCN, dCl, dCm, dCn");
    typename InterferenceModel<T>::Output out;
    out.coefficient = c;
    out.table = static_cast<int>(k);
    const std::vector<double>& v = o.table.values();
    out.values.reserve(v.size());
    const std::string vp = m.path + "." + o.name + ".values";
    for (size_t j = 0; j < v.size(); ++j) out.values.push_back(P.Get(Path(vp, static_cast<int>(j)), v[j]));
    m.scale[c] = P.Get(m.path + ".scale." + names[c], p.scale[c]);
    m.outputs.push_back(std::move(out));
  }
  for (int c = 0; c < 6; ++c) m.bias[c] = P.Get(m.path + ".bias." + names[c], p.bias[c]);
  m.length = P.Get(m.path + ".reference_length", p.reference_length);
  m.inner = P.Get(m.path + ".blend.inner", p.blend_inner);
  m.outer = P.Get(m.path + ".blend.outer", p.blend_outer);
  m.axis_radius = P.Get(m.path + ".axis_radius", p.axis_radius);
  m.mate_dx = P.Get(m.path + ".mate.dx_over_l", p.mate_dx_over_l);
  m.mate_dz = P.Get(m.path + ".mate.dz_over_l", p.mate_dz_over_l);
  m.mate_gap = P.Get(m.path + ".mate.gap_over_l", p.mate_gap_over_l);
  m.mirror_roll = p.mirror_roll;
  if (!(ValueOf(m.length) > 0.0)) fail("reference_length must be positive");
  if (!(ValueOf(m.inner) >= 0.0 && ValueOf(m.outer) > ValueOf(m.inner)))
    fail("blend needs 0 ≤ inner < outer (body lengths)");
  if (!(ValueOf(m.axis_radius) > 0.0)) fail("axis_radius must be positive (body lengths)");
  if (ValueOf(m.mate_dz) > 0.0)
    fail("mate.dz_over_l must be ≤ 0: in the pair's frame B's CG is at Δz = −ρ/L");
  return m;
}

template <typename T>
AeroStatus EvaluateInterference(const InterferenceModel<T>& m, const InterferencePlacement<T>& pl,
                                InterferenceResult<T>* out) {
  out->delta = AeroCoefficients<T>();
  out->pair = ComputePairCoordinates(pl, m.length, m.axis_radius);
  const PairCoordinates<T>& pc = out->pair;
  out->distance = pc.distance;
  // Beyond the band the weight is exactly 0.
  if (ValueOf(pc.distance) >= ValueOf(m.outer) || ValueOf(pc.axis_weight) == 0.0) {
    out->weight = T(0.0);
    return AeroStatus{};
  }
  out->weight = InterferenceWeight(pc.distance, m.inner, m.outer) * pc.axis_weight;
  const bool mirrored = m.mirror_roll && ValueOf(pc.droll) < 0.0;
  const int n = static_cast<int>(m.coordinates.size());
  T x[kMaxTableAxes];
  for (int k = 0; k < n; ++k) {
    T v(0.0);
    switch (m.coordinates[k]) {
      case PlacementCoordinate::kDxOverL: v = pc.dx_over_l; break;
      case PlacementCoordinate::kDzOverL: v = pc.dz_over_l; break;
      case PlacementCoordinate::kDistanceOverL: v = pc.distance; break;
      case PlacementCoordinate::kStagger: v = -(pc.dx_over_l - m.mate_dx); break;
      case PlacementCoordinate::kGap: v = m.mate_gap - (pc.dz_over_l - m.mate_dz); break;
      case PlacementCoordinate::kDeltaAlpha: v = pc.alpha - pc.alpha_other; break;
      case PlacementCoordinate::kAlpha: v = pc.alpha; break;
      case PlacementCoordinate::kMach: v = pl.mach; break;
      case PlacementCoordinate::kDeltaRoll: v = mirrored ? T(-pc.droll) : pc.droll; break;
    }
    x[k] = v * m.axis_scale[k];
  }
  // Increments in Q: w a (k · table + b).
  T q[6];
  for (int c = 0; c < 6; ++c) q[c] = m.bias[c];
  for (const auto& o : m.outputs) {
    const GriddedTable& table = m.set->outputs[o.table].table;
    T y(0.0);
    const TableStatus s = table.EvaluateValues(x, o.values.data(), &y);
    if (!s.ok) return AeroStatus{false, m.path + ": " + s.Message(table.name(), table.axes())};
    q[o.coefficient] += m.scale[o.coefficient] * y;
  }
  for (int c = 0; c < 6; ++c) q[c] *= out->weight;
  if (mirrored) {  // reflection y → −y: side force, rolling and yawing moments change sign
    q[1] = -q[1];
    q[3] = -q[3];
    q[5] = -q[5];
  }
  // Q → B: roll by ψ about x_B.
  const T& cr = pc.cos_droll;
  const T& sr = pc.sin_droll;
  out->delta.CA = q[0];
  out->delta.CY = cr * q[1] - sr * q[2];
  out->delta.CN = sr * q[1] + cr * q[2];
  out->delta.Cl = q[3];
  out->delta.Cm = cr * q[4] + sr * q[5];
  out->delta.Cn = -sr * q[4] + cr * q[5];
  return AeroStatus{};
}

#define SEPSIM_INTERFERENCE_INSTANTIATE(T)                                                   \
  template T InterferenceWeight(const T&, const T&, const T&);                               \
  template PairCoordinates<T> ComputePairCoordinates(const InterferencePlacement<T>&,        \
                                                     const T&, const T&);                    \
  template InterferenceModel<T> BuildInterference(const InterferenceProblem&,                \
                                                  const std::string&, int,                   \
                                                  const Parameters<T>&);                     \
  template AeroStatus EvaluateInterference(const InterferenceModel<T>&,                      \
                                           const InterferencePlacement<T>&,                  \
                                           InterferenceResult<T>*);

}  // namespace sepsim::sim
