// The shipped studies through the psos command line with the real simulation, and the
// geometric similarity of scaled occupants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/config.hpp"
#include "io/json_io.hpp"
#include "sim/kinematics.hpp"
#include "sim/dynamics.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("psos_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string(PSOS_EXE) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

// The small CI optimization: best design within bounds, constraint satisfied, objective at least
// 1 % below the start's (evaluation 1 is the start design; measured: 10.34 -> 9.41 kN), and the
// best design's load cases reproduced by `psos simulate` to 1e-9 relative (the same code path on
// the same numbers), every metric of best.json compared.
TEST(StudyCli, SmallOptimizationImprovesWithinBoundsAndReproduces) {
  const fs::path out = fresh_dir("optimize_small");
  ASSERT_EQ(run("optimize " + test::config_path("optimize_small.json").string() + " -o " +
                out.string() + " --jobs 2"),
            0);
  const json best = load_json_file(out / "best.json");
  const json spec = load_json_file(test::config_path("optimize_small.json"));
  ASSERT_TRUE(best.at("feasible").get<bool>());
  for (const json& d : spec.at("design")) {
    const double v = best.at("design").at(d.at("pointer").get<std::string>()).get<double>();
    EXPECT_GE(v, d.at("lower").get<double>());
    EXPECT_LE(v, d.at("upper").get<double>());
  }
  const double elongation = best.at("constraints").at("elongation").at("value").get<double>();
  EXPECT_LE(elongation, 9.0 * (1 + 1e-9));

  std::ifstream hist(out / "history.csv");
  std::string header, first;
  std::getline(hist, header);
  std::getline(hist, first);
  const auto names = split(header), start = split(first);
  std::size_t obj = 0;
  while (obj < names.size() && names[obj] != "objective") ++obj;
  ASSERT_LT(obj, names.size());
  EXPECT_LT(best.at("objective").get<double>(), 0.99 * std::stod(start[obj]));

  // Each load case's config reproduces its metrics.
  for (std::size_t k = 0; k < best.at("load_cases").size(); ++k) {
    const json& lc = best.at("load_cases")[k];
    const fs::path sim_dir = out / ("sim" + std::to_string(k));
    ASSERT_EQ(run("simulate " + (out / lc.at("config").get<std::string>()).string() + " -o " +
                  sim_dir.string()),
              0);
    const json summary = load_json_file(sim_dir / "summary.json");
    const json& expected = best.at("metrics").at(lc.at("name").get<std::string>());
    ASSERT_FALSE(expected.empty()) << lc.at("name");
    for (const auto& [key, value] : expected.items()) {
      // A study's metrics are summary.json's metrics and its numeric diagnostics.
      const json& m = summary.at("metrics").contains(key) ? summary.at("metrics")
                                                           : summary.at("diagnostics");
      ASSERT_TRUE(m.contains(key)) << key << " of " << lc.at("name");
      const double a = m.at(key).get<double>(), b = value.get<double>();
      EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << key << " of " << lc.at("name");
    }
  }
  fs::remove_all(out);
}

// Bad study specs are bad input: exit code 2, nothing simulated.
TEST(StudyCli, SpecWithUnknownMetricIsBadInput) {
  const fs::path dir = fresh_dir("badspec");
  fs::create_directories(dir);
  json spec = load_json_file(test::config_path("optimize_small.json"));
  spec["base"] = test::config_path("viscous_belt.json").string();
  spec["objective"]["terms"][0]["metric"] = "shoulder_belt_force_peak_MN";
  write_file_atomic(dir / "spec.json", spec.dump());
  EXPECT_EQ(run("optimize " + (dir / "spec.json").string() + " -o " + (dir / "out").string()), 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "history.csv"));
  fs::remove_all(dir);
}

double total_mass(const Model& m) {
  double s = 0;
  for (const auto& seg : m.segments) s += seg.mass_kg;
  return s;
}

TEST(OccupantScaling, ScaledOccupantWeighsTheMassRatio) {
  const Model base = test::load_config("standard_case.json");
  const Model big = test::load_config("standard_case.json", {"/occupant/scale=1.4"});
  EXPECT_NEAR(total_mass(big), 1.4 * total_mass(base), 1e-12 * total_mass(base));
  EXPECT_NEAR(total_mass(big), 109.2, 0.5);  // about 110 kg (docs/model.md, fig. 5)
}

// Dynamic similarity: with equal density, joint laws scaled as lambda_L^3 (stiffness, torque)
// and lambda_L^4 (rotational damping), and no gravity (which does not scale), a scaled occupant
// in free flight moves through the same postures at times scaled by lambda_L: phi_big(lambda_L t)
// = phi(t), positions scaled by lambda_L. Checked at 60 ms of the standard occupant to 1e-6 rad.
TEST(OccupantScaling, ScaledOccupantInFreeFlightIsDynamicallySimilar) {
  const double lm = 1.4, lL = std::cbrt(lm);
  auto make = [&](double scale) {
    // The configured posture at the design H-point: seating would turn the legs by size.
    Model m = test::load_config("standard_case.json", {"/occupant/scale=" + std::to_string(scale),
                                                       "/gravity_mps2=0", "/occupant/hpoint_m=[0,0]"});
    m.contacts_enabled = false;
    m.belt.enabled = false;
    m.solver.rtol = 1e-9;
    m.solver.atol_position_m = 1e-11;
    m.solver.atol_velocity_mps = 1e-10;
    return m;
  };
  const Model small = make(1.0), big = make(lm);
  // Same initial posture and joint rates times 1/lambda_L (time scaled by lambda_L).
  StateVector y0 = StateVector::Zero(), y1;
  y0.segment<kNumDof>(kIdxQ) = initial_coordinates(small);
  for (int i = 3; i < kNumDof; ++i) y0[kIdxQd + i] = 2.0 * std::sin(1.0 + i);
  y1 = y0;
  y1.segment<kNumDof>(kIdxQ) = initial_coordinates(big);
  y1.segment<kNumDof>(kIdxQd) = y0.segment<kNumDof>(kIdxQd) / lL;
  y1[kIdxQd + 0] = y0[kIdxQd + 0];  // translational velocities are unchanged (lambda_v = 1)
  y1[kIdxQd + 1] = y0[kIdxQd + 1];
  Model s_run = small, b_run = big;
  s_run.solver.end_time_s = 0.06;
  b_run.solver.end_time_s = 0.06 * lL;
  s_run.output.interval_s = b_run.output.interval_s = 0.06 * lL;  // only t = 0 recorded
  const SimulationResult rs = simulate_from(s_run, y0, /*pulse_active=*/false);
  const SimulationResult rb = simulate_from(b_run, y1, /*pulse_active=*/false);
  for (int i = 2; i < kNumDof; ++i)
    EXPECT_NEAR(rb.final_state[kIdxQ + i], rs.final_state[kIdxQ + i], 1e-6) << "angle " << i;
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(rb.final_state[kIdxQ + i] - y1[kIdxQ + i],
                lL * (rs.final_state[kIdxQ + i] - y0[kIdxQ + i]), 1e-7)
        << "translation " << i;
}

}  // namespace
}  // namespace psos
