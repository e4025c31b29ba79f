#include "sim/geometry/pilot_acceleration.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

template <typename T>
Vector3<T> PilotSpecificForce(const Vector3<T>& a_WBcm_W, const Vector3<T>& alpha_WB_B,
                              const Vector3<T>& w_WB_B, const Vector3<T>& g_W,
                              const Matrix3<T>& R_WB, const Vector3<double>& p_BcmP_B) {
  const Vector3<T> r = p_BcmP_B.template cast<T>();
  const Vector3<T> f_B = R_WB.transpose() * (a_WBcm_W - g_W) + alpha_WB_B.cross(r) +
                         w_WB_B.cross(Vector3<T>(w_WB_B.cross(r)));
  return f_B / kStandardGravity;
}

#define SEPSIM_PILOT_INSTANTIATE(T)                                                       \
  template Vector3<T> PilotSpecificForce<T>(const Vector3<T>&, const Vector3<T>&,         \
                                            const Vector3<T>&, const Vector3<T>&,         \
                                            const Matrix3<T>&, const Vector3<double>&);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_PILOT_INSTANTIATE)
#undef SEPSIM_PILOT_INSTANTIATE

}  // namespace sepsim::sim
