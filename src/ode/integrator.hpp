// Time integration of an ode::System: SUNDIALS CVODE (BDF with a Newton corrector whose linear
// systems are solved by block elimination over the system's Shape) and the classical fixed-step
// Runge-Kutta method as a baseline and cross-check.
#pragma once

#include <chrono>
#include <span>
#include <vector>

#include "ode/system.hpp"

namespace psos::ode {

enum class Method { kCvode, kRk4 };

struct Options {
  Method method = Method::kCvode;
  double rtol = 1e-6;
  double max_step_s = 5e-4;   // CVODE
  int max_steps = 20000;      // accepted and undone steps together
  double max_wall_s = 600;    // wall-clock limit of one integrate() call, s
  double fixed_step_s = 1e-5;  // RK4 (rounded so that it divides the interval)
};

/// What an integration did (counters are totals over its restarts).
struct Stats {
  long steps = 0;                 // accepted steps
  long rejected_steps = 0;        // steps undone because System::step_agrees said no (CVODE)
  long jacobian_evaluations = 0;  // CVODE: difference-quotient Jacobians evaluated
  long jacobian_reuses = 0;       // CVODE: requests for a new J served by the current one
  long error_test_failures = 0;
  long convergence_failures = 0;
  long nonlinear_iterations = 0;  // CVODE: Newton iterations of the corrector
  long linear_setups = 0;         // CVODE: factorisations of the Newton matrix
};

/// Throws SimulationError once more than max_wall_s of wall-clock time has passed since it was
/// made (a study never waits forever on one case).
class WallClockLimit {
 public:
  explicit WallClockLimit(double max_wall_s);
  void check(double t) const;

 private:
  double max_wall_s_;
  std::chrono::steady_clock::time_point deadline_;
};

/// Output times t0 + k dt in [t0, t1] (none if dt <= 0).
std::vector<double> output_times(double t0, double t1, double dt);

/// Integrates `system` from t0 to t1, y (size shape().size) holding the state at t0 on entry and
/// at t1 on return; calls system.output at each of `touts` (increasing, within [t0, t1]).
/// Throws SimulationError saying when and why if the integration fails.
void integrate(System& system, const Options& options, double t0, double t1,
               std::vector<double>& y, std::span<const double> touts, Stats& stats);

}  // namespace psos::ode
