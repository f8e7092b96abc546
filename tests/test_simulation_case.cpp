// The simulation as the studies see it (src/opt/simulation_case.hpp): the case runner gives the
// metrics of simulate() on the same model (also where an earlier case settled its occupant), a
// failed integration is ok=false with its reason, and `psos check` tells specs from configs.
#include <gtest/gtest.h>

#include "base/error.hpp"
#include "io/config.hpp"
#include "io/json_io.hpp"
#include "opt/simulation_case.hpp"
#include "opt/study.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos::opt {
namespace {

TEST(SimulationCase, MetricsAreThoseOfSimulateOnTheResolvedConfig) {
  const nlohmann::json config = load_resolved_config(test::config_path("standard_case.json"));
  const CaseOutcome out = simulate_case(config);
  ASSERT_TRUE(out.ok) << out.error;
  const SimulationResult r = simulate(test::load_config("standard_case.json"));
  for (const auto& [name, value] : r.metrics) EXPECT_EQ(out.metrics.at(name), value) << name;
  EXPECT_EQ(out.metrics.at("belt_residual_max_N"), r.diagnostics.evaluations.belt_residual_max_N);
}

// settle() reads neither the belt nor the pulse nor the outputs, which the studies' cache of
// settled states relies on: configs that differ in all three settle to the same state, bit for
// bit, in as many steps.
TEST(SimulationCase, SettledStateIsTheSameWhateverTheBeltPulseAndOutputs) {
  const SettledState a = settled_state(test::load_config("standard_case.json"));
  const SettledState b = settled_state(test::load_config(
      "viscous_belt.json",
      {"/pulse/delta_v_mps=18", "/belt/slack_m=0.05", "/output/interval_s=2e-4"}));
  for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(a.y[i], b.y[i]) << state_name(i);
  EXPECT_EQ(a.steps, b.steps);
}

// A case whose occupant and seat were settled by an earlier case starts from that posture: its
// metrics are those of simulate() on its own model, settled afresh, bit for bit.
TEST(SimulationCase, CaseSettledByAnEarlierCaseGivesTheMetricsOfAFreshRun) {
  nlohmann::json config = load_resolved_config(test::config_path("standard_case.json"));
  ASSERT_TRUE(simulate_case(config).ok);
  config["pulse"]["delta_v_mps"] = 11.0;
  config["belt"]["slack_m"] = 0.03;
  const CaseOutcome out = simulate_case(config);
  ASSERT_TRUE(out.ok) << out.error;
  const SimulationResult r =
      simulate(build_model(config, "case config", std::filesystem::current_path()));
  for (const auto& [name, value] : r.metrics) EXPECT_EQ(out.metrics.at(name), value) << name;
}

TEST(SimulationCase, FailedIntegrationIsNotOkAndSaysWhen) {
  nlohmann::json config = load_resolved_config(test::config_path("standard_case.json"));
  config["solver"]["max_steps"] = 10;
  const CaseOutcome out = simulate_case(config);
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.error.find("more than /solver/max_steps = 10 steps"), std::string::npos)
      << out.error;
}

TEST(SimulationCase, BadConfigIsAnInputError) {
  nlohmann::json config = load_resolved_config(test::config_path("standard_case.json"));
  config["pulse"]["delta_v_mps"] = "fast";
  EXPECT_THROW(simulate_case(config), InputError);
}

TEST(SimulationCase, CheckTellsSpecsFromConfigs) {
  EXPECT_EQ(check_file(test::config_path("standard_case.json")), CheckedKind::kConfig);
  EXPECT_EQ(check_file(test::config_path("optimize_small.json")), CheckedKind::kSpec);
}

// The shipped calibration spec, run as `psos optimize` runs it, into the scratch folder.
StudyOptions calibration_options(const test::ScratchDir& dir) {
  StudyOptions o;
  o.spec_file = test::config_path("calibrate_belt.json");
  o.out_dir = dir.path() / "calibrate";
  o.progress = false;
  o.config_loader = load_resolved_config;
  return o;
}

// configs/calibrate_belt.json from its start (k1 = 80 kN, friction 0.05) against the synthetic
// test generated with k1 = 120 kN and friction 0.10 (scripts/make_synthetic_test.sh).
TEST(SimulationCase, ShippedCalibrationRecoversTheGeneratingBeltStiffnessAndFriction) {
  const test::ScratchDir dir;
  StudyOptions o = calibration_options(dir);
  ASSERT_EQ(run_optimize(o, simulate_case), 0);
  const nlohmann::json best = load_json_file(o.out_dir / "best.json");
  const double k1 = best["design"]["/belt/laws/webbing_viscous/k/0"].get<double>();
  const double friction = best["design"]["/belt/friction/0"].get<double>();
  EXPECT_NEAR(k1, 120000, 0.01 * 120000);      // 0.06 % measured
  EXPECT_NEAR(friction, 0.10, 0.05 * 0.10);     // 0.8 % measured
  const double rating = best["metrics"]["base"]["iso18571_mean_rating"].get<double>();
  const CaseOutcome start =
      simulate_case(load_resolved_config(test::config_path("calibrate_belt_case.json")));
  ASSERT_TRUE(start.ok) << start.error;
  EXPECT_LT(start.metrics.at("iso18571_mean_rating"), 0.98);  // 0.974 measured
  EXPECT_GT(rating, 0.998);                                    // 0.9988 measured
  EXPECT_LE(best["evaluations"].get<int>(), 60);
}

TEST(SimulationCase, RatingObjectiveWithoutAReferenceTestIsAnInputErrorNamingTheMetric) {
  const test::ScratchDir dir;
  StudyOptions o = calibration_options(dir);
  o.overrides = {"/base=\"viscous_belt.json\""};
  EXPECT_EQ(run_optimize(o, simulate_case), 2);
  try {
    load_spec(o.spec_file, o.overrides, load_resolved_config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/objective/terms/0/metric: metric iso18571_mean_rating"), std::string::npos)
        << m;
    EXPECT_NE(m.find("has no /reference_test"), std::string::npos) << m;
  }
  o.overrides = {"/objective/terms/0/metric=\"iso18571_neck_Fx_N_rating\""};
  try {
    load_spec(o.spec_file, o.overrides, load_resolved_config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no /reference_test/channels/neck_Fx_N"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace psos::opt
