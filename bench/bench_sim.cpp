// Speed of the simulation core: one right-hand side, whole runs with CVODE and with the RK4
// baseline. Figures are medians of repetitions; compare ratios measured in the same run.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "sim/dynamics.hpp"
#include "sim/simulate.hpp"
#include "timed_system.hpp"

namespace {

psos::Model load(const char* name, std::vector<std::string> sets = {}) {
  sets.push_back("/output/isomme=false");
  return psos::load_model(std::string(PSOS_SOURCE_DIR) + "/configs/" + name, sets);
}

// One right-hand-side evaluation of the unbelted model in the settled posture with velocities.
void BM_RhsUnbelted(benchmark::State& state) {
  const psos::Model model = load("unbelted.json");
  psos::StateVector y = psos::settle(model);
  for (int i = psos::kIdxQd; i < psos::kIdxBelt; ++i) y[i] = 0.3 * ((i % 3) - 1);
  psos::Data data;
  data.history = psos::fresh_history(model);
  psos::StateVector yd;
  double t = 0.03;
  for (auto _ : state) {
    psos::evaluate(model, data, t, y, data.ev, yd);
    benchmark::DoNotOptimize(yd.data());
  }
}
BENCHMARK(BM_RhsUnbelted)->Repetitions(5)->ReportAggregatesOnly(true);

// One right-hand-side evaluation of the standard case near its peak belt load (t = 70 ms): the
// occupant and the belt solve with its geometry, sensitivities and stick/slip modes.
void BM_RhsBelted(benchmark::State& state) {
  psos::Model model = load("standard_case.json");
  const psos::StateVector y_settled = psos::settle(model);
  psos::Data data;
  data.phase.belt_active = true;
  {
    psos::Kinematics kin;
    psos::forward_kinematics(model, y_settled.segment<psos::kNumDof>(psos::kIdxQ),
                             psos::VecN::Zero(), kin);
    const psos::BeltBodyPoints c = psos::belt_body_points(model, kin);
    data.phase.belt_fit = psos::fit_belt(model.belt, c.p_VC, c.theta_C);
  }
  const double t = 0.07;
  model.solver.end_time_s = t;
  const psos::StateVector y = psos::simulate(model).final_state;
  data.history = psos::fresh_history(model);
  psos::update_history(model, data.phase, y, data.history);
  psos::StateVector yd;
  psos::evaluate(model, data, t, y, data.ev, yd);
  psos::remember_belt_solution(data.ev.belt, data.history.belt);  // as after an accepted step
  for (auto _ : state) {
    psos::evaluate(model, data, t, y, data.ev, yd);
    benchmark::DoNotOptimize(yd.data());
  }
  state.counters["F_b1_N"] = data.ev.belt.F_b[0];
}
BENCHMARK(BM_RhsBelted)->Repetitions(5)->ReportAggregatesOnly(true);

void run(benchmark::State& state, const psos::Model& model) {
  long steps = 0, rhs = 0;
  for (auto _ : state) {
    const psos::SimulationResult r = psos::simulate(model);
    steps = r.diagnostics.solver.steps;
    rhs = r.diagnostics.evaluations.rhs_evaluations;
    benchmark::DoNotOptimize(r.metrics);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs_evaluations"] = static_cast<double>(rhs);
}

// 200 ms unbelted run (settling included).
void BM_UnbeltedCvode(benchmark::State& state) { run(state, load("unbelted.json")); }
void BM_UnbeltedRk4_10us(benchmark::State& state) {
  run(state, load("unbelted.json", {"/solver/method=\"rk4\"", "/solver/step_s=1e-5"}));
}
// 200 ms standard case (belted). RK4 at matched accuracy: against RK4 at 5 us, the peaks of F_b1,
// F_b4, head acceleration, HIC36, chest deflection, head and H-point excursion, chest 3 ms and
// elongation are within 4.3e-4 with CVODE's defaults and within 1.8e-4 with RK4 at 50 us
// (4.6e-5 at 20 us; 6.4e-2 on HIC36 at 100 us, the next step that divides the 0.1 ms output
// interval). 50 us is the largest such step as accurate as CVODE.
void BM_StandardCaseCvode(benchmark::State& state) { run(state, load("standard_case.json")); }
void BM_StandardCaseRk4_50us(benchmark::State& state) {
  run(state, load("standard_case.json", {"/solver/method=\"rk4\"", "/solver/step_s=5e-5"}));
}
void BM_StandardCaseRk4_20us(benchmark::State& state) {
  run(state, load("standard_case.json", {"/solver/method=\"rk4\"", "/solver/step_s=2e-5"}));
}
// The seating phase alone (the settled posture every run starts from; docs/model.md, Seating).
void BM_SettleStandardCase(benchmark::State& state) {
  const psos::Model model = load("standard_case.json");
  long steps = 0;
  for (auto _ : state) {
    const psos::StateVector y = psos::settle(model, &steps);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}
// Where a crash phase's time goes (docs/model.md, Integration): from the settled posture, with
// the outputs evaluated but not recorded, ms per run of the integrator's right-hand sides, its
// Jacobians, the output evaluations and the step checks; the rest is CVODE with its linear
// algebra, the integration loop's own bookkeeping and the timers' clock reads.
void time_budget(benchmark::State& state, const psos::Model& model) {
  using psos::bench::TimedSystem;
  using Clock = std::chrono::steady_clock;
  const psos::StateVector y0 = psos::settle(model);
  const double t_end = model.solver.end_time_s;
  const std::vector<double> touts = psos::ode::output_times(0.0, t_end, model.output.interval_s);
  std::array<double, TimedSystem::kParts> seconds{};
  std::array<long, TimedSystem::kParts> calls{};
  double total_s = 0;
  psos::ode::Stats stats;
  for (auto _ : state) {
    psos::Data data = psos::crash_phase_data(model, y0);
    psos::OccupantSystem system(model, data, y0, nullptr);
    TimedSystem timed(system);
    std::vector<double> y = system.pack(y0);
    stats = {};
    const auto start = Clock::now();
    psos::ode::integrate(timed, psos::integrator_options(model.solver), 0.0, t_end, y, touts,
                         stats);
    total_s += std::chrono::duration<double>(Clock::now() - start).count();
    for (int p = 0; p < TimedSystem::kParts; ++p) {
      seconds[p] += timed.seconds(static_cast<TimedSystem::Part>(p));
      calls[p] = timed.calls(static_cast<TimedSystem::Part>(p));
    }
  }
  const double runs = static_cast<double>(state.iterations());
  const char* names[] = {"rhs", "jacobians", "outputs", "steps"};
  double parts_s = 0;
  for (int p = 0; p < TimedSystem::kParts; ++p) {
    parts_s += seconds[p];
    state.counters[std::string(names[p]) + "_ms"] = 1e3 * seconds[p] / runs;
    state.counters[std::string(names[p]) + "_n"] = static_cast<double>(calls[p]);
  }
  state.counters["cvode_ms"] = 1e3 * (total_s - parts_s) / runs;
  state.counters["total_ms"] = 1e3 * total_s / runs;
  state.counters["error_test_failures"] = static_cast<double>(stats.error_test_failures);
  state.counters["convergence_failures"] = static_cast<double>(stats.convergence_failures);
  state.counters["nonlinear_iterations"] = static_cast<double>(stats.nonlinear_iterations);
  state.counters["linear_setups"] = static_cast<double>(stats.linear_setups);
}
void BM_StandardCaseTimeBudget(benchmark::State& state) {
  time_budget(state, load("standard_case.json"));
}
void BM_UnbeltedTimeBudget(benchmark::State& state) { time_budget(state, load("unbelted.json")); }

// Whole runs: milliseconds, medians of n repetitions.
template <int n>
void whole_run(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->Repetitions(n)->ReportAggregatesOnly(true);
}
BENCHMARK(BM_UnbeltedCvode)->Apply(whole_run<5>);
BENCHMARK(BM_UnbeltedRk4_10us)->Apply(whole_run<3>);
BENCHMARK(BM_SettleStandardCase)->Apply(whole_run<5>);
BENCHMARK(BM_StandardCaseCvode)->Apply(whole_run<5>);
BENCHMARK(BM_StandardCaseRk4_50us)->Apply(whole_run<3>);
BENCHMARK(BM_StandardCaseRk4_20us)->Apply(whole_run<3>);
BENCHMARK(BM_StandardCaseTimeBudget)->Apply(whole_run<5>);
BENCHMARK(BM_UnbeltedTimeBudget)->Apply(whole_run<5>);

}  // namespace
