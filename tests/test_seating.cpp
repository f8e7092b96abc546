// Seating (src/sim/seating.hpp): the seat track by stature, the H-point against pan and back, the
// settled state at rest, and the belt lying on the body where a test lab routes it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/dynamics.hpp"
#include "sim/kinematics.hpp"
#include "sim/occupant.hpp"
#include "sim/seating.hpp"
#include "sim/simulate.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

// The family members and isometric scales over the range the size trend is tested on.
const std::vector<std::vector<std::string>> kSizes = {
    {"/occupant/family=\"hybrid3_05f\""}, {"/occupant/family=\"hybrid3_50m\""},
    {"/occupant/family=\"hybrid3_95m\""}, {"/occupant/scale=0.6"}, {"/occupant/scale=0.8"},
    {"/occupant/scale=1.2"}, {"/occupant/scale=1.4"}};

Model load_size(const std::vector<std::string>& size) {
  std::vector<std::string> sets = size;
  sets.push_back("/solver/end_time_s=0.005");
  return test::load_config("standard_case.json", sets);
}

Kinematics settled_kinematics(const Model& m) {
  const StateVector y = settle(m);
  Kinematics kin;
  kinematic_positions(m, y.segment<kNumDof>(kIdxQ), kin);
  return kin;
}

Vec2 landmark(const Model& m, const Kinematics& kin, const std::string& name) {
  for (const Landmark& l : m.landmarks)
    if (l.name == name) return kin.point(l.segment, l.point_m);
  ADD_FAILURE() << "no landmark " << name;
  return {0, 0};
}

// docs/model.md, Seating: the 5th female full forward, the 50th male mid-track, the 95th male
// rearmost (the NHTSA and Euro NCAP seating procedures), linear between; exact to 1e-12 m.
TEST(SeatTrack, FifthForwardFiftiethMidNinetyFifthRearmostAndLinearBetween) {
  const double travel = 0.24;
  EXPECT_NEAR(seat_track_for_stature(1.501, travel), 0.12, 1e-12);
  EXPECT_NEAR(seat_track_for_stature(1.753, travel), 0.0, 1e-12);
  EXPECT_NEAR(seat_track_for_stature(1.880, travel), -0.12, 1e-12);
  EXPECT_NEAR(seat_track_for_stature(0.5 * (1.501 + 1.753), travel), 0.06, 1e-12);
  EXPECT_NEAR(seat_track_for_stature(0.5 * (1.753 + 1.880), travel), -0.06, 1e-12);
  EXPECT_NEAR(seat_track_for_stature(1.30, travel), 0.12, 1e-12);  // clamped at the stops
  EXPECT_NEAR(seat_track_for_stature(2.10, travel), -0.12, 1e-12);
}

// docs/parameters.md 7: the D-ring's height adjuster at mid travel up to the 50th male, rising
// to the top of its travel at the 95th (1.88 m) and staying there; exact to 1e-12 m.
TEST(DRingHeight, MidTravelUpToTheFiftiethRisingToTheTopAtTheNinetyFifth) {
  const double travel = 0.12;
  EXPECT_EQ(d_ring_adjust_for_stature(1.501, travel), 0.0);
  EXPECT_EQ(d_ring_adjust_for_stature(1.753, travel), 0.0);
  EXPECT_NEAR(d_ring_adjust_for_stature(0.5 * (1.753 + 1.880), travel), 0.03, 1e-12);
  EXPECT_NEAR(d_ring_adjust_for_stature(1.880, travel), 0.06, 1e-12);
  EXPECT_NEAR(d_ring_adjust_for_stature(2.45, travel), 0.06, 1e-12);  // at the stop
  // By occupant for the 95th; a number set in the config wins.
  EXPECT_NEAR(load_size(kSizes[2]).belt.a1_height_adjust_m, 0.06, 1e-12);
  std::vector<std::string> mid = kSizes[2];
  mid.push_back("/belt/upper_anchor={\"height_adjust_m\": -0.02}");
  EXPECT_EQ(load_size(mid).belt.a1_height_adjust_m, -0.02);
  EXPECT_NEAR(load_size(kSizes[2]).belt.a1_m.y() - load_size(mid).belt.a1_m.y(), 0.08, 1e-12);
}

// The 95th's shoulder node stays below the D-ring's node through the standard case (by 5 cm at
// least; measured 5.4 cm). With the D-ring at mid travel it rose 5.3 cm above it in the rebound,
// where the loaded shoulder belt can fold over B2 (docs/model.md, Limits).
TEST(DRingHeight, NinetyFifthShoulderStaysBelowTheDRingThroughTheStandardCase) {
  const SimulationResult r = simulate(test::load_config("standard_case.json", kSizes[2]));
  const std::vector<double>& b1 = r.series.at("B1_z_m");
  const std::vector<double>& b2 = r.series.at("B2_z_m");
  double highest = -1;
  for (std::size_t i = 0; i < b1.size(); ++i) highest = std::max(highest, b2[i] - b1[i]);
  EXPECT_LT(highest, -0.05);
  // The run reports the settings the seating chose: rearmost, D-ring at the top of its travel.
  EXPECT_NEAR(r.diagnostics.seat_track_m, -0.12, 1e-12);
  EXPECT_NEAR(r.diagnostics.upper_anchor_height_adjust_m, 0.06, 1e-12);
}

// Every size comes to rest in equilibrium against pan and back: at t = 0 no segment accelerates
// by more than 0.02 g (measured: at most 0.008 g), no coordinate moves faster than 0.05 m/s or
// rad/s (measured: 0.023 rad/s, the creep of regularised friction), the seat back carries part of the torso (> 10 N), and nothing passes into a vehicle
// surface it has no contact with.
TEST(Seating, EverySizeSettlesAtRestAgainstPanAndBack) {
  for (const auto& size : kSizes) {
    const Model m = load_size(size);
    const StateVector y = settle(m);
    EXPECT_LT(y.segment<kNumDof>(kIdxQd).cwiseAbs().maxCoeff(), 0.05) << size[0];
    const SimulationResult r = simulate(m);
    EXPECT_LT(r.diagnostics.initial_imbalance_g, 0.02) << size[0];
    EXPECT_GT(r.diagnostics.initial_seat_back_force_N, 10.0) << size[0];
    EXPECT_EQ(r.diagnostics.uncontacted_penetration_peak_mm, 0.0) << size[0];
  }
}

// In the settled state the interior carries the occupant's weight: the vertical contact force
// is the weight within 1 % (measured: 0.03 %; the rest is the creep of a state held at mm/s).
TEST(Seating, InteriorCarriesTheSettledWeight) {
  const Model model = test::load_config("standard_case.json");
  const StateVector y = settle(model);
  Data data;
  data.phase.pulse_active = false;
  data.phase.belt_active = false;
  data.history = fresh_history(model);
  update_history(model, data.phase, y, data.history);
  Evaluation ev;
  StateVector yd;
  evaluate(model, data, 0.0, y, ev, yd);
  const double weight = occupant_mass_kg(model) * model.gravity_mps2;
  EXPECT_NEAR(ev.F_external.y(), weight, 0.01 * weight);
  std::printf("vertical interior force at t = 0: %.1f N, weight %.1f N; horizontal %.1f N\n",
              ev.F_external.y(), weight, ev.F_external.x());
}

// The seat moves with its track and the occupant with it: the H-point of the 5th female lies
// forward of the 50th's, the 50th's forward of the 95th's (by at least half the track step less
// 3 cm for the pelvis sizes), and every H-point lies above the cushion's rear end.
TEST(Seating, HPointFollowsTheSeatTrackBySize) {
  std::vector<double> x;
  for (int i = 0; i < 3; ++i) {
    const Model m = load_size(kSizes[i]);
    const Kinematics kin = settled_kinematics(m);
    const Vec2 h = landmark(m, kin, "hpoint");
    x.push_back(h.x());
    const SurfaceParams& cushion = m.surfaces[m.seat.cushion];
    EXPECT_GT(h.y(), std::max(cushion.p1_m.y(), cushion.p2_m.y())) << kSizes[i][0];
  }
  EXPECT_GT(x[0] - x[1], 0.12 - 0.03);
  EXPECT_GT(x[1] - x[2], 0.12 - 0.03);
}

// Belt fit (docs/model.md, Seating: belt fit): the lap belt lies on the pelvis below the anterior
// superior iliac spines (at least 1 cm, else it slides onto the abdomen: submarining), and the
// shoulder belt runs down from the upper anchor to the chest, for every size: the anchor at
// least 5 cm above the chest node (measured: 20 cm for the 5th, 7 cm for a scale of 1.4).
TEST(Seating, LapBeltBelowTheIliacSpinesAndShoulderBeltDownFromTheAnchor) {
  for (const auto& size : kSizes) {
    const Model m = load_size(size);
    const Kinematics kin = settled_kinematics(m);
    const Vec2 lap = kin.point(m.belt.c_segment[2], m.belt.c_m[2]);
    const Vec2 shoulder = kin.point(m.belt.c_segment[0], m.belt.c_m[0]);
    EXPECT_LT(lap.y(), landmark(m, kin, "asis").y() - 0.01) << size[0];
    std::printf("%s: A1 above C1 %.3f m, behind %.3f m\n", size[0].c_str(),
                m.belt.a1_m.y() - shoulder.y(), shoulder.x() - m.belt.a1_m.x());
    EXPECT_GT(m.belt.a1_m.y(), shoulder.y() + 0.05) << size[0];
    EXPECT_LT(m.belt.a1_m.x(), shoulder.x()) << size[0];  // the anchor is behind the shoulder
  }
}

}  // namespace
}  // namespace psos
