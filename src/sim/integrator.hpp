// Time integration of the occupant ODE: SUNDIALS CVODE (BDF, dense direct linear solver) and a
// fixed-step classical Runge-Kutta method as a baseline and cross-check.
#pragma once

#include <functional>
#include <vector>

#include "sim/dynamics.hpp"

namespace psos {

struct IntegrationStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;  // CVODE: difference-quotient Jacobians (one rhs per column)
  long error_test_failures = 0;
  long convergence_failures = 0;
  long nonlinear_iterations = 0;  // CVODE: Newton iterations (one rhs each)
  long linear_setups = 0;         // CVODE: LU factorisations of I - gamma J
  double belt_residual_max_N = 0;
  double belt_residual_max_time_s = 0;
  long belt_unconverged = 0;
  long belt_restarts = 0;       // steps undone because their belt rates disagreed (CVODE)

  /// Records the belt residual of an evaluation at an accepted step or output time.
  void record(const Evaluation& ev) {
    if (ev.belt.residual_max_N > belt_residual_max_N) {
      belt_residual_max_N = ev.belt.residual_max_N;
      belt_residual_max_time_s = ev.t;
    }
  }  // evaluations whose stick/slip iteration did not settle
};

/// Called at every output time with the state and the evaluation there.
using OutputFn = std::function<void(double t, const StateVector& y, const Evaluation& ev)>;

/// Integrates from t0 to t1 starting from y, updating `history` after every accepted step and
/// calling `output` at t0 + k * output_interval (k = 0, 1, ...; output may be empty).
/// Throws SimulationError saying when and why if the integration fails.
void integrate(const Model& model, const RunSetup& setup, History& history, double t0,
               double t1, StateVector& y, double output_interval, const OutputFn& output,
               IntegrationStats& stats);

}  // namespace psos
