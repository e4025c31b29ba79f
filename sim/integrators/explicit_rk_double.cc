// Explicit instantiation for T = double of the explicit Runge–Kutta stepper and the
// driver (one translation unit per scalar type keeps each compile small).
#include "sim/integrators/driver_impl.h"
#include "sim/integrators/explicit_rk_impl.h"

namespace sepsim::sim::internal {

template class ExplicitRkStepper<double>;
template std::unique_ptr<Stepper<double>> MakeExplicitRkStepper<double>(OdeSystem<double>&,
                                                                        const IntegratorOptions&,
                                                                        IntegratorStats*);
template IntegrationResult<double> RunDriver<double>(OdeSystem<double>&, Stepper<double>&,
                                                     IntegratorStats*, const double&,
                                                     const VectorX<double>&, double,
                                                     const IntegratorOptions&);

}  // namespace sepsim::sim::internal
