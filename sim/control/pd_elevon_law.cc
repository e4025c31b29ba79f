#include "sim/control/pd_elevon_law.h"

#include <cmath>

#include "sim/control/saturation.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

template <typename T>
T PdElevonLaw<T>::Command(const PdElevonInputs<T>& in) const {
  const T raw = k_alpha * (alpha_cmd - in.alpha) + k_q * in.q + bias;
  return ClampT(raw, min_deflection, max_deflection);
}

template <typename T>
typename PdElevonLaw<T>::States PdElevonLaw<T>::Derivative(const PdElevonInputs<T>& in,
                                                            const States& x) const {
  States xdot = States::Zero();
  if (StateSize() == 0 || !in.active) return xdot;
  xdot[0] = RateLimitedFollowerRate(Command(in), T(x[0]), actuator_time_constant,
                                    actuator_rate_limit, min_deflection, max_deflection);
  return xdot;
}

template <typename T>
T PdElevonLaw<T>::Output(const PdElevonInputs<T>& in, const States& x) const {
  if (StateSize() == 1) return ClampT(T(x[0]), min_deflection, max_deflection);
  if (!in.active) return held_deflection;
  return Command(in);
}

template <typename T>
PdElevonLaw<T> PdElevonLaw<T>::TableFiveBooster() {
  PdElevonLaw law;
  law.k_alpha = T(-15.0);
  law.k_q = T(38.0);
  law.alpha_cmd = T(5.0 * M_PI / 180.0);
  return law;
}

template <typename T>
PdElevonLaw<T> PdElevonLaw<T>::TableFiveOrbiter() {
  PdElevonLaw law;
  law.k_alpha = T(-15.0);
  law.k_q = T(28.0);
  law.alpha_cmd = T(0.0);
  return law;
}

template <typename T>
std::string ValidatePdElevonLaw(const PdElevonLaw<T>& law) {
  if (!(ValueOf(law.min_deflection) <= ValueOf(law.held_deflection) &&
        ValueOf(law.held_deflection) <= ValueOf(law.max_deflection)))
    return "need min deflection <= held deflection <= max deflection";
  if (ValueOf(law.actuator_time_constant) < 0.0) return "actuator time constant must be >= 0";
  if (!(ValueOf(law.actuator_rate_limit) > 0.0)) return "actuator rate limit must be > 0";
  return "";
}

#define SEPSIM_DEFINE_PD_ELEVON_LAW(T) \
  template struct PdElevonLaw<T>;  \
  template std::string ValidatePdElevonLaw(const PdElevonLaw<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_PD_ELEVON_LAW)
#undef SEPSIM_DEFINE_PD_ELEVON_LAW

}  // namespace sepsim::sim
