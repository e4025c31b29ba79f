// Explicit instantiation for T = Jet8 of the explicit Runge–Kutta stepper and the driver.
#include "sim/integrators/driver_impl.h"
#include "sim/integrators/explicit_rk_impl.h"

namespace sepsim::sim::internal {

template class ExplicitRkStepper<Jet8>;
template std::unique_ptr<Stepper<Jet8>> MakeExplicitRkStepper<Jet8>(OdeSystem<Jet8>&,
                                                                    const IntegratorOptions&,
                                                                    IntegratorStats*);
template IntegrationResult<Jet8> RunDriver<Jet8>(OdeSystem<Jet8>&, Stepper<Jet8>&, IntegratorStats*,
                                                 const Jet8&, const VectorX<Jet8>&, double,
                                                 const IntegratorOptions&);

}  // namespace sepsim::sim::internal
