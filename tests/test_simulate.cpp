// simulate() (src/sim/simulate.hpp) as a pure function of the model: its time series do not move
// under changes that are meant to keep results (a restructuring, a faster stage). The digests of
// six runs are recorded in tests/golden/timeseries.digest; a change that is meant to move results
// rewrites them with PSOS_WRITE_GOLDEN=1 and says why in its commit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

struct GoldenCase {
  const char* name;
  const char* config;
  std::vector<std::string> sets;
};

// The standard case, the unbelted case, the viscous belt, the 80 % occupant, a viscous run whose
// steps the belt-rate check undid before the glide damping, and RK4.
const std::vector<GoldenCase>& golden_cases() {
  static const std::vector<GoldenCase> cases = {
      {"standard", "standard_case.json", {}},
      {"unbelted", "unbelted.json", {}},
      {"viscous", "viscous_belt.json", {}},
      {"occupant_80", "standard_case.json", {"/occupant/scale=0.8"}},
      {"viscous_restarting", "viscous_belt.json",
       {"/pulse/delta_v_mps=5", "/solver/rtol=0.9992e-5"}},
      {"rk4", "standard_case.json", {"/solver/method=\"rk4\"", "/solver/step_s=5e-5"}},
  };
  return cases;
}

// FNV-1a over the bytes of every value of a column: equal digests mean equal bits.
std::uint64_t digest(const std::vector<double>& column) {
  std::uint64_t h = 1469598103934665603ull;
  for (double v : column) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char x : b) h = (h ^ x) * 1099511628211ull;
  }
  return h;
}

std::filesystem::path golden_file() { return test::source_dir() / "tests/golden/timeseries.digest"; }

// "case column digest" lines.
std::map<std::string, std::string> read_golden() {
  std::map<std::string, std::string> g;
  std::ifstream in(golden_file());
  std::string c, col, d;
  while (in >> c >> col >> d) g[c + " " + col] = d;
  return g;
}

TEST(Simulate, TimeSeriesAreBitIdenticalToTheRecordedDigests) {
  const bool write = std::getenv("PSOS_WRITE_GOLDEN") != nullptr;
  const auto golden = read_golden();
  std::ostringstream out;
  int compared = 0;
  for (const GoldenCase& gc : golden_cases()) {
    const SimulationResult r = simulate(test::load_config(gc.config, gc.sets));
    ASSERT_GT(r.series.rows(), 1000u) << gc.name;
    std::vector<std::string> differing;
    for (std::size_t c = 0; c < r.series.names.size(); ++c) {
      const std::string key = std::string(gc.name) + " " + r.series.names[c];
      const std::string d = fmt::format("{:016x}", digest(r.series.columns[c]));
      out << key << " " << d << "\n";
      const auto it = golden.find(key);
      if (it == golden.end() || it->second != d) differing.push_back(r.series.names[c]);
      ++compared;
    }
    if (!write) {
      EXPECT_TRUE(differing.empty()) << gc.name << ": " << differing.size() << " of "
                                     << r.series.names.size() << " columns differ, first "
                                     << (differing.empty() ? "" : differing.front());
    }
  }
  if (write) {
    std::ofstream(golden_file()) << out.str();
    GTEST_SKIP() << "wrote " << golden_file();
  }
  EXPECT_EQ(compared, static_cast<int>(golden.size()));  // no recorded column went missing
}

// Largest speed in the vehicle frame of any of `quantities`, each named by its columns (x and z
// of a point, or one distance), from sample-to-sample differences.
double largest_speed_mps(const TimeSeries& s,
                         const std::vector<std::vector<std::string>>& quantities) {
  const std::vector<double>& t = s.at("t_s");
  double v = 0;
  for (const std::vector<std::string>& names : quantities) {
    std::vector<const std::vector<double>*> columns;
    for (const std::string& n : names) columns.push_back(&s.at(n));
    for (std::size_t i = 1; i < t.size(); ++i) {
      double d2 = 0;
      for (const std::vector<double>* c : columns) d2 += std::pow((*c)[i] - (*c)[i - 1], 2);
      v = std::max(v, std::sqrt(d2) / (t[i] - t[i - 1]));
    }
  }
  return v;
}

// Random valid configurations (issue: hardening): occupant size, pulse shape and severity, belt
// friction and slack, webbing law, neck and spine joints, tolerance, all within their documented
// bounds. Every run ends with finite, physically bounded results (speeds included) or a
// SimulationError that says when; nothing else. The seed is printed (PSOS_PROPERTY_SEED and
// PSOS_PROPERTY_RUNS override).
TEST(RandomConfigurations, EndWithBoundedResultsOrASimulationError) {
  const char* env_seed = std::getenv("PSOS_PROPERTY_SEED");
  const char* env_runs = std::getenv("PSOS_PROPERTY_RUNS");
  const std::uint64_t seed = env_seed ? std::strtoull(env_seed, nullptr, 10) : 20261222;
  const int runs = env_runs ? std::atoi(env_runs) : 200;
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  std::map<std::string, int> outcomes;
  double speed_ratio = 0;   // largest speed over delta-v seen
  double shoulder_wrap = 0;  // largest wrap at B2 or B3 of the runs that end
  for (int k = 0; k < runs; ++k) {
    std::vector<std::string> sets = {"/solver/end_time_s=0.2", "/solver/max_wall_s=5",
                                     fmt::format("/solver/rtol={:.3g}", std::pow(10, uniform(-6, -4)))};
    const int size = static_cast<int>(uniform(0, 4));
    if (size < 3)
      sets.push_back(fmt::format("/occupant/family=\"{}\"",
                                 std::array{"hybrid3_05f", "hybrid3_50m", "hybrid3_95m"}[size]));
    else
      sets.push_back(fmt::format("/occupant/scale={:.3f}", uniform(0.6, 1.4)));
    const double duration = uniform(0.06, 0.14);
    sets.push_back(fmt::format("/pulse/delta_v_mps={:.3f}", uniform(5, 20)));
    sets.push_back(fmt::format("/pulse/duration_s={:.4f}", duration));
    if (uniform(0, 1) < 0.3)
      sets.insert(sets.end(), {"/pulse/type=\"trapezoid\"",
                               fmt::format("/pulse/rise_s={:.4f}", uniform(0.1, 0.4) * duration),
                               fmt::format("/pulse/fall_s={:.4f}", uniform(0.1, 0.4) * duration)});
    for (int i = 0; i < 4; ++i) sets.push_back(fmt::format("/belt/friction/{}={:.3f}", i, uniform(0.01, 0.2)));
    sets.push_back(fmt::format("/belt/slack_m={:.4f}", uniform(0, 0.05)));
    sets.push_back(fmt::format("/occupant/joints/neck/stiffness_Nm_per_rad={:.1f}", uniform(40, 150)));
    sets.push_back(fmt::format("/occupant/joints/upper_spine/stop_min_deg={:.1f}", uniform(-25, -10)));
    const char* base = uniform(0, 1) < 0.5 ? "standard_case.json" : "viscous_belt.json";
    const std::string what = fmt::format("seed {} run {}: {} --set {}", seed, k, base,
                                         fmt::join(sets, " --set "));
    try {
      const SimulationResult r = simulate(test::load_config(base, sets));
      for (const auto& [name, v] : r.metrics) ASSERT_TRUE(std::isfinite(v)) << name << "; " << what;
      for (std::size_t c = 0; c < r.series.columns.size(); ++c)
        for (double v : r.series.columns[c])
          ASSERT_TRUE(std::isfinite(v)) << r.series.names[c] << "; " << what;
      EXPECT_GE(r.diagnostics.energy_dissipated_J, 0.0) << what;
      EXPECT_GE(r.metrics.at("belt_energy_dissipated_J"), -1.0) << what;
      EXPECT_LE(r.metrics.at("shoulder_belt_elongation_peak_pct"),
                r.metrics.at("shoulder_belt_strain_peak_pct") + 1e-9) << what;
      EXPECT_LT(r.metrics.at("head_excursion_peak_m"), 1.0) << what;  // inside the car
      EXPECT_LT(r.metrics.at("shoulder_belt_force_peak_kN"), 40.0) << what;
      // Nothing moves against the vehicle faster than twice its change of speed (measured at
      // most 1.08 times, the unbelted head at 13.4 m/s): segments, belt nodes, gliding webbing.
      const double dv = r.metrics.at("pulse_delta_v_mps");
      std::vector<std::vector<std::string>> points, glides;
      for (const char* p : {"seg1", "seg2", "seg3", "seg4", "seg5", "seg6", "seg7", "seg8", "B1",
                            "B2", "B3", "B4", "B5", "B6"})
        points.push_back({std::string(p) + "_x_m", std::string(p) + "_z_m"});
      for (const char* g : {"glide_b12_m", "glide_b23_m", "glide_b34_m", "glide_b45_m"})
        glides.push_back({g});
      const double body = largest_speed_mps(r.series, points);
      const double glide = largest_speed_mps(r.series, glides);
      EXPECT_LT(body, 2 * dv) << what;
      EXPECT_LT(glide, 2 * dv) << what;
      speed_ratio = std::max(speed_ratio, std::max(body, glide) / dv);
      for (const char* w : {"wrap_B2_rad", "wrap_B3_rad"})
        for (double v : r.series.at(w)) shoulder_wrap = std::max(shoulder_wrap, v);
      ++outcomes["ok"];
    } catch (const SimulationError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("t = "), std::string::npos) << m << "; " << what;  // says when
      const bool steps = m.find("max_steps") != std::string::npos;
      const bool wall = m.find("max_wall_s") != std::string::npos;
      ++outcomes[steps ? "exit 3: max_steps" : wall ? "exit 3: max_wall_s" : "exit 3: other"];
      std::printf("  %s\n    %s\n", m.c_str(), what.c_str());
    }
  }
  std::printf("  seed %llu, %d runs:", static_cast<unsigned long long>(seed), runs);
  for (const auto& [o, n] : outcomes) std::printf(" %s %d;", o.c_str(), n);
  std::printf(" largest speed %.2f x delta-v, shoulder wrap %.2f rad\n", speed_ratio,
              shoulder_wrap);
  EXPECT_GE(outcomes["ok"], runs * 9 / 10);  // the model handles its documented range
}

}  // namespace
}  // namespace psos
