// CVODE (BDF) over an ode::System, with the block-eliminated Newton systems of newton_system.hpp.
#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>

#include "base/error.hpp"
#include "ode/cvode.hpp"
#include "ode/newton_system.hpp"

namespace psos::ode {

namespace {

// Restarts in a row from the same step (see integrate_cvode). A disagreement that a fresh
// Jacobian at a thousandth of the step does not remove is not the corrector's, and the step is
// kept (docs/model.md, belt-rate check).
constexpr int kMaxRestartsPerStep = 3;

// CVODE asks for a new Jacobian after every convergence failure. One evaluated for an attempt
// at the same step (no step accepted since) serves this many retries before it is renewed
// (docs/model.md, Integration).
constexpr int kMaxJacobianReuses = 2;

// The divisor of CVODE's error norm. NVECTOR ops take no user data, so the one integration
// running on a thread sets it (each simulation runs on one thread).
thread_local int t_norm_divisor = 1;

sunrealtype divided_wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(N_VWSqrSumLocal_Serial(x, w) / t_norm_divisor);
}

// Context of the C callbacks.
struct CallbackData {
  System* system;
  Shape shape;
  NewtonSystem* newton;
  void* cvode_mem = nullptr;
  bool jacobian_valid = false;  // the dense matrix holds a complete J
  long jacobian_step = -1;      // CVODE's step count when J was evaluated (-1: none since a reinit)
  int jacobian_reuses = 0;      // retries of that step served by it
  Stats* stats = nullptr;
  std::string last_error{};     // from CVODE's error handler
};

int to_flag(Status s) { return s == Status::kOk ? 0 : s == Status::kRecoverable ? 1 : -1; }

int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* d = static_cast<CallbackData*>(user_data);
  return to_flag(d->system->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)));
}

// CVODE's difference-quotient Jacobian (cvLsDenseDQJac: forward differences, the same
// increments) over the dynamic columns only: the integrals' columns are exactly zero (zeroed
// once, never written) and cost no evaluations.
int cvode_jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, CallbackData* d,
                   N_Vector tmp1, N_Vector tmp2) {
  // The step being attempted and the error weights: CVODE's own minimum increment.
  sunrealtype h = 0;
  if (CVodeGetCurrentStep(d->cvode_mem, &h) != CV_SUCCESS ||
      CVodeGetErrWeights(d->cvode_mem, tmp2) != CV_SUCCESS)
    return -1;
  const sunindextype n = SUNDenseMatrix_Columns(J);
  const double uround = SUN_UNIT_ROUNDOFF, srur = std::sqrt(uround);
  const double fnorm = N_VWrmsNorm(fy, tmp2);
  // (CVODE takes the length of its vector; the norm's length goes with the norm.)
  const double min_inc =
      fnorm != 0
          ? 1000.0 * std::abs(h) * uround * static_cast<double>(d->shape.norm_divisor) * fnorm
          : 1.0;
  double* yp = N_VGetArrayPointer(y);
  const double* ewt = N_VGetArrayPointer(tmp2);
  const double* f0 = N_VGetArrayPointer(fy);
  double* f1 = N_VGetArrayPointer(tmp1);
  d->system->begin_jacobian(t, yp);
  for (int j = 0; j < d->shape.dynamic; ++j) {
    const double yj = yp[j];
    const double inc = std::max(srur * std::abs(yj), min_inc / ewt[j]);
    yp[j] += inc;
    const int flag = to_flag(d->system->jacobian_column(t, yp, j, f1));
    yp[j] = yj;
    if (flag != 0) return flag;
    const double inv = 1.0 / inc;
    double* col = SUNDenseMatrix_Column(J, j);
    for (sunindextype i = 0; i < n; ++i) col[i] = inv * (f1[i] - f0[i]);
  }
  return 0;
}

// CVODE's linear-system function: J into the dense matrix when CVODE asks for a new one (jok
// false) and the one it holds cannot serve (kMaxJacobianReuses), and gamma for the
// NewtonSystem, which factors its reduced matrix in the linear solver's setup.
int cvode_linsys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, sunbooleantype jok,
                 sunbooleantype* jcur, sunrealtype gamma, void* user_data, N_Vector tmp1,
                 N_Vector tmp2, N_Vector) {
  auto* d = static_cast<CallbackData*>(user_data);
  long step = 0;
  if (CVodeGetNumSteps(d->cvode_mem, &step) != CV_SUCCESS) return -1;
  // (A J whose evaluation failed half-way is never reused.)
  *jcur = !jok || !d->jacobian_valid;
  // A reused J counts as current: a failure with it cuts the step rather than asking again.
  // (The corrector's own retry at the same gamma then repeats its attempt, a few times a run:
  // cheaper than a fresh J there, docs/model.md.)
  if (*jcur && d->jacobian_valid && step == d->jacobian_step &&
      d->jacobian_reuses < kMaxJacobianReuses) {
    ++d->jacobian_reuses;
    ++d->stats->jacobian_reuses;
  } else if (*jcur) {
    d->jacobian_valid = false;
    if (const int flag = cvode_jacobian(t, y, fy, J, d, tmp1, tmp2)) return flag;
    d->jacobian_valid = true;
    d->jacobian_step = step;
    d->jacobian_reuses = 0;
    ++d->stats->jacobian_evaluations;  // (CVODE's own count includes the reuses)
  }
  d->newton->set_gamma(gamma);
  return 0;
}

void cvode_error_handler(int, const char*, const char*, char* msg, void* user_data) {
  static_cast<CallbackData*>(user_data)->last_error = msg ? msg : "";
}

// The NewtonSystem as a direct SUNLinearSolver; CVODE hands it the matrix cvode_linsys fills.
SUNLinearSolver make_newton_solver(NewtonSystem& system, SUNContext ctx) {
  SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
  if (!ls) return nullptr;
  ls->content = &system;  // not owned
  ls->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  ls->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  ls->ops->setup = [](SUNLinearSolver s, SUNMatrix J) {
    return static_cast<NewtonSystem*>(s->content)->factor(SUNDenseMatrix_Data(J))
               ? SUNLS_SUCCESS
               : SUNLS_LUFACT_FAIL;  // recoverable: CVODE retries with a smaller step
  };
  ls->ops->solve = [](SUNLinearSolver s, SUNMatrix J, N_Vector x, N_Vector b, sunrealtype) {
    static_cast<const NewtonSystem*>(s->content)
        ->solve(SUNDenseMatrix_Data(J), N_VGetArrayPointer(b), N_VGetArrayPointer(x));
    return SUNLS_SUCCESS;
  };
  ls->ops->free = [](SUNLinearSolver s) {
    s->content = nullptr;
    SUNLinSolFreeEmpty(s);
    return SUNLS_SUCCESS;
  };
  return ls;
}

// RAII owner of the SUNDIALS objects of one integration.
class Cvode {
 public:
  explicit Cvode(const Shape& shape) : newton_(shape) {
    const int n = shape.size;
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw SimulationError("SUNContext_Create failed");
    y_ = N_VNew_Serial(n, ctx_);
    // Before CVodeInit: CVODE's vectors are clones of y and inherit the norm.
    if (y_) y_->ops->nvwrmsnorm = divided_wrms_norm;
    atol_ = N_VNew_Serial(n, ctx_);
    dky_ = N_VNew_Serial(n, ctx_);
    for (N_Vector& v : work_) v = N_VNew_Serial(n, ctx_);
    mem_ = CVodeCreate(CV_BDF, ctx_);
    A_ = SUNDenseMatrix(n, n, ctx_);
    if (A_) SUNMatZero(A_);  // the integrals' columns of J
    ls_ = make_newton_solver(newton_, ctx_);
    if (!y_ || !atol_ || !dky_ || !work_[0] || !work_[1] || !mem_ || !A_ || !ls_)
      throw SimulationError("CVODE allocation failed");
  }
  ~Cvode() {
    if (mem_) CVodeFree(&mem_);
    if (ls_) SUNLinSolFree(ls_);
    if (A_) SUNMatDestroy(A_);
    if (dky_) N_VDestroy(dky_);
    for (N_Vector v : work_)
      if (v) N_VDestroy(v);
    if (atol_) N_VDestroy(atol_);
    if (y_) N_VDestroy(y_);
    if (ctx_) SUNContext_Free(&ctx_);
  }
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  void* mem() const { return mem_; }
  N_Vector y() const { return y_; }
  N_Vector atol() const { return atol_; }
  N_Vector dky() const { return dky_; }
  N_Vector work(int i) const { return work_[i]; }  // scratch for error weights and estimates
  SUNMatrix A() const { return A_; }
  SUNLinearSolver ls() const { return ls_; }
  NewtonSystem* newton() { return &newton_; }

 private:
  NewtonSystem newton_;  // content of ls_
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, atol_ = nullptr, dky_ = nullptr;
  std::array<N_Vector, 2> work_{};
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
};

void check_flag(int flag, const char* what) {
  if (flag < 0) throw SimulationError(fmt::format("{} failed with flag {}", what, flag));
}

// Weighted local error estimates |w_k e_k| of the step CVODE took last (all zero after a
// corrector failure: it has no estimate then).
void weighted_local_errors(const Cvode& cv, std::vector<double>& out) {
  out.assign(N_VGetLength(cv.y()), 0.0);
  if (CVodeGetErrWeights(cv.mem(), cv.work(0)) != CV_SUCCESS ||
      CVodeGetEstLocalErrors(cv.mem(), cv.work(1)) != CV_SUCCESS)
    return;
  const double* w = N_VGetArrayPointer(cv.work(0));
  const double* e = N_VGetArrayPointer(cv.work(1));
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = std::abs(w[k] * e[k]);
}

// The three largest of `errors` with their components' names ("" if none is positive).
std::string largest_errors(const std::vector<double>& errors, const System& system) {
  std::vector<int> idx(errors.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return errors[a] > errors[b]; });
  std::string out;
  for (int k = 0; k < std::min<int>(3, idx.size()) && errors[idx[k]] > 0; ++k)
    out += fmt::format("{}{} ({:.3g})", k ? ", " : "", system.component_name(idx[k]),
                       errors[idx[k]]);
  return out;
}

// The integration failed: say when and which components had the largest weighted local errors,
// those of the failed attempt or, where CVODE has none, of the last accepted step.
[[noreturn]] void throw_failure(const Cvode& cv, int flag, const CallbackData& d,
                                const std::vector<double>& accepted_errors, double t_accepted) {
  sunrealtype t = 0;
  CVodeGetCurrentTime(cv.mem(), &t);
  std::vector<double> errors;
  weighted_local_errors(cv, errors);
  std::string worst = largest_errors(errors, *d.system);
  if (worst.empty()) {
    const std::string before = largest_errors(accepted_errors, *d.system);
    worst = before.empty() ? "none estimated"
                           : fmt::format("none in the failed step; in the last accepted one "
                                         "(t = {:.6f} s): {}", t_accepted, before);
  }
  const std::string& rhs_error = d.system->last_error();
  throw SimulationError(fmt::format(
      "CVODE failed at t = {:.6f} s (flag {}): {}{}; largest weighted local errors: {}", t, flag,
      d.last_error.empty() ? "no message" : d.last_error,
      rhs_error.empty() ? "" : " (last right-hand-side error: " + rhs_error + ")", worst));
}

// Adds CVODE's counters since the last (re)initialisation to the run's statistics.
void add_counters(const Cvode& cv, Stats& stats) {
  long netf = 0, nncf = 0, nni = 0, nls = 0;
  CVodeGetNumErrTestFails(cv.mem(), &netf);
  CVodeGetNumNonlinSolvConvFails(cv.mem(), &nncf);
  CVodeGetNumNonlinSolvIters(cv.mem(), &nni);
  CVodeGetNumLinSolvSetups(cv.mem(), &nls);
  stats.error_test_failures += netf;
  stats.convergence_failures += nncf;
  stats.nonlinear_iterations += nni;
  stats.linear_setups += nls;
}

void configure(const Cvode& cv, const Options& opt, System& system, CallbackData& data,
               double t0) {
  double* atol = N_VGetArrayPointer(cv.atol());
  for (int k = 0; k < data.shape.size; ++k) atol[k] = system.absolute_tolerance(k);
  check_flag(CVodeInit(cv.mem(), cvode_rhs, t0, cv.y()), "CVodeInit");
  check_flag(CVodeSVtolerances(cv.mem(), opt.rtol, cv.atol()), "CVodeSVtolerances");
  check_flag(CVodeSetUserData(cv.mem(), &data), "CVodeSetUserData");
  check_flag(CVodeSetErrHandlerFn(cv.mem(), cvode_error_handler, &data), "CVodeSetErrHandlerFn");
  // The dense matrix holds J; no CVodeSetJacFn, which would switch back to CVODE's own
  // linear-system function.
  check_flag(CVodeSetLinearSolver(cv.mem(), cv.ls(), cv.A()), "CVodeSetLinearSolver");
  check_flag(CVodeSetLinSysFn(cv.mem(), cvode_linsys), "CVodeSetLinSysFn");
  check_flag(CVodeSetMaxNumSteps(cv.mem(), opt.max_steps), "CVodeSetMaxNumSteps");
  check_flag(CVodeSetMaxStep(cv.mem(), opt.max_step_s), "CVodeSetMaxStep");
  check_flag(CVodeSetMaxErrTestFails(cv.mem(), 20), "CVodeSetMaxErrTestFails");
  check_flag(CVodeSetMaxConvFails(cv.mem(), 50), "CVodeSetMaxConvFails");
}

// Sets the norm divisor for the integration in this scope.
class NormDivisorScope {
 public:
  explicit NormDivisorScope(int divisor) : saved_(t_norm_divisor) { t_norm_divisor = divisor; }
  ~NormDivisorScope() { t_norm_divisor = saved_; }
  NormDivisorScope(const NormDivisorScope&) = delete;
  NormDivisorScope& operator=(const NormDivisorScope&) = delete;

 private:
  int saved_;
};

// One integration: CVODE's steps, the system's check of each, restarts and outputs.
class Run {
 public:
  Run(System& system, const Options& opt, double t0, const std::vector<double>& y,
      std::span<const double> touts, Stats& stats)
      : shape_(system.shape()),
        norm_(shape_.norm_divisor),
        cv_(shape_),
        data_{.system = &system,
              .shape = shape_,
              .newton = cv_.newton(),
              .cvode_mem = cv_.mem(),
              .stats = &stats},
        opt_(opt),
        wall_(opt.max_wall_s),
        touts_(touts),
        stats_(stats),
        t_(t0),
        y_accepted_(y) {
    std::copy(y.begin(), y.end(), N_VGetArrayPointer(cv_.y()));
    configure(cv_, opt, system, data_, t0);
  }

  /// Integrates to t1, stopping (and restarting) at the system's discontinuities.
  void to(double t1, std::vector<double>& y) {
    // The first output at t0 comes from the initial state itself.
    if (!touts_.empty() && touts_[0] <= t_) {
      data_.system->output(t_, y.data(), AtPoint::kNotEvaluated);
      next_out_ = 1;
    }
    std::vector<double> stops = data_.system->discontinuities(t_, t1);
    stops.push_back(t1);
    for (double tstop : stops) {
      check_flag(CVodeSetStopTime(cv_.mem(), tstop), "CVodeSetStopTime");
      while (t_ < tstop) step(tstop);
      if (tstop < t1) reinit(0.0, std::nullopt);  // CVODE's own initial step
    }
    emit_until(t1);
    const double* yp = N_VGetArrayPointer(cv_.y());
    std::copy(yp, yp + shape_.size, y.begin());
    add_counters(cv_, stats_);
  }

 private:
  void step(double tstop) {
    sunrealtype tret = 0;
    const int flag = CVode(cv_.mem(), tstop, cv_.y(), &tret, CV_ONE_STEP);
    if (flag < 0) throw_failure(cv_, flag, data_, accepted_errors_, t_);
    // One-step mode bypasses CVODE's own step limit: max_steps counts accepted and undone
    // steps together.
    if (stats_.steps + stats_.rejected_steps + 1 > opt_.max_steps)
      throw SimulationError(fmt::format("t = {:.6f} s: more than /solver/max_steps = {} steps",
                                        tret, opt_.max_steps));
    wall_.check(tret);
    if (restarts_here_ < kMaxRestartsPerStep && !agrees(tret)) {
      restart(tstop);
      return;
    }
    restarts_here_ = 0;
    ++stats_.steps;
    t_ = tret;
    weighted_local_errors(cv_, accepted_errors_);
    const double* yp = N_VGetArrayPointer(cv_.y());
    std::copy(yp, yp + shape_.size, y_accepted_.begin());
    // The outputs inside the step first, with the history of its start as its evaluations had
    // it (a history a step ahead reads a loading contact on its unloading branch).
    emit_until(t_);
    // CVODE's last evaluation was the corrector's last iterate at t_.
    data_.system->accept_step(t_, yp, AtPoint::kLastCorrector);
  }

  bool agrees(double tret) {
    CVodeGetDky(cv_.mem(), tret, 1, cv_.dky());
    return data_.system->step_agrees(tret, N_VGetArrayPointer(cv_.y()),
                                     N_VGetArrayPointer(cv_.dky()));
  }

  // Undoes a step the system disagrees with: CVODE restarts from the last accepted step with a
  // new Jacobian and a tenth of the failed step (a hundredth, a thousandth at the next tries).
  void restart(double tstop) {
    if (restarts_here_ == 0) CVodeGetLastStep(cv_.mem(), &h_restart_);
    ++restarts_here_;
    ++stats_.rejected_steps;
    std::copy(y_accepted_.begin(), y_accepted_.end(), N_VGetArrayPointer(cv_.y()));
    reinit(h_restart_ * std::pow(0.1, restarts_here_), tstop);
    data_.jacobian_valid = false;
  }

  // Reinitialises CVODE at the last accepted state (its counters are kept first).
  void reinit(double initial_step, std::optional<double> tstop) {
    add_counters(cv_, stats_);  // CVodeReInit zeroes them
    check_flag(CVodeReInit(cv_.mem(), t_, cv_.y()), "CVodeReInit");
    data_.jacobian_step = -1;  // the step count starts again
    if (tstop) check_flag(CVodeSetStopTime(cv_.mem(), *tstop), "CVodeSetStopTime");
    check_flag(CVodeSetInitStep(cv_.mem(), initial_step), "CVodeSetInitStep");
  }

  void emit_until(double t_reached) {
    while (next_out_ < touts_.size() &&
           touts_[next_out_] <= t_reached * (1 + 1e-14) + 1e-15) {
      const double to = std::min(touts_[next_out_], t_reached);
      CVodeGetDky(cv_.mem(), to, 0, cv_.dky());
      data_.system->output(to, N_VGetArrayPointer(cv_.dky()), AtPoint::kNotEvaluated);
      ++next_out_;
    }
  }

  Shape shape_;
  NormDivisorScope norm_;
  Cvode cv_;
  CallbackData data_;
  const Options& opt_;
  WallClockLimit wall_;
  std::span<const double> touts_;
  Stats& stats_;
  double t_;
  std::vector<double> y_accepted_;  // the state at the end of the last accepted step
  std::vector<double> accepted_errors_;  // its weighted local error estimates
  std::size_t next_out_ = 0;
  int restarts_here_ = 0;  // consecutive restarts from the same step
  double h_restart_ = 0;   // the step that failed first, from which the restarts' steps are cut
};

}  // namespace

void integrate_cvode(System& system, const Options& opt, double t0, double t1,
                     std::vector<double>& y, std::span<const double> touts, Stats& stats) {
  PSOS_CHECK(static_cast<int>(y.size()) == system.shape().size, "state of {} components, shape {}",
             y.size(), system.shape().size);
  Run run(system, opt, t0, y, touts, stats);
  run.to(t1, y);
}

}  // namespace psos::ode
