// Time integration (src/ode/integrator.hpp): CVODE and RK4 on an analytic system (a damped
// oscillator with an energy integral), the undoing of steps a system disagrees with, stops at
// discontinuities; and the two methods on the occupant with hard contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "base/error.hpp"
#include "ode/integrator.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

// p'' + 2 zeta w p' + w^2 p = f(t) as y = [p, v, W], W' = v^2: without forcing, the energy
// E = v^2 / 2 + w^2 p^2 / 2 falls as E' = -2 zeta w v^2, so W = (E0 - E) / (2 zeta w) exactly.
class Oscillator final : public ode::System {
 public:
  double omega = 2 * M_PI * 10, zeta = 0.05;
  double jump_time = -1, jump = 0;  // forcing f = jump for t >= jump_time
  double longest_step_s = 0;        // step_agrees refuses longer steps (0: never)
  std::vector<double> accepted_t, out_t, out_p, out_v, out_w;
  std::string error;
  double last_t = 0;

  ode::Shape shape() const override {
    return {.size = 3, .second_order = 1, .dynamic = 2, .norm_divisor = 2};
  }
  double absolute_tolerance(int) const override { return 1e-12; }
  std::string component_name(int k) const override { return std::array{"p", "v", "W"}[k]; }
  std::vector<double> discontinuities(double t0, double t1) const override {
    if (jump_time > t0 && jump_time < t1) return {jump_time};
    return {};
  }
  ode::Status rhs(double t, const double* y, double* yd) override {
    const double f = jump_time >= 0 && t >= jump_time ? jump : 0.0;
    yd[0] = y[1];
    yd[1] = f - 2 * zeta * omega * y[1] - omega * omega * y[0];
    yd[2] = y[1] * y[1];
    return ode::Status::kOk;
  }
  void begin_jacobian(double, const double*) override {}
  ode::Status jacobian_column(double t, const double* y, int, double* yd) override {
    return rhs(t, y, yd);
  }
  bool step_agrees(double t, const double*, const double*) override {
    return longest_step_s <= 0 || t - last_t <= longest_step_s;
  }
  void accept_step(double t, const double*, ode::AtPoint) override {
    accepted_t.push_back(t);
    last_t = t;
  }
  void output(double t, const double* y, ode::AtPoint) override {
    out_t.push_back(t);
    out_p.push_back(y[0]);
    out_v.push_back(y[1]);
    out_w.push_back(y[2]);
  }
  const std::string& last_error() const override { return error; }

  double exact_p(double t) const {
    const double wd = omega * std::sqrt(1 - zeta * zeta), a = zeta * omega;
    return std::exp(-a * t) * (std::cos(wd * t) + a / wd * std::sin(wd * t));
  }
};

// Largest error of p against the closed form over the outputs, and of W against the energy.
std::pair<double, double> oscillator_errors(const Oscillator& o) {
  double ep = 0, ew = 0;
  const double E0 = 0.5 * o.omega * o.omega;
  for (std::size_t k = 0; k < o.out_t.size(); ++k) {
    ep = std::max(ep, std::abs(o.out_p[k] - o.exact_p(o.out_t[k])));
    const double E = 0.5 * o.out_v[k] * o.out_v[k] + 0.5 * o.omega * o.omega * o.out_p[k] * o.out_p[k];
    ew = std::max(ew, std::abs(o.out_w[k] - (E0 - E) / (2 * o.zeta * o.omega)));
  }
  return {ep, ew};
}

std::vector<double> run_oscillator(Oscillator& o, const ode::Options& opt, ode::Stats& stats) {
  std::vector<double> y = {1.0, 0.0, 0.0};
  const auto touts = ode::output_times(0.0, 0.5, 1e-3);
  ode::integrate(o, opt, 0.0, 0.5, y, touts, stats);
  return y;
}

// CVODE at rtol 1e-8 follows the closed form within 1e-6 of the unit amplitude and the energy
// integral within 1e-6 of its final value (about 0.5 w^2 / (2 zeta w) = 314 here), at every one
// of the 501 outputs.
TEST(Integrator, CvodeFollowsTheDampedOscillator) {
  Oscillator o;
  ode::Stats stats;
  run_oscillator(o, {.method = ode::Method::kCvode, .rtol = 1e-8, .max_step_s = 0.01}, stats);
  ASSERT_EQ(o.out_t.size(), 501u);
  const auto [ep, ew] = oscillator_errors(o);
  std::printf("CVODE: %ld steps, |p error| %.2e, |W error| %.2e\n", stats.steps, ep, ew);
  EXPECT_LT(ep, 1e-6);
  EXPECT_LT(ew, 1e-6 * o.out_w.back());
  EXPECT_EQ(static_cast<long>(o.accepted_t.size()), stats.steps);
}

// RK4's global error falls with the fourth power of the step: halving 1 ms to 0.5 ms divides it
// by 16 (accepted between 12 and 20).
TEST(Integrator, Rk4ErrorFallsWithTheFourthPowerOfTheStep) {
  double err[2];
  for (int k = 0; k < 2; ++k) {
    Oscillator o;
    ode::Stats stats;
    run_oscillator(o, {.method = ode::Method::kRk4, .fixed_step_s = 1e-3 / (1 << k)}, stats);
    err[k] = oscillator_errors(o).first;
    EXPECT_EQ(stats.steps, 500L << k);
  }
  std::printf("RK4 error at 1 ms %.3e, at 0.5 ms %.3e, ratio %.2f\n", err[0], err[1],
              err[0] / err[1]);
  EXPECT_GT(err[0] / err[1], 12.0);
  EXPECT_LT(err[0] / err[1], 20.0);
}

// A step the system disagrees with (here: longer than 0.2 ms) is undone and retried from the last
// accepted state with a tenth of the step: steps are counted apart from the undone ones, no
// accepted step is longer than the system allows, and the result is as accurate.
TEST(Integrator, CvodeUndoesStepsTheSystemDisagreesWith) {
  Oscillator o;
  o.longest_step_s = 2e-4;
  ode::Stats stats;
  run_oscillator(o, {.method = ode::Method::kCvode, .rtol = 1e-8, .max_step_s = 0.05}, stats);
  EXPECT_GT(stats.rejected_steps, 0);
  double longest = o.accepted_t.front();
  for (std::size_t k = 1; k < o.accepted_t.size(); ++k)
    longest = std::max(longest, o.accepted_t[k] - o.accepted_t[k - 1]);
  std::printf("%ld steps, %ld undone, longest accepted step %.3e s\n", stats.steps,
              stats.rejected_steps, longest);
  EXPECT_LE(longest, 2e-4);
  EXPECT_LT(oscillator_errors(o).first, 1e-6);
}

// A discontinuity of the right-hand side is a step end: CVODE stops exactly there and the
// forced response after it (a step force F gives the static offset F / w^2) is reached.
TEST(Integrator, CvodeStopsAtTheSystemsDiscontinuities) {
  Oscillator o;
  o.jump_time = 0.1234;
  o.jump = 100.0;
  o.zeta = 0.5;
  ode::Stats stats;
  const std::vector<double> y =
      run_oscillator(o, {.method = ode::Method::kCvode, .rtol = 1e-8, .max_step_s = 0.05}, stats);
  EXPECT_NE(std::find(o.accepted_t.begin(), o.accepted_t.end(), o.jump_time),
            o.accepted_t.end());
  EXPECT_NEAR(y[0], o.jump / (o.omega * o.omega), 1e-6);
}

// A mass dropped from p0 onto a preloaded spring (p'' = -g, and -g + a - w^2 p while p < 0): the
// force is conservative (its potential is continuous at p = 0), so the mass returns to p0; its
// jump by a at the onset is where CVODE's corrector fails.
class Bounce final : public ode::System {
 public:
  double p0 = 0.1, g = 9.81, preload = 1e4, omega = 1e4;
  double apex = 0;  // highest output after the first contact
  bool after_contact = false;
  long jacobians_begun = 0;
  std::string error;

  ode::Shape shape() const override {
    return {.size = 2, .second_order = 1, .dynamic = 2, .norm_divisor = 2};
  }
  double absolute_tolerance(int) const override { return 1e-10; }
  std::string component_name(int k) const override { return std::array{"p", "v"}[k]; }
  std::vector<double> discontinuities(double, double) const override { return {}; }
  ode::Status rhs(double, const double* y, double* yd) override {
    yd[0] = y[1];
    yd[1] = -g + (y[0] < 0 ? preload - omega * omega * y[0] : 0.0);
    return ode::Status::kOk;
  }
  void begin_jacobian(double, const double*) override { ++jacobians_begun; }
  ode::Status jacobian_column(double t, const double* y, int, double* yd) override {
    return rhs(t, y, yd);
  }
  bool step_agrees(double, const double*, const double*) override { return true; }
  void accept_step(double, const double*, ode::AtPoint) override {}
  void output(double, const double* y, ode::AtPoint) override {
    if (y[0] < 0) after_contact = true;
    if (after_contact) apex = std::max(apex, y[0]);
  }
  const std::string& last_error() const override { return error; }
};

// CVODE asks for a new Jacobian after each failed attempt; one from an earlier attempt at the
// same step serves the retry instead, and only evaluated Jacobians are counted as such. The
// bounce stays accurate: at rtol 1e-6 the apex after it equals the drop height within 1e-4
// (measured 1.8e-5; outputs every 10 us, whose sampling error at the apex is below 1e-9).
TEST(Integrator, CvodeRetriesAStepWithItsEarlierJacobianCountsOnlyEvaluatedOnesAndStaysAccurate) {
  Bounce b;
  ode::Stats stats;
  std::vector<double> y = {b.p0, 0.0};
  const double T = 2 * std::sqrt(2 * b.p0 / b.g) + 0.01;  // down, the contact, and up again
  const auto touts = ode::output_times(0.0, T, 1e-5);
  ode::integrate(b, {.method = ode::Method::kCvode, .rtol = 1e-6, .max_step_s = 1e-3}, 0.0, T,
                 y, touts, stats);
  std::printf("bounce: %ld steps, %ld Jacobians, %ld reused, %ld convergence failures, apex %.9f\n",
              stats.steps, stats.jacobian_evaluations, stats.jacobian_reuses,
              stats.convergence_failures, b.apex);
  EXPECT_GT(stats.jacobian_reuses, 0);
  EXPECT_EQ(stats.jacobian_evaluations, b.jacobians_begun);
  EXPECT_NEAR(b.apex, b.p0, 1e-4 * b.p0);
}

// The unbelted standard interior: the occupant slides and hits knee bolster, panel and
// windshield. Every contact's peak force of the CVODE run (the shipped tolerances) equals the
// RK4 run's at 1e-5 s within 1 %.
TEST(Integrator, CvodeAndRk4AgreeOnUnbeltedContactPeaks) {
  const Model cvode = test::load_config("unbelted.json");
  ASSERT_EQ(cvode.solver.method, SolverParams::Method::kCvode);
  const Model rk4 =
      test::load_config("unbelted.json", {"/solver/method=\"rk4\"", "/solver/step_s=1e-5"});
  const SimulationResult a = simulate(cvode);
  const SimulationResult b = simulate(rk4);
  ASSERT_EQ(a.contact_force_peak_N.size(), b.contact_force_peak_N.size());
  double largest = 0;
  for (double f : a.contact_force_peak_N) largest = std::max(largest, f);
  ASSERT_GT(largest, 2000.0);  // the run has real impacts
  int compared = 0;
  for (std::size_t c = 0; c < a.contact_force_peak_N.size(); ++c) {
    const double fa = a.contact_force_peak_N[c], fb = b.contact_force_peak_N[c];
    const auto& pair = cvode.contacts[c];
    const std::string name =
        cvode.ellipses[pair.ellipse].name + "/" + cvode.surfaces[pair.surface].name;
    std::printf("%-28s CVODE %9.2f N  RK4 %9.2f N  %+.3f %%\n", name.c_str(), fa, fb,
                fb > 0 ? 100 * (fa / fb - 1) : 0.0);
    // 1 % of each peak (the brief's bound for two integrators of one model). Peaks below
    // 0.5 % of the largest are grazing touches whose size depends on when an output sample
    // catches them; they are compared to 1 % of 0.5 % of the largest peak instead.
    const double scale = std::max(std::max(fa, fb), 0.005 * largest);
    EXPECT_NEAR(fa, fb, 0.01 * scale) << name;
    if (std::max(fa, fb) >= 0.005 * largest) ++compared;
  }
  EXPECT_GE(compared, 4);
  // The runs are the same physics: the same head injury measure to a few percent.
  EXPECT_NEAR(a.metrics.at("head_accel_peak_g"), b.metrics.at("head_accel_peak_g"),
              0.03 * b.metrics.at("head_accel_peak_g"));
}

// The peak metrics the accuracy of a run is judged by (docs/testing.md, Accuracy).
const std::vector<std::string> kPeakMetrics = {
    "shoulder_belt_force_peak_kN", "lap_belt_force_peak_kN", "shoulder_belt_strain_peak_pct",
    "head_accel_peak_g", "head_accel_3ms_g", "hic15", "hic36", "chest_deflection_peak_mm",
    "chest_accel_peak_g", "chest_accel_3ms_g", "vc_peak_mps", "head_excursion_peak_m",
    "hpoint_excursion_peak_m", "neck_tension_peak_kN", "neck_shear_peak_kN",
    "neck_extension_moment_peak_Nm", "neck_flexion_moment_peak_Nm", "nij_peak",
    "femur_force_peak_kN"};

// Tolerances a hundred times tighter than the shipped ones: the reference runs.
const std::vector<std::string> kTightCvode = {
    "/solver/rtol=1e-8", "/solver/atol_position_m=1e-9", "/solver/atol_velocity_mps=1e-7",
    "/solver/atol_belt=1e-8", "/solver/max_steps=200000"};

// The largest relative difference over the peak metrics the two runs have (and that are not
// zero), with its metric's name.
std::pair<double, std::string> largest_peak_difference(const SimulationResult& a,
                                                       const SimulationResult& ref) {
  std::pair<double, std::string> worst{0.0, "none"};
  for (const std::string& k : kPeakMetrics) {
    if (!a.metrics.count(k) || !ref.metrics.count(k)) continue;
    const double r = ref.metrics.at(k);
    if (std::abs(r) < 1e-6) continue;
    worst = std::max(worst, {std::abs(a.metrics.at(k) - r) / std::abs(r), k});
  }
  return worst;
}

Model with_sets(const std::string& config, std::vector<std::string> sets,
                const std::vector<std::string>& more) {
  sets.insert(sets.end(), more.begin(), more.end());
  return test::load_config(config, sets);
}

// Two independent tight references, CVODE at a hundredth of the tolerances and RK4 at 2 us,
// agree on every peak of the standard case within 1e-4 (measured 1.9e-5): each output sample
// is evaluated with the history valid at its time, not a step ahead.
TEST(Integrator, TightCvodeAndRk4At2usAgreeOnEveryPeakOfTheStandardCase) {
  const SimulationResult cvode = simulate(with_sets("standard_case.json", kTightCvode, {}));
  const SimulationResult rk4 = simulate(test::load_config(
      "standard_case.json", {"/solver/method=\"rk4\"", "/solver/step_s=2e-6"}));
  const auto [diff, metric] = largest_peak_difference(rk4, cvode);
  std::printf("RK4 at 2 us against tight CVODE: largest peak difference %.2e (%s)\n", diff,
              metric.c_str());
  EXPECT_LT(diff, 1e-4) << metric;
}

// The shipped tolerances keep every peak of six cases within 1e-3 of the tight reference
// (measured at most 3.6e-4, the 20 m/s neck shear): a speed-up that loses accuracy fails here.
TEST(Integrator, ShippedTolerancesKeepEveryPeakOfSixCasesWithinATenthOfAPercent) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"standard_case.json", {}},
      {"unbelted.json", {}},
      {"viscous_belt.json", {}},
      {"standard_case.json", {"/occupant/scale=0.8"}},
      {"standard_case.json", {"/occupant/scale=1.4"}},
      {"standard_case.json", {"/pulse/delta_v_mps=20"}}};
  for (const auto& [config, sets] : cases) {
    const SimulationResult shipped = simulate(test::load_config(config, sets));
    const SimulationResult tight = simulate(with_sets(config, sets, kTightCvode));
    const auto [diff, metric] = largest_peak_difference(shipped, tight);
    const std::string name = config + (sets.empty() ? "" : " " + sets[0]);
    std::printf("%-40s largest peak difference %.2e (%s)\n", name.c_str(), diff, metric.c_str());
    EXPECT_LT(diff, 1e-3) << name << ": " << metric;
  }
}

// A failing CVODE run says when and which state components had the largest weighted local
// errors. Unbelted, CVODE integrates q, q' and the bookkeeping integrals only: the names are
// those of the full state, and no belt unknown is among them.
TEST(Integrator, CvodeFailureNamesTheWorstStateComponents) {
  Model model = test::load_config("unbelted.json");
  bool poisoned = false;
  for (ContactPair& c : model.contacts)
    if (model.surfaces[c.surface].name == "windshield") {  // touched in the crash, not when seated
      c.law.friction = std::numeric_limits<double>::quiet_NaN();
      poisoned = true;
    }
  ASSERT_TRUE(poisoned);
  const std::string message = test::simulation_failure(model);
  ASSERT_NE(message.find("CVODE failed at t = 0."), std::string::npos) << message;
  const auto at = message.find("largest weighted local errors: ");
  ASSERT_NE(at, std::string::npos) << message;
  const std::string worst = message.substr(at);
  EXPECT_EQ(worst.find("none estimated"), std::string::npos) << worst;
  EXPECT_NE(worst.find("' ("), std::string::npos) << worst;  // a velocity named, with its error
  EXPECT_EQ(worst.find('?'), std::string::npos) << worst;
  for (const char* belt : {"defl_a1", "defl_c1", "glide_b12"})
    EXPECT_EQ(worst.find(belt), std::string::npos) << worst;
}

// A wall-clock limit stops a run that has used it up, with CVODE and RK4 alike, naming the key
// and the simulated time reached; the standard case (tens of ms) is far inside the default.
TEST(Integrator, WallClockLimitEndsARunThatExceedsIt) {
  for (const char* method : {"\"cvode\"", "\"rk4\""}) {
    Model model = test::load_config("standard_case.json", {std::string("/solver/method=") + method});
    model.solver.settle_time_s = 0;  // the limit applies to each phase: test the crash phase
    model.solver.max_wall_s = 1e-3;
    std::string message;
    try {
      simulate(model);
    } catch (const SimulationError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find("more than /solver/max_wall_s = 0.001 s"), std::string::npos)
        << method << ": " << message;
  }
  EXPECT_NO_THROW(simulate(test::load_config("standard_case.json")));
}

}  // namespace
}  // namespace psos
