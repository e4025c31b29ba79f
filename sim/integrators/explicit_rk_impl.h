// Internal to sim/integrators: the explicit Runge–Kutta stepper (definition), included
// only by explicit_rk_double.cc and explicit_rk_jet.cc, which instantiate it.
//
// * Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I,
//   II.5, Table 5.2): 7 stages, FSAL (6 evaluations per step), propagates the 5th-order
//   solution, 4th-order embedded error estimate, continuous extension of order 4 (HNW I
//   II.6, the dense output of Hairer's DOPRI5 code, coefficients d1…d7).
// * Runge–Kutta–Merson 4(5) (Merson 1957; DIFEQ of the seed paper): 5 stages, error
//   estimate (2k1 − 9k3 + 8k4 − k5)·h/30, propagates the 4th-order solution; cubic
//   Hermite dense output from (x, f) at both ends (f at the end is the next step's k1).
// * Classical RK4 with fixed step options.fixed_step, the last step shortened to land on
//   t_end; cubic Hermite dense output.
//
// Step control (adaptive): the error norm of IntegratorOptions::error_norm, weighted by
// OdeSystem::ErrorWeight, of the VALUES only; Hairer's controller (StepControl) with
// safety 0.9, step ratio in [0.2, 10], no increase right after a rejection. First step:
// Hairer's HINIT (HNW I, II.4) unless options.initial_step > 0.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "sim/integrators/stepper.h"

namespace sepsim::sim::internal {

template <typename T>
class ExplicitRkStepper final : public Stepper<T> {
 public:
  ExplicitRkStepper(OdeSystem<T>& system, const IntegratorOptions& options, IntegratorStats* stats);

  bool Restart(const T& t, const VectorX<T>& x, std::string* message) override;
  /// f_ = f(t⁺, x): the next double above t (same derivatives), so a table knot at t is
  /// read from its right; step size and controller history are kept.
  bool Resume(std::string* message) override {
    T t_right = t_;
    SetValue(&t_right, std::nextafter(ValueOf(t_), std::numeric_limits<double>::infinity()));
    return Eval(t_right, x_, &f_, message);
  }
  bool StateChanged(std::string* message) override { return Eval(t_, x_, &f_, message); }
  bool Step(double t_end, std::string* message) override;
  void Dense(double tau, VectorX<T>* x) override;
  void Commit() override {
    Stepper<T>::Commit();
    f_.swap(f_new_);  // FSAL: f at the step end is the next step's k1
  }

 private:
  using Stepper<T>::t_;
  using Stepper<T>::t_new_;
  using Stepper<T>::x_;
  using Stepper<T>::x_new_;

  bool Eval(const T& t, const VectorX<T>& x, VectorX<T>* f, std::string* message);
  /// Hairer's HINIT; < 0 on failure.
  double InitialStep(std::string* message);
  /// Tries a step of size h from (t_, x_) to t_new_: fills x_new_ (and f_new_ for DOPRI5)
  /// and the error norm *err (0 for RK4).
  bool Attempt(double h, double* err, std::string* message);
  /// Accumulates one component into the error norm, and remembers the component with the
  /// largest scaled error of the attempt (named when the step size collapses).
  SEPSIM_ALWAYS_INLINE void AddError(int i, double e, double* acc) {
    if (weight_[i] <= 0.0) return;
    const double sk = options_.atol + options_.rtol * std::max(std::abs(ValueOf(x_[i])),
                                                               std::abs(ValueOf(x_new_[i])));
    const double r = weight_[i] * e / sk;
    if (!std::isnan(worst_error_) && !(std::abs(r) <= worst_error_)) {  // the first NaN too
      worst_error_ = std::abs(r);
      worst_component_ = i;
    }
    if (options_.error_norm == ErrorNorm::kMax)
      *acc = std::max(*acc, std::abs(r));
    else
      *acc += r * r;
  }
  double FinishError(double acc) const {
    if (options_.error_norm == ErrorNorm::kMax) return acc;
    return n_weighted_ > 0 ? std::sqrt(acc / n_weighted_) : 0.0;
  }

  OdeSystem<T>& system_;
  const IntegratorOptions options_;
  IntegratorStats* stats_;
  const IntegratorMethod method_;
  const bool adaptive_;
  const int n_;
  Eigen::VectorXd weight_;
  int n_weighted_ = 0;
  // Step controller (Hairer's DOPRI5 names).
  const double alpha_;   ///< 1/(order of the error estimate + 1)
  const double beta_;    ///< 0.04 (PI) or 0 (standard)
  double h_ = 0.0;       ///< [s] proposed next step
  double h_step_ = 0.0;  ///< [s] last accepted step
  double facold_ = 1e-4;
  bool last_rejected_ = false;
  // The component with the largest scaled error in the last attempt (−1: none yet).
  int worst_component_ = -1;
  double worst_error_ = 0.0;
  /// "; largest error estimate in NAME" for a step-size failure, or empty.
  std::string WorstComponentNote() const {
    return worst_component_ >= 0
               ? "; largest error estimate in " + system_.StateName(worst_component_)
               : std::string();
  }
  // Stage buffers, allocated once.
  VectorX<T> f_, f_new_, k2_, k3_, k4_, k5_, k6_, xs_;
  // DOPRI5 continuous extension (rcont2…rcont5 of Hairer's code; rcont1 is x_).
  VectorX<T> r2_, r3_, r4_, r5_;
};

template <typename T>
ExplicitRkStepper<T>::ExplicitRkStepper(OdeSystem<T>& system, const IntegratorOptions& options,
                                        IntegratorStats* stats)
    : system_(system),
      options_(options),
      stats_(stats),
      method_(options.method),
      adaptive_(options.adaptive && options.method != IntegratorMethod::kRk4),
      n_(system.StateSize()),
      alpha_(0.2),
      beta_(options.step_control == StepControl::kPi ? 0.04 : 0.0) {
  weight_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    weight_[i] = system.ErrorWeight(i);
    if (weight_[i] > 0.0) ++n_weighted_;
  }
  for (VectorX<T>* v : {&x_, &x_new_, &f_, &f_new_, &k2_, &k3_, &k4_, &k5_, &k6_, &xs_})
    v->resize(n_);
  if (method_ == IntegratorMethod::kDopri5)
    for (VectorX<T>* v : {&r2_, &r3_, &r4_, &r5_}) v->resize(n_);
}

template <typename T>
bool ExplicitRkStepper<T>::Eval(const T& t, const VectorX<T>& x, VectorX<T>* f,
                                std::string* message) {
  int bad = FirstNonFinite(x);
  if (bad >= 0) {
    *message =
        "non-finite state " + system_.StateName(bad) + " at t = " + FormatTime(ValueOf(t)) + " s";
    return false;
  }
  const RhsStatus status = system_.Derivative(t, x, f);
  ++stats_->evaluations;
  if (!status.ok) {
    *message = RhsFailureMessage(status.message, ValueOf(t));
    return false;
  }
  bad = FirstNonFinite(*f);
  if (bad >= 0) {
    *message = "non-finite derivative of " + system_.StateName(bad) +
               " at t = " + FormatTime(ValueOf(t)) + " s";
    return false;
  }
  return true;
}

template <typename T>
bool ExplicitRkStepper<T>::Restart(const T& t, const VectorX<T>& x, std::string* message) {
  t_ = t;
  x_ = x;  // same size: no allocation
  if (!Eval(t_, x_, &f_, message)) return false;
  facold_ = 1e-4;
  last_rejected_ = false;
  if (!adaptive_) {
    h_ = options_.fixed_step;
  } else if (options_.initial_step > 0.0) {
    h_ = options_.initial_step;
  } else {
    h_ = InitialStep(message);
    if (h_ < 0.0) return false;
  }
  return true;
}

template <typename T>
double ExplicitRkStepper<T>::InitialStep(std::string* message) {
  const int order = method_ == IntegratorMethod::kDopri5 ? 5 : 4;
  const double h_max =
      options_.max_step > 0.0 ? options_.max_step : std::numeric_limits<double>::infinity();
  double dnf = 0.0, dny = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double sk = options_.atol + options_.rtol * std::abs(ValueOf(x_[i]));
    const double w = weight_[i] / sk;
    dnf += std::pow(w * ValueOf(f_[i]), 2);
    dny += std::pow(w * ValueOf(x_[i]), 2);
  }
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * std::sqrt(dny / dnf);
  h = std::min(h, h_max);
  xs_ = x_ + h * f_;
  const T t1 = t_ + h;
  if (!Eval(t1, xs_, &k2_, message)) return -1.0;
  double der2 = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double sk = options_.atol + options_.rtol * std::abs(ValueOf(x_[i]));
    der2 += std::pow(weight_[i] * (ValueOf(k2_[i]) - ValueOf(f_[i])) / sk, 2);
  }
  der2 = std::sqrt(der2) / h;
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / order);
  return std::min({100.0 * h, h1, h_max});
}

template <typename T>
bool ExplicitRkStepper<T>::Attempt(double h, double* err, std::string* message) {
  const T& t = t_;
  double acc = 0.0;
  worst_component_ = -1;
  worst_error_ = 0.0;
  switch (method_) {
    case IntegratorMethod::kDopri5: {
      constexpr double c2 = 0.2, c3 = 0.3, c4 = 0.8, c5 = 8.0 / 9.0;
      constexpr double a21 = 0.2;
      constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
      constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
      constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                       a54 = -212.0 / 729.0;
      constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                       a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
      constexpr double a71 = 35.0 / 384.0, a73 = 500.0 / 1113.0, a74 = 125.0 / 192.0,
                       a75 = -2187.0 / 6784.0, a76 = 11.0 / 84.0;
      constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                       e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
      const VectorX<T>& k1 = f_;
      xs_ = x_ + (h * a21) * k1;
      if (!Eval(t + c2 * h, xs_, &k2_, message)) return false;
      xs_ = x_ + h * (a31 * k1 + a32 * k2_);
      if (!Eval(t + c3 * h, xs_, &k3_, message)) return false;
      xs_ = x_ + h * (a41 * k1 + a42 * k2_ + a43 * k3_);
      if (!Eval(t + c4 * h, xs_, &k4_, message)) return false;
      xs_ = x_ + h * (a51 * k1 + a52 * k2_ + a53 * k3_ + a54 * k4_);
      if (!Eval(t + c5 * h, xs_, &k5_, message)) return false;
      xs_ = x_ + h * (a61 * k1 + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
      if (!Eval(t_new_, xs_, &k6_, message)) return false;
      x_new_ = x_ + h * (a71 * k1 + a73 * k3_ + a74 * k4_ + a75 * k5_ + a76 * k6_);
      if (!Eval(t_new_, x_new_, &f_new_, message)) return false;
      if (adaptive_) {
        for (int i = 0; i < n_; ++i) {
          const double e =
              h * (e1 * ValueOf(k1[i]) + e3 * ValueOf(k3_[i]) + e4 * ValueOf(k4_[i]) +
                   e5 * ValueOf(k5_[i]) + e6 * ValueOf(k6_[i]) + e7 * ValueOf(f_new_[i]));
          AddError(i, e, &acc);
        }
      }
      break;
    }
    case IntegratorMethod::kMerson: {
      const VectorX<T>& k1 = f_;
      xs_ = x_ + (h / 3.0) * k1;
      if (!Eval(t + h / 3.0, xs_, &k2_, message)) return false;
      xs_ = x_ + (h / 6.0) * (k1 + k2_);
      if (!Eval(t + h / 3.0, xs_, &k3_, message)) return false;
      xs_ = x_ + (h / 8.0) * (k1 + 3.0 * k3_);
      if (!Eval(t + 0.5 * h, xs_, &k4_, message)) return false;
      xs_ = x_ + h * (0.5 * k1 - 1.5 * k3_ + 2.0 * k4_);
      if (!Eval(t_new_, xs_, &k5_, message)) return false;
      x_new_ = x_ + (h / 6.0) * (k1 + 4.0 * k4_ + k5_);
      if (adaptive_) {
        for (int i = 0; i < n_; ++i) {
          const double e = h / 30.0 *
                           (2.0 * ValueOf(k1[i]) - 9.0 * ValueOf(k3_[i]) + 8.0 * ValueOf(k4_[i]) -
                            ValueOf(k5_[i]));
          AddError(i, e, &acc);
        }
      }
      break;
    }
    case IntegratorMethod::kRk4:
    case IntegratorMethod::kCvode: {
      const VectorX<T>& k1 = f_;
      xs_ = x_ + (0.5 * h) * k1;
      if (!Eval(t + 0.5 * h, xs_, &k2_, message)) return false;
      xs_ = x_ + (0.5 * h) * k2_;
      if (!Eval(t + 0.5 * h, xs_, &k3_, message)) return false;
      xs_ = x_ + h * k3_;
      if (!Eval(t_new_, xs_, &k4_, message)) return false;
      x_new_ = x_ + (h / 6.0) * (k1 + 2.0 * k2_ + 2.0 * k3_ + k4_);
      break;
    }
  }
  *err = FinishError(acc);
  return true;
}

template <typename T>
bool ExplicitRkStepper<T>::Step(double t_end, std::string* message) {
  constexpr double kSafety = 0.9;
  constexpr double kMinRatio = 0.2, kMaxRatio = 10.0;  // h_new / h
  const double tv = ValueOf(t_);
  const double remaining = t_end - tv;
  for (int rejections = 0;; ++rejections) {
    if (rejections > 100) {  // a landing sliver that keeps failing cannot shrink below itself
      *message = "step size underflow at t = " + FormatTime(tv) + " s (" +
                 std::to_string(rejections) + " rejections in a row" + WorstComponentNote() + ")";
      return false;
    }
    double h = h_;
    if (options_.max_step > 0.0) h = std::min(h, options_.max_step);
    // Land on t_end: adaptive steps may stretch by 1 % (Hairer), fixed steps only absorb
    // rounding so the step stays the one asked for.
    const bool landing = adaptive_ ? tv + 1.01 * h >= t_end && (options_.max_step <= 0.0 ||
                                                                remaining <= options_.max_step)
                                   : h * (1.0 + 1e-9) >= remaining;
    if (landing) h = remaining;
    if (!landing && (h < options_.min_step || 0.1 * h <= std::abs(tv) * DBL_EPSILON)) {
      *message = "step size underflow at t = " + FormatTime(tv) + " s (h = " + FormatTime(h) +
                 " s, min_step = " + FormatTime(options_.min_step) + " s" + WorstComponentNote() +
                 ")";
      return false;
    }
    t_new_ = t_ + h;
    if (landing) SetValue(&t_new_, t_end);

    double err = 0.0;
    if (!Attempt(h, &err, message)) return false;

    if (adaptive_ && !(err <= 1.0)) {
      // Rejected (a NaN err compares false and is rejected too).
      ++stats_->rejected;
      const double fac11 = std::isfinite(err) ? std::pow(err, alpha_ - 0.75 * beta_) : 1e300;
      h_ = h / std::min(1.0 / kMinRatio, fac11 / kSafety);
      last_rejected_ = true;
      continue;
    }

    if (adaptive_) {
      const double fac11 = std::pow(err, alpha_ - 0.75 * beta_);
      double fac = fac11 / std::pow(facold_, beta_);
      fac = std::clamp(fac / kSafety, 1.0 / kMaxRatio, 1.0 / kMinRatio);
      double h_new = h / fac;
      if (last_rejected_) h_new = std::min(h_new, h);
      facold_ = std::max(err, 1e-4);
      last_rejected_ = false;
      // The landing step may be a sliver; do not let it shrink the next proposal.
      h_ = landing ? std::max(h_new, h_) : h_new;
    }
    h_step_ = h;

    if (method_ == IntegratorMethod::kDopri5) {
      constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                       d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                       d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
      r2_ = x_new_ - x_;
      r3_ = h * f_ - r2_;
      r4_ = r2_ - h * f_new_ - r3_;
      r5_ = h * (d1 * f_ + d3 * k3_ + d4 * k4_ + d5 * k5_ + d6 * k6_ + d7 * f_new_);
    } else {
      if (!Eval(t_new_, x_new_, &f_new_, message)) return false;
    }
    return true;
  }
}

template <typename T>
void ExplicitRkStepper<T>::Dense(double tau, VectorX<T>* x) {
  const double h = h_step_;
  const double th = h > 0.0 ? (tau - ValueOf(t_)) / h : 0.0;
  const double th1 = 1.0 - th;
  if (method_ == IntegratorMethod::kDopri5) {
    x->noalias() = x_ + th * (r2_ + th1 * (r3_ + th * (r4_ + th1 * r5_)));
  } else {
    // Cubic Hermite on (x, h·f) at both ends.
    const double h00 = (1.0 + 2.0 * th) * th1 * th1, h10 = th * th1 * th1;
    const double h01 = th * th * (3.0 - 2.0 * th), h11 = -th * th * th1;
    x->noalias() = h00 * x_ + (h10 * h) * f_ + h01 * x_new_ + (h11 * h) * f_new_;
  }
}

template <typename T>
std::unique_ptr<Stepper<T>> MakeExplicitRkStepper(OdeSystem<T>& system,
                                                  const IntegratorOptions& options,
                                                  IntegratorStats* stats) {
  return std::make_unique<ExplicitRkStepper<T>>(system, options, stats);
}

}  // namespace sepsim::sim::internal

// Instantiation of the stepper and the driver for one scalar type (explicit_rk_double.cc,
// explicit_rk_jet.cc).
#define SEPSIM_DEFINE_EXPLICIT_RK(T)                                                          \
  template class ExplicitRkStepper<T>;                                                       \
  template std::unique_ptr<Stepper<T>> MakeExplicitRkStepper<T>(                             \
      OdeSystem<T>&, const IntegratorOptions&, IntegratorStats*);                            \
  template IntegrationResult<T> RunDriver<T>(OdeSystem<T>&, Stepper<T>&, IntegratorStats*, \
                                             const T&, const VectorX<T>&, double,          \
                                             const IntegratorOptions&);
