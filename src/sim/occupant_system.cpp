#include "sim/occupant_system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>

#include "base/error.hpp"
#include "sim/dynamics.hpp"

namespace psos {

namespace {

// Largest residual of equations (1) that a right-hand side may leave (N): the belt solve reaches
// about 1e-9 (10 + force) N; 10 mN is the dead zone of the stick/slip switching.
constexpr double kBeltResidualLimit_N = 1e-2;

// A CVODE step's belt rates (its derivative at the step's end) must be those of the corrector's
// last evaluation, within 2 m/s beyond half the rate: a stale Jacobian after a change of glide
// modes can let the corrector converge falsely (docs/model.md, belt-rate check).
constexpr double kBeltRateMismatch_mps = 2.0;

bool belt_rates_disagree(const double* ydot, const BeltSolution& corrector) {
  for (int k = 0; k < kBeltUnknowns; ++k) {
    const double integrated = ydot[kIdxBelt + k], rhs = corrector.u_dot[k];
    if (std::abs(integrated - rhs) > kBeltRateMismatch_mps + 0.5 * std::abs(rhs)) return true;
  }
  return false;
}

// A residual with the shoulder belt folded past a right angle over B2 or B3 (the lap belt's B4
// and B5 fold by nearly 180 degrees as a rule) is the node model's limit (docs/model.md, Limits).
std::string fold_note(const BeltSolution& b) {
  const auto& w = b.wrap_rad;
  if (!(std::max(w[0], w[1]) > 0.5 * M_PI)) return "";
  return fmt::format("; the shoulder belt folds past a right angle (wrap at B2..B5 {:.2f}, {:.2f}, "
                     "{:.2f}, {:.2f} rad), beyond the node model: docs/model.md, Limits",
                     w[0], w[1], w[2], w[3]);
}

}  // namespace

OccupantSystem::OccupantSystem(const Model& model, Data& data, const StateVector& y0,
                               OutputFn output)
    : model_(model), data_(data), output_(std::move(output)), y_full_(y0), y_base_(y0) {
  // Without the belt nothing depends on u (it relaxes to zero from zero): it is left out.
  for (int i = 0; i < kStateSize; ++i)
    if (data_.phase.belt_active || i < kIdxBelt || i >= kIdxDissipated) full_.push_back(i);
}

std::vector<double> OccupantSystem::pack(const StateVector& y) const {
  std::vector<double> p(full_.size());
  for (std::size_t k = 0; k < full_.size(); ++k) p[k] = y[full_[k]];
  return p;
}

void OccupantSystem::unpack(const double* p, StateVector& y) const {
  for (std::size_t k = 0; k < full_.size(); ++k) y[full_[k]] = p[k];
}

void OccupantSystem::unpack(const std::vector<double>& packed, StateVector& y) const {
  unpack(packed.data(), y);
}

ode::Shape OccupantSystem::shape() const {
  const int n = static_cast<int>(full_.size());
  // The tolerances mean the same with and without the belt unknowns: the norm divides by the
  // 31 physical components whichever are integrated (the left-out ones have no error).
  return {.size = n,
          .second_order = kNumDof,
          .dynamic = n - (kStateSize - kIdxDissipated),
          .norm_divisor = kPhysicalComponents};
}

double OccupantSystem::absolute_tolerance(int k) const {
  const SolverParams& sp = model_.solver;
  const int i = full_[k];
  if (i < kIdxQd) return sp.atol_position_m;
  if (i < kIdxBelt) return sp.atol_velocity_mps;
  if (i < kIdxDissipated) return sp.atol_belt;
  return 1e3;  // bookkeeping integrals take no part in step-size control
}

std::string OccupantSystem::component_name(int k) const { return state_name(full_[k]); }

std::vector<double> OccupantSystem::discontinuities(double t0, double t1) const {
  std::vector<double> ts;
  if (data_.phase.pulse_active)
    for (double tb : model_.pulse.breakpoints_s)
      if (tb > t0 && tb < t1) ts.push_back(tb);
  // The belt hardware's events start at fixed times: lock trigger, firing, end of a stroke.
  if (data_.phase.belt_active) {
    const HardwareSchedule& s = data_.phase.belt_fit.schedule;
    std::vector<double> events = {s.lock_trigger_s, model_.belt.retractor.limiter.switch_time_s};
    for (std::size_t i = 0; i < s.fire_s.size(); ++i) {
      events.push_back(s.fire_s[i]);
      events.push_back(s.fire_s[i] + model_.belt.pretensioners[i].duration_s);
    }
    for (double te : events)
      if (te > t0 && te < t1) ts.push_back(te);
    std::sort(ts.begin(), ts.end());
  }
  return ts;
}

// Runs `stages` (which evaluate into an Evaluation and a full derivative) as a C callback must:
// SimulationErrors are recoverable, anything else fatal, nothing escapes.
template <typename Stages>
ode::Status OccupantSystem::guarded(double t, Stages&& stages) {
  try {
    return stages();
  } catch (const SimulationError& e) {
    error_ = e.what();
    return ode::Status::kRecoverable;
  } catch (const std::exception& e) {
    error_ = e.what();
    return ode::Status::kFatal;
  } catch (...) {
    error_ = fmt::format("t = {:.6f} s: unknown exception in the right-hand side", t);
    return ode::Status::kFatal;
  }
}

// Counts an evaluation, rejects unusable belt solves and non-finite derivatives, packs ydot.
ode::Status OccupantSystem::finish(const Evaluation& ev, const StateVector& yd, double* ydot) {
  ++data_.counters.rhs_evaluations;
  // Rates from a belt solve that leaves equations (1) unsatisfied mean nothing: a smaller step.
  if (data_.phase.belt_active && ev.belt.residual_max_N > kBeltResidualLimit_N) {
    error_ = fmt::format("t = {:.6f} s: belt equations (1) left a residual of {:.3g} N (limit {} N){}",
                         ev.t, ev.belt.residual_max_N, kBeltResidualLimit_N, fold_note(ev.belt));
    return ode::Status::kRecoverable;
  }
  // Every evaluation counts for the belt diagnostics (an upper bound at the accepted steps).
  data_.counters.record(ev);
  if (!ev.belt.converged) ++data_.counters.belt_unconverged;
  for (std::size_t k = 0; k < full_.size(); ++k) {
    ydot[k] = yd[full_[k]];
    if (!std::isfinite(ydot[k])) {
      error_ = fmt::format("non-finite derivative of {} at t = {:.6f} s", state_name(full_[k]),
                           ev.t);
      return ode::Status::kRecoverable;
    }
  }
  return ode::Status::kOk;
}

ode::Status OccupantSystem::rhs(double t, const double* y, double* ydot) {
  return guarded(t, [&] {
    unpack(y, y_full_);
    StateVector yd;
    evaluate(model_, data_, t, y_full_, data_.ev, yd);
    return finish(data_.ev, yd, ydot);
  });
}

void OccupantSystem::begin_jacobian(double, const double* y_base) {
  unpack(y_base, y_base_);
  column_position_at_base_ = column_velocity_at_base_ = column_belt_at_base_ = false;
}

// A column of q reruns every stage; one of q' keeps the base point's positions; one of a node
// unknown also its velocities; one of a gliding distance also the belt's node geometry.
ode::Status OccupantSystem::jacobian_column(double t, const double* y, int j, double* ydot) {
  return guarded(t, [&] {
    Evaluation& ev = data_.column;
    ev.t = t;
    unpack(y, y_full_);
    const int i = full_[j];
    const bool belt = data_.phase.belt_active;
    const BeltVector u = y_full_.segment<kBeltUnknowns>(kIdxBelt);
    auto base_position = [&] {
      if (column_position_at_base_) return;
      position(model_, data_, y_base_.segment<kNumDof>(kIdxQ), ev);
      column_position_at_base_ = true;
      column_velocity_at_base_ = column_belt_at_base_ = false;  // they follow the positions
    };
    auto base_velocity = [&] {
      if (column_velocity_at_base_) return;
      velocity(model_, data_, t, y_base_.segment<kNumDof>(kIdxQd), ev);
      column_velocity_at_base_ = true;
    };
    auto base_belt = [&] {
      if (!belt || column_belt_at_base_) return;
      belt_position(model_, data_, y_base_.segment<kBeltUnknowns>(kIdxBelt), ev);
      column_belt_at_base_ = true;
    };
    if (i < kIdxQd) {  // q: every stage
      position(model_, data_, y_full_.segment<kNumDof>(kIdxQ), ev);
      if (belt) belt_position(model_, data_, u, ev);
      velocity(model_, data_, t, y_full_.segment<kNumDof>(kIdxQd), ev);
      column_position_at_base_ = column_velocity_at_base_ = column_belt_at_base_ = false;
    } else if (i < kIdxBelt) {  // q'
      base_position();
      base_belt();
      velocity(model_, data_, t, y_full_.segment<kNumDof>(kIdxQd), ev);
      column_velocity_at_base_ = false;
    } else if (moves_belt_nodes(i - kIdxBelt)) {  // a node unknown
      base_position();
      base_velocity();
      belt_position(model_, data_, u, ev);
      column_belt_at_base_ = false;
    } else {  // a gliding distance
      base_position();
      base_velocity();
      base_belt();
    }
    forces(model_, data_, u, ev);
    acceleration(model_, data_, ev);
    StateVector yd;
    state_derivative(ev, yd);
    return finish(ev, yd, ydot);
  });
}

bool OccupantSystem::step_agrees(double, const double*, const double* ydot) {
  return !data_.phase.belt_active || !belt_rates_disagree(ydot, data_.ev.belt);
}

void OccupantSystem::accept_step(double t, const double* y, ode::AtPoint at) {
  unpack(y, y_full_);
  // The contact depths and strains of the last evaluation at t serve the history (at the
  // corrector's iterate they differ from y's by less than its convergence test).
  if (at != ode::AtPoint::kNotEvaluated && data_.ev.t == t)
    update_history(model_, data_.phase, data_.ev, y_full_, data_.history);
  else
    update_history(model_, data_.phase, y_full_, data_.history, t,
                   data_.ev.belt.u_dot[kPayoutA1]);
  // The last evaluation (for CVODE the corrector's last iterate) gives the glide modes and
  // element directions where the next step's belt solves start.
  if (data_.phase.belt_active) remember_belt_solution(data_.ev.belt, data_.history.belt);
}

void OccupantSystem::output(double t, const double* y, ode::AtPoint at) {
  unpack(y, y_full_);
  const Evaluation* ev = &data_.ev;
  if (at != ode::AtPoint::kLastRhs) {
    StateVector yd;
    evaluate(model_, data_, t, y_full_, data_.out, yd);
    data_.counters.record(data_.out);
    ev = &data_.out;
  }
  if (output_) output_(t, y_full_, *ev);
}

}  // namespace psos
