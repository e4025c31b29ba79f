// Step 4a of the right-hand side: the proximity increments of a body
// (sim/aero/interference.h) added to its aerodynamic coefficients and loads.
//
// The other body's placement and attitude are read from the state x (so the order of the
// bodies does not matter); its angle of attack uses its own velocity with the wind at this
// body (the two are within the proximity domain, ≤ 2.1 L apart; a wind shear over that
// distance is neglected in Δα only). The placement is read in the pair's frame
// (sim/aero/interference.h); its coordinates are kept for the channels.
#pragma once

#include <cmath>

#include "sim/aero/interference.h"
#include "sim/core/rotation.h"
#include "sim/dynamics/model.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

template <typename T>
RhsStatus ApplyInterference(const Model<T>& model, int b, const VectorX<T>& x, BodyData<T>* bd) {
  const BodyModel<T>& body = model.bodies[b];
  bd->interference_weight = T(0.0);
  bd->interference_active = 0;
  double best = 0.0;
  AeroCoefficients<T> delta;
  for (size_t k = 0; k < body.interference.size(); ++k) {
    const InterferenceModel<T>& im = body.interference[k];
    const int oo = model.BodyOffset(im.other);
    const Vector3<T> p_O = x.template segment<3>(oo);
    const Vector3<T> v_O = x.template segment<3>(oo + 3);
    const Matrix3<T> R_WO = RotationFromQuaternion(Vector4<T>(x.template segment<4>(oo + 6)));
    const int ob = model.BodyOffset(b);
    InterferencePlacement<T> pl;
    pl.r_O = R_WO.transpose() * (Vector3<T>(x.template segment<3>(ob)) - p_O);
    pl.R_OB = R_WO.transpose() * bd->R_WB;
    pl.v_air_B = bd->aero_in.v_air_B;
    pl.mach = bd->aero_in.mach;
    const Vector3<T> w_E_W(T(0.0), T(0.0), T(model.env.earth.rotation_rate));
    pl.v_air_O = R_WO.transpose() * (v_O - w_E_W.cross(p_O) - bd->wind_W);
    InterferenceResult<T> r;
    const AeroStatus s = EvaluateInterference(im, pl, &r);
    if (!s.ok) return RhsStatus{false, "body '" + body.name + "' interference: " + s.message};
    AddCoefficients(r.delta, &delta);
    bd->interference_pair[k] = r.pair;
    bd->interference_weight += r.weight;
    if (ValueOf(r.weight) > best) {
      best = ValueOf(r.weight);
      bd->interference_active = static_cast<int>(k) + 1;
    }
  }
  AddCoefficients(delta, &bd->aero_coeff);
  Vector3<T> dF, dM;
  AeroLoads(delta, body.aero_ref, bd->aero_in.qbar, &dF, &dM);
  bd->F_aero_B += dF;
  bd->M_aero_B += dM;
  return RhsStatus{};
}

}  // namespace sepsim::sim
