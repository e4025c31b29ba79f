// SUNDIALS CVODE 6.4 as a Stepper<double> (Hindmarsh et al., ACM TOMS 31(3), 2005;
// CVODE user guide v6.4).
//
// CV_ONE_STEP mode with CVodeSetStopTime(t_end): one internal step per Step(), never past
// t_end. Dense output by CVodeGetDky on the last step [t_n − h_u, t_n] (order-q Nordsieck
// interpolant). Events restart the method with CVodeReInit. The error weights come from
// OdeSystem::ErrorWeight through CVodeWFtolerances: ewt_i = w_i / (rtol·|x_i| + atol), so
// CVODE's WRMS norm is the same weighted RMS norm as the explicit methods' (divided by
// the full state size).
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "sim/integrators/stepper.h"

namespace sepsim::sim::internal {
namespace {

class CvodeStepper final : public Stepper<double> {
 public:
  CvodeStepper(OdeSystem<double>& system, const IntegratorOptions& options, IntegratorStats* stats)
      : system_(system), options_(options), stats_(stats), n_(system.StateSize()) {
    x_.resize(n_);
    x_new_.resize(n_);
    xbuf_.resize(n_);
    fbuf_.resize(n_);
    weight_.resize(n_);
    for (int i = 0; i < n_; ++i) weight_[i] = system.ErrorWeight(i);
    if (SUNContext_Create(nullptr, &ctx_) != 0) {
      ctx_ = nullptr;
      setup_error_ = "SUNContext_Create failed";
      return;
    }
    y_ = N_VNew_Serial(n_, ctx_);
    dky_ = N_VNew_Serial(n_, ctx_);
    const bool bdf = options.cvode_method == CvodeMethod::kBdfNewton;
    mem_ = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx_);
    if (y_ == nullptr || dky_ == nullptr || mem_ == nullptr) setup_error_ = "CVodeCreate failed";
  }

  ~CvodeStepper() override {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (matrix_ != nullptr) SUNMatDestroy(matrix_);
    if (nls_ != nullptr) SUNNonlinSolFree(nls_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (dky_ != nullptr) N_VDestroy(dky_);
    if (ctx_ != nullptr) SUNContext_Free(&ctx_);
  }

  bool Restart(const double& t, const VectorX<double>& x, std::string* message) override {
    t_ = t;
    x_ = x;
    if (!setup_error_.empty()) return Failed(setup_error_, message);
    const int bad = FirstNonFinite(x_);
    if (bad >= 0)
      return Failed(
          "non-finite state " + system_.StateName(bad) + " at t = " + FormatTime(t) + " s",
          message);
    double* y = N_VGetArrayPointer(y_);
    for (int i = 0; i < n_; ++i) y[i] = x_[i];
    if (!initialized_) {
      if (!Setup(t, message)) return false;
      initialized_ = true;
    } else if (CVodeReInit(mem_, t, y_) != CV_SUCCESS) {
      return Failed("CVodeReInit failed at t = " + FormatTime(t) + " s", message);
    }
    nfe_ = nfe_ls_ = netf_ = ncfn_ = 0;  // CVodeReInit resets CVODE's counters
    return true;
  }

  bool Step(double t_end, std::string* message) override {
    rhs_message_.clear();
    cvode_message_.clear();
    if (CVodeSetStopTime(mem_, t_end) != CV_SUCCESS)
      return Failed("CVodeSetStopTime failed", message);
    double t_ret = t_;
    const int flag = CVode(mem_, t_end, y_, &t_ret, CV_ONE_STEP);
    UpdateStats();
    if (flag < 0) {
      double t_cur = t_, h_cur = 0.0;
      CVodeGetCurrentTime(mem_, &t_cur);
      CVodeGetCurrentStep(mem_, &h_cur);
      std::string m;
      if (!rhs_message_.empty()) {
        m = rhs_message_;
      } else if ((flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE) &&
                 std::abs(h_cur) <= 2.0 * options_.min_step) {
        m = "step size underflow at t = " + FormatTime(t_cur) + " s (CVODE " +
            CVodeGetReturnFlagName(flag) + ": " + cvode_message_ + ")" + WorstComponentNote();
      } else {
        m = std::string("CVODE failed at t = ") + FormatTime(t_cur) +
            " s: " + CVodeGetReturnFlagName(flag) +
            (cvode_message_.empty() ? "" : ": " + cvode_message_) +
            (flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE || flag == CV_TOO_MUCH_ACC
                 ? WorstComponentNote()
                 : std::string());
      }
      return Failed(m, message);
    }
    t_new_ = (flag == CV_TSTOP_RETURN || std::abs(t_ret - t_end) <= 4e-16 * std::abs(t_end))
                 ? t_end
                 : t_ret;
    const double* y = N_VGetArrayPointer(y_);
    for (int i = 0; i < n_; ++i) x_new_[i] = y[i];
    return true;
  }

  void Dense(double tau, VectorX<double>* x) override {
    tau = std::min(std::max(tau, t_), t_new_);
    if (tau >= t_new_) {
      *x = x_new_;
      return;
    }
    if (CVodeGetDky(mem_, tau, 0, dky_) != CV_SUCCESS) {
      *x = x_new_;  // cannot happen inside the last step; keep the state sane regardless
      return;
    }
    const double* d = N_VGetArrayPointer(dky_);
    for (int i = 0; i < n_; ++i) (*x)[i] = d[i];
  }

 private:
  // "; largest error estimate in NAME": the component with the largest weighted local error
  // estimate |e_i|·w_i of CVODE's last attempted step (CVodeGetEstLocalErrors, ...ErrWeights),
  // the one that stopped the step; empty when CVODE has no estimate.
  std::string WorstComponentNote() {
    N_Vector ele = N_VNew_Serial(n_, ctx_);
    N_Vector ewt = N_VNew_Serial(n_, ctx_);
    std::string note;
    if (ele != nullptr && ewt != nullptr && CVodeGetEstLocalErrors(mem_, ele) == CV_SUCCESS &&
        CVodeGetErrWeights(mem_, ewt) == CV_SUCCESS) {
      const double* e = N_VGetArrayPointer(ele);
      const double* w = N_VGetArrayPointer(ewt);
      int worst = -1;
      double largest = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double v = std::abs(e[i] * w[i]);
        if (v > largest) {  // NaN never wins
          largest = v;
          worst = i;
        }
      }
      if (worst >= 0) note = "; largest error estimate in " + system_.StateName(worst);
    }
    if (ele != nullptr) N_VDestroy(ele);
    if (ewt != nullptr) N_VDestroy(ewt);
    return note;
  }

  static bool Failed(const std::string& m, std::string* message) {
    *message = m;
    return false;
  }

  bool Setup(double t0, std::string* message) {
    if (CVodeInit(mem_, &CvodeStepper::Rhs, t0, y_) != CV_SUCCESS)
      return Failed("CVodeInit failed", message);
    CVodeSetUserData(mem_, this);
    CVodeSetErrHandlerFn(mem_, &CvodeStepper::ErrorHandler, this);
    if (CVodeWFtolerances(mem_, &CvodeStepper::ErrorWeights) != CV_SUCCESS)
      return Failed("CVodeWFtolerances failed", message);
    if (options_.cvode_method == CvodeMethod::kBdfNewton) {
      matrix_ = SUNDenseMatrix(n_, n_, ctx_);
      ls_ = SUNLinSol_Dense(y_, matrix_, ctx_);
      if (matrix_ == nullptr || ls_ == nullptr ||
          CVodeSetLinearSolver(mem_, ls_, matrix_) != CV_SUCCESS)
        return Failed("CVODE dense linear solver setup failed", message);
    } else {
      nls_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
      if (nls_ == nullptr || CVodeSetNonlinearSolver(mem_, nls_) != CV_SUCCESS)
        return Failed("CVODE fixed-point solver setup failed", message);
    }
    if (options_.max_step > 0.0) CVodeSetMaxStep(mem_, options_.max_step);
    if (options_.min_step > 0.0) CVodeSetMinStep(mem_, options_.min_step);
    if (options_.initial_step > 0.0) CVodeSetInitStep(mem_, options_.initial_step);
    if (options_.cvode_max_order > 0) CVodeSetMaxOrd(mem_, options_.cvode_max_order);
    CVodeSetMaxNumSteps(mem_, -1);  // the driver counts steps (one per CVode call)
    CVodeSetMaxHnilWarns(mem_, -1);
    return true;
  }

  void UpdateStats() {
    long nfe = 0, nfe_ls = 0, netf = 0, ncfn = 0;
    CVodeGetNumRhsEvals(mem_, &nfe);
    if (ls_ != nullptr) CVodeGetNumLinRhsEvals(mem_, &nfe_ls);
    CVodeGetNumErrTestFails(mem_, &netf);
    CVodeGetNumNonlinSolvConvFails(mem_, &ncfn);
    stats_->evaluations += (nfe - nfe_) + (nfe_ls - nfe_ls_);
    stats_->rejected += (netf - netf_) + (ncfn - ncfn_);
    nfe_ = nfe;
    nfe_ls_ = nfe_ls;
    netf_ = netf;
    ncfn_ = ncfn;
  }

  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
    CvodeStepper* self = static_cast<CvodeStepper*>(user_data);
    const double* yp = N_VGetArrayPointer(y);
    for (int i = 0; i < self->n_; ++i) self->xbuf_[i] = yp[i];
    int bad = FirstNonFinite(self->xbuf_);
    if (bad >= 0) {
      self->rhs_message_ =
          "non-finite state " + self->system_.StateName(bad) + " at t = " + FormatTime(t) + " s";
      return -1;
    }
    const RhsStatus status = self->system_.Derivative(t, self->xbuf_, &self->fbuf_);
    if (!status.ok) {
      self->rhs_message_ = RhsFailureMessage(status.message, t);
      return -1;
    }
    bad = FirstNonFinite(self->fbuf_);
    if (bad >= 0) {
      self->rhs_message_ = "non-finite derivative of " + self->system_.StateName(bad) +
                           " at t = " + FormatTime(t) + " s";
      return -1;
    }
    double* f = N_VGetArrayPointer(ydot);
    for (int i = 0; i < self->n_; ++i) f[i] = self->fbuf_[i];
    return 0;
  }

  static int ErrorWeights(N_Vector y, N_Vector ewt, void* user_data) {
    const CvodeStepper* self = static_cast<const CvodeStepper*>(user_data);
    const double* yp = N_VGetArrayPointer(y);
    double* w = N_VGetArrayPointer(ewt);
    for (int i = 0; i < self->n_; ++i) {
      const double sk = self->options_.atol + self->options_.rtol * std::abs(yp[i]);
      if (!(sk > 0.0)) return -1;
      w[i] = self->weight_[i] / sk;
    }
    return 0;
  }

  static void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                           void* user_data) {
    if (error_code >= 0) return;  // warnings
    static_cast<CvodeStepper*>(user_data)->cvode_message_ = msg != nullptr ? msg : "";
  }

  OdeSystem<double>& system_;
  const IntegratorOptions options_;
  IntegratorStats* stats_;
  const int n_;
  Eigen::VectorXd weight_;
  VectorX<double> xbuf_, fbuf_;
  std::string setup_error_, rhs_message_, cvode_message_;
  SUNContext ctx_ = nullptr;
  void* mem_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector dky_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
  bool initialized_ = false;
  long nfe_ = 0, nfe_ls_ = 0, netf_ = 0, ncfn_ = 0;
};

}  // namespace

std::unique_ptr<Stepper<double>> MakeCvodeStepper(OdeSystem<double>& system,
                                                  const IntegratorOptions& options,
                                                  IntegratorStats* stats) {
  return std::make_unique<CvodeStepper>(system, options, stats);
}

}  // namespace sepsim::sim::internal
