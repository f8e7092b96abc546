// simulate(model): the pure function from a model to its results. No global state, so load cases
// run in parallel.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/time_series.hpp"
#include "ode/integrator.hpp"
#include "sim/data.hpp"
#include "sim/model.hpp"
#include "sim/occupant_system.hpp"
#include "sim/seating.hpp"
#include "sim/state.hpp"

namespace psos {

struct Diagnostics {
  ode::Stats solver;                // the crash phase's integration
  EvaluationCounters evaluations;   // its right-hand sides and belt residuals
  long settle_steps = 0;
  double initial_imbalance_g = 0;        // largest segment acceleration at t = 0, at rest
  double initial_seat_back_force_N = 0;  // seat back's normal force at t = 0
  double seat_track_m = 0;               // the seat track position used (by occupant or set)
  double upper_anchor_height_adjust_m = 0;  // the D-ring height adjuster's setting used
  double uncontacted_penetration_peak_mm = 0;  // deepest penetration without a contact pair
  double wall_time_s = 0;
  double energy_dissipated_J = 0;   // joints and contacts (bookkeeping state)
  Vec2 impulse_Ns{0, 0};            // of belt and vehicle contacts on the occupant
  Vec2 momentum_change_Ns{0, 0};    // of the occupant, relative to the vehicle frame's motion
  Vec2 body_load_impulse_Ns{0, 0};  // of gravity and the inertial load
};

struct SimulationResult {
  TimeSeries series;
  std::map<std::string, double> metrics;  // summary.json "metrics"
  Diagnostics diagnostics;
  std::vector<double> contact_force_peak_N;  // per contact pair
  StateVector final_state;
};

/// The integrator settings of the model's solver block.
ode::Options integrator_options(const SolverParams& solver);

/// Integrates one phase of a run (data.phase) from t0 to t1, y holding the full state, with
/// outputs every `output_interval_s` (none if 0 or without `output`).
void integrate_phase(const Model& model, Data& data, double t0, double t1, StateVector& y,
                     double output_interval_s, const OutputFn& output, ode::Stats& stats);

/// The occupant settled on the seat (settle()) and the steps that took.
struct SettledState {
  StateVector y;
  long steps = 0;
};
SettledState settled_state(const Model& model);

/// The per-run data at the crash phase's start from the settled state y: the history of y's
/// contact depths, the pulse on, and with the belt its fit and hardware schedule at t = 0.
Data crash_phase_data(const Model& model, const StateVector& y);

/// Runs the crash phase from the settled posture: belt fitted at t = 0, pulse applied.
SimulationResult simulate(const Model& model);
/// As simulate(model), from the posture settled_state(model) gave (for the same occupant and
/// seat, whatever belt, pulse and outputs); its wall_time_s leaves the settling out.
SimulationResult simulate(const Model& model, const SettledState& settled);

/// Runs from a given initial state without settling and without the belt (physics tests).
SimulationResult simulate_from(const Model& model, const StateVector& y0, bool pulse_active);

}  // namespace psos
