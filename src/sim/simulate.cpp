#include "sim/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string_view>

#include "base/error.hpp"
#include "base/units.hpp"
#include "criteria/metrics.hpp"
#include "sim/body_loads.hpp"
#include "sim/dynamics.hpp"
#include "sim/element_law.hpp"
#include "sim/occupant.hpp"
#include "sim/penetration.hpp"
#include "sim/seating.hpp"

namespace psos {

namespace {

// Column recorder: the first sample defines the columns, later samples append in order. Names
// are views: nothing is allocated per row beyond the column storage, reserved for
// `expected_rows` after the first row.
class Recorder {
 public:
  Recorder(TimeSeries& ts, std::size_t expected_rows) : ts_(ts), expected_rows_(expected_rows) {}
  void begin_row() { col_ = 0; }
  void add(std::string_view name, double v) {
    if (first_) {
      ts_.names.emplace_back(name);
      ts_.columns.emplace_back();
    }
    // Comparing a view with the stored name allocates nothing; it keeps the order check per row.
    PSOS_CHECK(col_ < ts_.columns.size() && ts_.names[col_] == name, "column {} out of order",
               name);
    ts_.columns[col_++].push_back(v);
  }
  /// As add(), with the name built only for the first row (later rows keep the column order).
  template <typename... Args>
  void add_f(double v, fmt::format_string<Args...> pattern, Args&&... args) {
    if (first_) {
      add(fmt::format(pattern, std::forward<Args>(args)...), v);
      return;
    }
    PSOS_CHECK(col_ < ts_.columns.size(), "more columns than in the first row ({})",
               ts_.columns.size());
    ts_.columns[col_++].push_back(v);
  }
  void end_row() {
    PSOS_CHECK(col_ == ts_.columns.size(), "row with {} columns, the first row had {}", col_,
               ts_.columns.size());
    if (first_)
      for (auto& c : ts_.columns) c.reserve(expected_rows_);
    first_ = false;
  }

 private:
  TimeSeries& ts_;
  std::size_t expected_rows_;
  std::size_t col_ = 0;
  bool first_ = true;
};

void record_belt(Recorder& rec, const StateVector& ys, const BeltSolution& b) {
  for (int j = 0; j < 5; ++j) rec.add_f(b.F_b[j], "F_b{}_N", j + 1);
  for (int i = 0; i < 3; ++i) rec.add_f(b.F_a[i], "F_a{}_N", i + 1);
  for (int i = 0; i < 3; ++i) rec.add_f(b.F_c[i], "F_c{}_N", i + 1);
  for (int j = 0; j < 5; ++j) rec.add_f(b.strain[j], "strain_b{}", j + 1);
  for (int k : {kDeflC1, kDeflC2, kDeflC3, kDeflA1, kDeflA2, kDeflA3, kGlideB12, kGlideB23,
                kGlideB34, kGlideB45})
    rec.add_f(ys[kIdxBelt + k], "{}_m", kBeltUnknownNames[k]);
  rec.add("belt_residual_N", b.residual_max_N);
  for (int k = 0; k < 4; ++k) rec.add_f(static_cast<int>(b.mode[k]), "glide_mode_B{}", k + 2);
  for (int k = 0; k < 4; ++k) rec.add_f(b.wrap_rad[k], "wrap_B{}_rad", k + 2);
  for (int j = 0; j < 5; ++j) rec.add_f(b.length_m[j], "length_b{}_m", j + 1);
  for (int j = 0; j < 5; ++j) rec.add_f(b.rest_length_m[j], "rest_length_b{}_m", j + 1);
}

bool has_hardware(const BeltParams& belt) {
  return belt.enabled && (belt.retractor.present || !belt.pretensioners.empty());
}

// The belt hardware's columns (docs/restraints.md): pay-out, spool, lock, pretensioners, limiter.
// The history may be a step ahead of an interpolated output time: events count from their time.
void record_hardware(Recorder& rec, const Model& model, const RetractorHistory& h, double t,
                     const StateVector& ys, const StateVector& y0, const BeltSolution& b) {
  const double p = ys[kIdxBelt + kPayoutA1];
  const bool fired = h.fired && t >= h.fire_time_s;
  const double spool_pull_in = fired ? std::max(0.0, h.fire_payout_m - p) : 0.0;
  rec.add("payout_mm", 1000 * p);
  rec.add("spool_webbing_m", model.belt.retractor.spool_webbing_m - p);
  rec.add("retractor_locked", h.triggered && t >= h.trigger_time_s ? 1.0 : 0.0);
  rec.add("spool_force_N", model.belt.retractor.present ? b.spool.elastic_N : 0.0);
  rec.add("pretensioner_pull_in_mm",
          1000 * (spool_pull_in + b.buckle_pull_in_m + b.anchor_pull_in_m));
  rec.add("pretensioner_force_N", b.spool.pretensioner_N);
  rec.add("limiter_stage", b.spool.limiter_stage);
  rec.add("limiter_work_J", ys[kIdxLimiterWork] - y0[kIdxLimiterWork]);
  rec.add("pretensioner_work_J", ys[kIdxPretensionerWork] - y0[kIdxPretensionerWork]);
}

void record_body(Recorder& rec, const Evaluation& ev) {
  const Kinematics& kin = ev.kin;
  const Vec2 a_head = ev.a_Vcm_rel[kHead] + ev.a_V;
  const Vec2 a_chest = ev.a_Vcm_rel[kThorax] + ev.a_V;
  rec.add("head_acc_res_g", a_head.norm() / kStandardGravity_mps2);
  rec.add("chest_acc_res_g", a_chest.norm() / kStandardGravity_mps2);
  rec.add("chest_acc_x_mps2", a_chest.x());
  rec.add("chest_acc_z_mps2", a_chest.y());
  rec.add("head_acc_x_mps2", a_head.x());
  rec.add("head_acc_z_mps2", a_head.y());
  rec.add("vehicle_acc_x_mps2", ev.a_V.x());
  for (int s = 0; s < kNumSegments; ++s) {
    rec.add_f(kin.p_Vo[s].x(), "seg{}_x_m", s + 1);
    rec.add_f(kin.p_Vo[s].y(), "seg{}_z_m", s + 1);
    rec.add_f(kin.theta[s], "seg{}_angle_rad", s + 1);
  }
  rec.add("head_cg_x_m", kin.p_Vcm[kHead].x());
  rec.add("head_cg_z_m", kin.p_Vcm[kHead].y());
  for (int k = 0; k < 6; ++k) {
    rec.add_f(ev.belt.p_VB[k].x(), "B{}_x_m", k + 1);
    rec.add_f(ev.belt.p_VB[k].y(), "B{}_z_m", k + 1);
  }
}

// What a dummy's load cells would read: upper neck (with a condyle landmark) and femur.
void record_body_loads(Recorder& rec, const Model& model, const Evaluation& ev,
                       const std::optional<Vec2>& condyle) {
  if (condyle) {
    const NeckLoad n = upper_neck_load(model, ev, *condyle);
    rec.add("neck_Fx_N", n.Fx_N);
    rec.add("neck_Fz_N", n.Fz_N);
    rec.add("neck_My_Nm", n.My_Nm);
  }
  rec.add("femur_F_N", femur_axial_force_N(model, ev));
}

// Energy still recoverable from webbing and anchors at the end of a run.
double recoverable_belt_energy(const Model& model, Data& data, const StateVector& y) {
  if (!data.phase.belt_active) return 0;
  StateVector yd;
  evaluate(model, data, model.solver.end_time_s, y, data.out, yd);
  const BeltSolution& b = data.out.belt;
  const BeltHistory& h = data.history.belt;
  double e = 0;
  for (int j = 0; j < 5; ++j)
    e += b.rest_length_m[j] * recoverable_energy(model.belt.webbing[j], b.strain[j],
                                                 h.strain_max[j]);
  for (int i = 0; i < 3; ++i)
    e += recoverable_energy(model.belt.anchor[i], y[kIdxBelt + kDeflA1 + i], h.anchor_max[i]);
  // The locked spool's film deflection (the limiter's pay-out is permanent).
  const RetractorHistory& r = h.retractor;
  if (model.belt.retractor.present && r.triggered) {
    const double film = y[kIdxBelt + kPayoutA1] - r.lock_point_m - r.limiter_payout_m;
    if (film > 0)
      e += recoverable_energy(model.belt.retractor.film_spool, film, r.film_max_m);
  }
  return e;
}

// Bookkeeping integrals and momenta over the run, for the conservation checks.
void balance_diagnostics(const Model& model, const Phase& phase, const StateVector& y0,
                         const StateVector& y, Diagnostics& d) {
  d.energy_dissipated_J = y[kIdxDissipated] - y0[kIdxDissipated];
  d.impulse_Ns = {y[kIdxImpulse] - y0[kIdxImpulse], y[kIdxImpulse + 1] - y0[kIdxImpulse + 1]};
  Kinematics k0, k1;
  forward_kinematics(model, y0.segment<kNumDof>(kIdxQ), y0.segment<kNumDof>(kIdxQd), k0);
  forward_kinematics(model, y.segment<kNumDof>(kIdxQ), y.segment<kNumDof>(kIdxQd), k1);
  const MassCentre m0 = mass_centre(model, k0), m1 = mass_centre(model, k1);
  d.momentum_change_Ns = m1.mass_kg * (m1.v_V - m0.v_V);
  // Impulse of gravity and inertial load: m (g - a_V) integrated over the run.
  const double T = model.solver.end_time_s;
  const double dvx = phase.pulse_active ? model.pulse.ax_mps2.integral(0.0, T) : 0.0;
  const double dvz = phase.pulse_active && !model.pulse.az_mps2.empty()
                         ? model.pulse.az_mps2.integral(0.0, T)
                         : 0.0;
  d.body_load_impulse_Ns = m1.mass_kg * Vec2(-dvx, -model.gravity_mps2 * T - dvz);
}

SimulationResult run_crash(const Model& model, Data& data, StateVector y) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  SimulationResult res;
  res.contact_force_peak_N.assign(model.contacts.size(), 0.0);
  const StateVector y0 = y;
  // Rows at 0, dt, 2 dt, ... up to the end time (a hint only: more rows still fit).
  const double dt_out = model.output.interval_s;
  const std::size_t expected_rows =
      dt_out > 0 ? static_cast<std::size_t>(model.solver.end_time_s / dt_out) + 2 : 1;
  Recorder rec(res.series, expected_rows);
  const std::vector<ContactPair> uncontacted = uncontacted_pairs(model);
  const std::optional<Vec2> condyle = occipital_condyle(model);
  double penetration_m = 0;
  const OutputFn output = [&](double t, const StateVector& ys, const Evaluation& ev) {
    rec.begin_row();
    rec.add("t_s", t);
    record_belt(rec, ys, ev.belt);
    record_body(rec, ev);
    record_body_loads(rec, model, ev, condyle);
    for (std::size_t c = 0; c < model.contacts.size(); ++c) {
      const auto& pair = model.contacts[c];
      const double fn = ev.contacts[c].active ? ev.contacts[c].normal_N : 0.0;
      rec.add_f(fn, "contact_{}_{}_N", model.ellipses[pair.ellipse].name,
                model.surfaces[pair.surface].name);
      res.contact_force_peak_N[c] = std::max(res.contact_force_peak_N[c], fn);
    }
    rec.add("belt_work_J", ys[kIdxBeltWork] - y0[kIdxBeltWork]);
    if (has_hardware(model.belt))
      record_hardware(rec, model, data.history.belt.retractor, t, ys, y0, ev.belt);
    rec.end_row();
    penetration_m = std::max(penetration_m, deepest_uncontacted_penetration_m(model, uncontacted, ev.kin));
  };
  Diagnostics& d = res.diagnostics;
  integrate_phase(model, data, 0.0, model.solver.end_time_s, y, dt_out, output, d.solver);
  d.evaluations = data.counters;
  d.uncontacted_penetration_peak_mm = 1000 * penetration_m;
  const double recoverable = recoverable_belt_energy(model, data, y);
  balance_diagnostics(model, data.phase, y0, y, d);
  res.final_state = y;
  // The pretensioners' work enters the belt system beside the body's.
  const double belt_work_J = y[kIdxBeltWork] - y0[kIdxBeltWork] + y[kIdxPretensionerWork] -
                             y0[kIdxPretensionerWork];
  res.metrics = compute_metrics(res.series, {.output_interval_s = dt_out,
                                             .dummy = criteria_dummy(model),
                                             .belt_energy_dissipated_J = belt_work_J - recoverable,
                                             .reference = model.reference_test.get()});
  d.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return res;
}

// The crash phase's right-hand side at t = 0 with the settled state at rest: the largest segment
// acceleration (g) and the seat back's normal force.
struct InitialState {
  double imbalance_g = 0;
  double seat_back_force_N = 0;
};
InitialState initial_state_diagnostics(const Model& model, Data& data, const StateVector& y) {
  StateVector yd;
  evaluate(model, data, 0.0, y, data.out, yd);
  InitialState s;
  for (const Vec2& a : data.out.a_Vcm_rel)
    s.imbalance_g = std::max(s.imbalance_g, a.norm() / kStandardGravity_mps2);
  for (std::size_t c = 0; c < model.contacts.size(); ++c)
    if (model.contacts[c].surface == model.seat.back && data.out.contacts[c].active)
      s.seat_back_force_N += data.out.contacts[c].normal_N;
  return s;
}

}  // namespace

ode::Options integrator_options(const SolverParams& s) {
  return {.method = s.method == SolverParams::Method::kRk4 ? ode::Method::kRk4 : ode::Method::kCvode,
          .rtol = s.rtol,
          .max_step_s = s.max_step_s,
          .max_steps = s.max_steps,
          .max_wall_s = s.max_wall_s,
          .fixed_step_s = s.step_s};
}

void integrate_phase(const Model& model, Data& data, double t0, double t1, StateVector& y,
                     double output_interval_s, const OutputFn& output, ode::Stats& stats) {
  OccupantSystem system(model, data, y, output);
  std::vector<double> packed = system.pack(y);
  const std::vector<double> touts =
      output ? ode::output_times(t0, t1, output_interval_s) : std::vector<double>{};
  ode::integrate(system, integrator_options(model.solver), t0, t1, packed, touts, stats);
  system.unpack(packed, y);
}

SettledState settled_state(const Model& model) {
  SettledState s;
  s.y = settle(model, &s.steps);
  return s;
}

SimulationResult simulate(const Model& model) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  SimulationResult res = simulate(model, settled_state(model));
  res.diagnostics.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return res;
}

Data crash_phase_data(const Model& model, const StateVector& y) {
  Data data;
  // The settled contact depths start the crash phase's history (a posture come to rest).
  data.history = fresh_history(model);
  update_history(model, Phase{}, y, data.history);
  data.phase.pulse_active = true;
  data.phase.belt_active = model.belt.enabled;
  if (data.phase.belt_active) {
    Kinematics kin;
    forward_kinematics(model, y.segment<kNumDof>(kIdxQ), VecN::Zero(), kin);
    const BeltBodyPoints c = belt_body_points(model, kin);
    data.phase.belt_fit = fit_belt(model.belt, c.p_VC, c.theta_C);
    data.phase.belt_fit.schedule =
        hardware_schedule(model.belt.retractor, model.belt.pretensioners, model.pulse.ax_mps2);
  }
  return data;
}

SimulationResult simulate(const Model& model, const SettledState& settled) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const StateVector& y = settled.y;
  Data data = crash_phase_data(model, y);
  const InitialState initial = initial_state_diagnostics(model, data, y);
  SimulationResult res = run_crash(model, data, y);
  res.diagnostics.settle_steps = settled.steps;
  res.diagnostics.initial_imbalance_g = initial.imbalance_g;
  res.diagnostics.initial_seat_back_force_N = initial.seat_back_force_N;
  res.diagnostics.seat_track_m = model.seat.track_m;
  res.diagnostics.upper_anchor_height_adjust_m = model.belt.a1_height_adjust_m;
  res.diagnostics.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return res;
}

SimulationResult simulate_from(const Model& model, const StateVector& y0, bool pulse_active) {
  Data data;
  data.history = fresh_history(model);
  data.phase.pulse_active = pulse_active;
  data.phase.belt_active = false;
  return run_crash(model, data, y0);
}

}  // namespace psos
