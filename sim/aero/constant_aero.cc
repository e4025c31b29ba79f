#include <cmath>

#include "sim/aero/aero_model.h"
#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

template <typename T>
AeroCoefficients<T> EvaluateConstantAero(const ConstantAeroModel<T>& m, const AeroReference<T>& ref,
                                         const AeroInputs<T>& in) {
  using std::cos;
  using std::sin;
  AeroCoefficients<T> c;
  c.CA = m.CA;
  c.CY = m.CY;
  c.CN = m.CN;
  // Wind-axis force coefficients → body axes: CA = CD cosα cosβ − CYw ... from
  // F_B/(q̄S) = −CD x_w + CYw y_w − CL z_w with x_w, y_w, z_w as in the header.
  const T ca = cos(in.alpha), sa = sin(in.alpha), cb = cos(in.beta), sb = sin(in.beta);
  const Vector3<T> x_w(ca * cb, sb, sa * cb);
  const Vector3<T> z_w(-sa, T(0.0), ca);
  const Vector3<T> y_w = z_w.cross(x_w);
  const Vector3<T> f = -m.CD * x_w + m.CYw * y_w - m.CL * z_w;
  c.CA -= f[0];
  c.CY += f[1];
  c.CN -= f[2];
  // Damping with the airspeed floored, so the terms stay finite at rest.
  const T V = ValueOf(in.airspeed) < m.min_airspeed ? T(m.min_airspeed) : in.airspeed;
  const T inv2V = T(0.5) / V;
  c.Cl = m.Cl + m.Clp * in.w_air_B[0] * ref.span * inv2V;
  c.Cm = m.Cm + m.Cmq * in.w_air_B[1] * ref.chord * inv2V;
  c.Cn = m.Cn + m.Cnr * in.w_air_B[2] * ref.span * inv2V;
  return c;
}

template <typename T>
void AeroLoads(const AeroCoefficients<T>& c, const AeroReference<T>& ref, const T& qbar,
               Vector3<T>* F_B, Vector3<T>* M_B) {
  const T qS = qbar * ref.area;
  *F_B = Vector3<T>(-c.CA, c.CY, -c.CN) * qS;
  const Vector3<T> M_ref(c.Cl * ref.span, c.Cm * ref.chord, c.Cn * ref.span);
  *M_B = M_ref * qS + ref.p_CgRef_B.cross(*F_B);
}

#define SEPSIM_DEFINE_CONSTANT_AERO(T)                                                     \
  template AeroCoefficients<T> EvaluateConstantAero(const ConstantAeroModel<T>&,           \
                                                    const AeroReference<T>&,               \
                                                    const AeroInputs<T>&);                 \
  template void AeroLoads(const AeroCoefficients<T>&, const AeroReference<T>&, const T&, \
                          Vector3<T>*, Vector3<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_CONSTANT_AERO)
#undef SEPSIM_DEFINE_CONSTANT_AERO

}  // namespace sepsim::sim
