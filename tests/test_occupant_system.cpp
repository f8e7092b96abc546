// The occupant ODE as an ode::System (src/sim/occupant_system.hpp): the Jacobian's columns rerun
// only the stages their component feeds and give what a fresh evaluation gives, bit for bit; the
// belt-rate check keeps CVODE on the belt equations in zero-force rebounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "sim/dynamics.hpp"
#include "sim/occupant_system.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

// The standard case at peak belt load (t = 70 ms), with its crash-phase data.
struct PeakLoad {
  Model model = test::load_config("standard_case.json");
  Data data;
  StateVector y;
  double t = 0.07;
  PeakLoad() {
    const StateVector y_settled = settle(model);
    data.phase.belt_active = true;
    Kinematics kin;
    forward_kinematics(model, y_settled.segment<kNumDof>(kIdxQ), VecN::Zero(), kin);
    const BeltBodyPoints c = belt_body_points(model, kin);
    data.phase.belt_fit = fit_belt(model.belt, c.p_VC, c.theta_C);
    Model to_peak = model;
    to_peak.solver.end_time_s = t;
    y = simulate(to_peak).final_state;
    data.history = fresh_history(model);
    update_history(model, data.phase, y, data.history);
  }
};

// Every column of the dynamic part (q, q', the ten belt unknowns) of a difference-quotient
// Jacobian, taken in order after begin_jacobian as CVODE takes them, equals a fresh evaluation of
// all stages at the perturbed state to the last bit.
TEST(OccupantSystem, JacobianColumnsEqualFreshEvaluationsBitForBit) {
  PeakLoad p;
  OccupantSystem system(p.model, p.data, p.y, nullptr);
  const std::vector<double> base = system.pack(p.y);
  const ode::Shape shape = system.shape();
  ASSERT_EQ(shape.dynamic, kIdxDissipated);  // with the belt: q, q', u
  system.begin_jacobian(p.t, base.data());
  std::vector<double> column(shape.size), fresh(shape.size), y = base;
  int loaded = 0;
  for (int j = 0; j < shape.dynamic; ++j) {
    const double inc = 1e-7 * std::max(1.0, std::abs(y[j]));
    y[j] += inc;
    ASSERT_EQ(system.jacobian_column(p.t, y.data(), j, column.data()), ode::Status::kOk) << j;
    ASSERT_EQ(system.rhs(p.t, y.data(), fresh.data()), ode::Status::kOk) << j;
    y[j] = base[j];
    EXPECT_EQ(std::memcmp(column.data(), fresh.data(), sizeof(double) * shape.size), 0)
        << "column " << j << " (" << state_name(j) << ")";
    loaded += p.data.column.belt.F_b[0] > 1000.0;
  }
  EXPECT_EQ(loaded, shape.dynamic);  // the belt is loaded: its stages are exercised
}

// The viscous belt at 5 m/s: in the rebound every belt force falls to zero while the webbing's
// viscous part relaxes, and the belt rates switch between glide modes and clipped branches.
// CVODE's runs must follow the belt equations there as the RK4 run at 20 us does: the largest
// tensile webbing strain and gliding distances of the whole run agree within 1 % and 1 mm, the
// slack of the rebound (webbing without tension does not glide) within 0.05 % strain, and the belt
// dissipates energy (>= 0, and within 1 % of RK4's) instead of creating it. Four CVODE runs with
// rtol 1e-5 less 0.1 %, 0.07 %, 0.03 % and 0.08 %: before the glide damping and without the
// belt-rate check (OccupantSystem::step_agrees) the last reported a b1 strain of 177 % at zero
// force and a belt energy of -12 kJ (docs/model.md, belt-rate check).
TEST(OccupantSystem, ViscousBeltReboundFollowsTheBeltEquations) {
  std::vector<std::string> rk4_sets = {"/pulse/delta_v_mps=5", "/solver/method=\"rk4\"",
                                       "/solver/step_s=2e-5"};
  const SimulationResult b = simulate(test::load_config("viscous_belt.json", rk4_sets));
  auto max_abs = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  };
  auto max_tensile = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end());
  };
  auto min_strain = [](const std::vector<double>& v) {
    return *std::min_element(v.begin(), v.end());
  };
  const double strain_b = max_tensile(b.series.at("strain_b1"));
  for (const char* rtol : {"0.999e-5", "0.9993e-5", "0.9997e-5", "0.9992e-5"}) {
    const SimulationResult a = simulate(test::load_config(
        "viscous_belt.json", {"/pulse/delta_v_mps=5", std::string("/solver/rtol=") + rtol}));
    const double strain_a = max_tensile(a.series.at("strain_b1"));
    std::printf("rtol %s: largest tensile b1 strain CVODE %.4f, RK4 %.4f; belt energy %.1f J; %ld belt "
                "restarts\n",
                rtol, strain_a, strain_b, a.metrics.at("belt_energy_dissipated_J"),
                a.diagnostics.solver.rejected_steps);
    EXPECT_NEAR(strain_a, strain_b, 0.01 * strain_b) << rtol;
    // The slack of the rebound is determined too (webbing without tension does not glide): the
    // most compressive b1 strain and every segment's strain at the end agree within 0.05 %.
    EXPECT_NEAR(min_strain(a.series.at("strain_b1")), min_strain(b.series.at("strain_b1")), 5e-4)
        << rtol;
    for (const char* seg : {"strain_b1", "strain_b2", "strain_b3", "strain_b4", "strain_b5"})
      EXPECT_NEAR(a.series.at(seg).back(), b.series.at(seg).back(), 5e-4) << rtol << " " << seg;
    for (const char* glide : {"glide_b12_m", "glide_b23_m", "glide_b34_m", "glide_b45_m"})
      EXPECT_NEAR(max_abs(a.series.at(glide)), max_abs(b.series.at(glide)), 1e-3)
          << rtol << " " << glide;
    EXPECT_GE(a.metrics.at("belt_energy_dissipated_J"), 0.0) << rtol;
    EXPECT_NEAR(a.metrics.at("belt_energy_dissipated_J"),
                b.metrics.at("belt_energy_dissipated_J"),
                0.01 * b.metrics.at("belt_energy_dissipated_J"))
        << rtol;
  }
}

// Webbing does not push, damping included: where the viscous belt's c1 eps' cancels the elastic
// tension of webbing that shortens fast (the 95th's rebound at 18 m/s, a design of the main job),
// the force reaches zero continuously and every evaluation satisfies equations (1) within 1e-6 N
// (measured 1e-9 N). With taut webbing's damping unclipped the force jumped there: this run
// reported 4.2 N at an output time, and on another step sequence CVODE failed at 136 ms.
TEST(OccupantSystem, ViscousBeltWhoseDampingCancelsItsTensionSatisfiesTheBeltEquations) {
  const SimulationResult r = simulate(test::load_config(
      "viscous_belt.json",
      {"/occupant/family=\"hybrid3_95m\"", "/pulse/delta_v_mps=18",
       "/belt/laws/webbing_viscous/k/0=106544.89461740165",
       "/belt/laws/webbing_viscous/c/0=1199.1272596948006", "/belt/friction/0=0.01"}));
  EXPECT_LT(r.diagnostics.evaluations.belt_residual_max_N, 1e-6);
}

// Webbing without tension does not glide (the glide damping of docs/model.md, belt), so the
// belt-rate check is a safety net: no shipped simulation config, and none of the variants that
// restarted up to 8000 times without the glide damping (20 m/s, the 80 % occupant, the 95th
// male), has a step undone by it.
TEST(OccupantSystem, ShippedConfigsAndVariantsNeedNoBeltRestart) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {"standard_case.json", {}},
      {"sled_pulse.json", {}},
      {"viscous_belt.json", {}},
      {"unbelted.json", {}},
      {"standard_case.json", {"/pulse/delta_v_mps=20"}},
      {"standard_case.json", {"/occupant/scale=0.8"}},
      {"standard_case.json", {"/occupant/family=\"hybrid3_95m\""}},
      {"viscous_belt.json", {"/pulse/delta_v_mps=5"}},
  };
  for (const auto& [config, sets] : runs) {
    const SimulationResult r = simulate(test::load_config(config, sets));
    EXPECT_EQ(r.diagnostics.solver.rejected_steps, 0)
        << config << (sets.empty() ? "" : " " + sets[0]);
  }
}

// Without the belt the ten belt unknowns are not integrated, and their names never appear.
TEST(OccupantSystem, UnbeltedStateLeavesTheBeltUnknownsOut) {
  const Model model = test::load_config("unbelted.json");
  Data data;
  data.phase.belt_active = false;
  const StateVector y = StateVector::Zero();
  OccupantSystem system(model, data, y, nullptr);
  const ode::Shape shape = system.shape();
  EXPECT_EQ(shape.size, kStateSize - kBeltUnknowns);
  EXPECT_EQ(shape.dynamic, 2 * kNumDof);
  EXPECT_EQ(shape.norm_divisor, kPhysicalComponents);
  for (int k = 0; k < shape.size; ++k)
    EXPECT_EQ(system.component_name(k).find("defl_"), std::string::npos) << k;
}

// Outside the node model (docs/model.md, Limits): the 95th with its D-ring at mid travel, 3 cm
// above the shoulder, climbs the seat back in the rebound of a 9.9 m/s pulse and folds the
// loaded shoulder belt over B2 by 2.4 rad; the belt solve fails there, and the failure says so
// with the wrap angles (a random configuration's case).
TEST(OccupantSystem, ShoulderBeltFoldedPastARightAngleFailsNamingTheFold) {
  const Model model = test::load_config(
      "standard_case.json",
      {"/belt/upper_anchor={\"height_adjust_m\": 0}", "/solver/rtol=2.32e-06",
       "/occupant/family=\"hybrid3_95m\"", "/pulse/delta_v_mps=9.943",
       "/pulse/duration_s=0.0717", "/belt/friction/0=0.188", "/belt/friction/1=0.091",
       "/belt/friction/2=0.189", "/belt/friction/3=0.186", "/belt/slack_m=0.0017",
       "/occupant/joints/neck/stiffness_Nm_per_rad=149.1",
       "/occupant/joints/upper_spine/stop_min_deg=-10.9"});
  const std::string message = test::simulation_failure(model);
  ASSERT_NE(message.find("CVODE failed at t = 0.18"), std::string::npos) << message;
  EXPECT_NE(message.find("the shoulder belt folds past a right angle (wrap at B2..B5 2."),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("in the last accepted one"), std::string::npos) << message;
}

}  // namespace
}  // namespace psos
