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
    const bool angle = c == PlacementCoordinate::kAlpha || c == PlacementCoordinate::kDeltaAlpha;
    if (!AeroUnitScale(angle ? AeroQuantity::kAlpha : AeroQuantity::kMach, a.units, &scale))
      fail("table axis '" + a.name + "' has units '" + a.units + "'; expected " +
           (angle ? "deg or rad" : "nd or -"));
    m.coordinates.push_back(c);
    m.axis_scale.push_back(scale);
  }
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
    m.outputs.push_back(std::move(out));
  }
  m.length = P.Get(m.path + ".reference_length", p.reference_length);
  m.inner = P.Get(m.path + ".blend.inner", p.blend_inner);
  m.outer = P.Get(m.path + ".blend.outer", p.blend_outer);
  m.mate_dx = P.Get(m.path + ".mate.dx_over_l", p.mate_dx_over_l);
  m.mate_dz = P.Get(m.path + ".mate.dz_over_l", p.mate_dz_over_l);
  m.mate_gap = P.Get(m.path + ".mate.gap_over_l", p.mate_gap_over_l);
  if (!(ValueOf(m.length) > 0.0)) fail("reference_length must be positive");
  if (!(ValueOf(m.inner) >= 0.0 && ValueOf(m.outer) > ValueOf(m.inner)))
    fail("blend needs 0 ≤ inner < outer (body lengths)");
  return m;
}

template <typename T>
AeroStatus EvaluateInterference(const InterferenceModel<T>& m, const InterferencePlacement<T>& pl,
                                InterferenceResult<T>* out) {
  using std::sqrt;
  out->delta = AeroCoefficients<T>();
  const Vector3<T> r = pl.r_O / m.length;
  const T d2 = r.squaredNorm();
  const double dv = std::sqrt(ValueOf(d2));
  // Beyond the band the weight is exactly 0; the distance's derivative is only needed
  // inside it (where d > inner ≥ 0, so sqrt is differentiable).
  if (dv >= ValueOf(m.outer)) {
    out->weight = T(0.0);
    out->distance = T(dv);
    return AeroStatus{};
  }
  out->distance = dv > 0.0 ? T(sqrt(d2)) : T(0.0);
  out->weight = InterferenceWeight(out->distance, m.inner, m.outer);
  const int n = static_cast<int>(m.coordinates.size());
  T x[kMaxTableAxes];
  for (int k = 0; k < n; ++k) {
    T v(0.0);
    switch (m.coordinates[k]) {
      case PlacementCoordinate::kDxOverL: v = r[0]; break;
      case PlacementCoordinate::kDyOverL: v = r[1]; break;
      case PlacementCoordinate::kDzOverL: v = r[2]; break;
      case PlacementCoordinate::kDistanceOverL: v = out->distance; break;
      case PlacementCoordinate::kStagger: v = -(r[0] - m.mate_dx); break;
      case PlacementCoordinate::kGap: {
        const double s = ValueOf(m.mate_dz) < 0.0 ? -1.0 : 1.0;
        v = m.mate_gap + s * (r[2] - m.mate_dz);
        break;
      }
      case PlacementCoordinate::kDeltaAlpha: v = pl.alpha - pl.alpha_other; break;
      case PlacementCoordinate::kAlpha: v = pl.alpha; break;
      case PlacementCoordinate::kMach: v = pl.mach; break;
    }
    x[k] = v * m.axis_scale[k];
  }
  T* c[6] = {&out->delta.CA, &out->delta.CY, &out->delta.CN,
             &out->delta.Cl, &out->delta.Cm, &out->delta.Cn};
  for (const auto& o : m.outputs) {
    const GriddedTable& table = m.set->outputs[o.table].table;
    T y(0.0);
    const TableStatus s = table.EvaluateValues(x, o.values.data(), &y);
    if (!s.ok) return AeroStatus{false, m.path + ": " + s.Message(table.name(), table.axes())};
    *c[o.coefficient] += out->weight * y;
  }
  return AeroStatus{};
}

#define SEPSIM_INTERFERENCE_INSTANTIATE(T)                                                   \
  template T InterferenceWeight(const T&, const T&, const T&);                               \
  template InterferenceModel<T> BuildInterference(const InterferenceProblem&,                \
                                                  const std::string&, int,                   \
                                                  const Parameters<T>&);                     \
  template AeroStatus EvaluateInterference(const InterferenceModel<T>&,                      \
                                           const InterferencePlacement<T>&,                  \
                                           InterferenceResult<T>*);

}  // namespace sepsim::sim
