// Result files of `psos simulate` (src/io/output.cpp): the time series as CSV, the summary
// document, and geometry.json, the model's geometry for the pictures (docs/report.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "io/output.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void expect_vec2(const json& j, const Eigen::Vector2d& v, const std::string& what) {
  ASSERT_TRUE(j.is_array() && j.size() == 2) << what << ": " << j.dump();
  EXPECT_EQ(j[0].get<double>(), v.x()) << what;
  EXPECT_EQ(j[1].get<double>(), v.y()) << what;
}

TEST(Output, TimeseriesCsvHasTheHeaderAndTenSignificantDigits) {
  TimeSeries ts;
  ts.names = {"t_s", "F_b1_N"};
  ts.columns = {{0.0, 1e-4}, {1.0 / 3.0, 12345.678901234}};
  EXPECT_EQ(timeseries_csv(ts), "t_s,F_b1_N\n0,0.3333333333\n0.0001,12345.6789\n");
}

TEST(Output, SummaryJsonCarriesMetricsDiagnosticsAndTheResolvedConfig) {
  SimulationResult r;
  r.metrics["hic36"] = 538.25;
  r.diagnostics.solver.steps = 1798;
  r.diagnostics.impulse_Ns = {-1.5, 2.0};
  r.diagnostics.seat_track_m = -0.12;
  r.diagnostics.upper_anchor_height_adjust_m = 0.06;
  const json config = {{"name", "x"}};
  const json s = summary_json(r, config);
  EXPECT_EQ(s["metrics"]["hic36"].get<double>(), 538.25);
  EXPECT_EQ(s["diagnostics"]["steps"].get<long>(), 1798);
  EXPECT_EQ(s["diagnostics"]["seat_track_m"].get<double>(), -0.12);
  EXPECT_EQ(s["diagnostics"]["upper_anchor_height_adjust_m"].get<double>(), 0.06);
  EXPECT_EQ(s["diagnostics"]["external_impulse_Ns"], json::array({-1.5, 2.0}));
  EXPECT_EQ(s["config"], config);
}

// Every ellipse, occupant-fixed surface and body point of a 1.2 mass-ratio occupant is the scaled
// model's, i.e. the standard occupant's times cbrt(1.2); the vehicle's own geometry is unchanged
// but for the seat, moved rearward on its track for the taller occupant.
TEST(Output, GeometryJsonHoldsTheScaledModel) {
  const Model unit = test::load_config("standard_case.json");
  const Model m = test::load_config("standard_case.json", {"/occupant/scale=1.2"});
  const double lL = std::cbrt(1.2);
  const json g = geometry_json(m);
  EXPECT_EQ(g["format_version"].get<int>(), kGeometryFormatVersion);
  EXPECT_EQ(g["occupant_scale"].get<double>(), 1.2);
  ASSERT_EQ(g["ellipses"].size(), m.ellipses.size());
  for (std::size_t i = 0; i < m.ellipses.size(); ++i) {
    const json& e = g["ellipses"][i];
    const EllipseParams& want = m.ellipses[i];
    EXPECT_EQ(e["name"], want.name);
    EXPECT_EQ(e["segment"].get<int>(), want.segment);
    EXPECT_EQ(e["segment_name"], kSegmentNames[want.segment]);
    expect_vec2(e["center_m"], want.center_m, want.name);
    EXPECT_EQ(e["angle_rad"].get<double>(), want.angle_rad);
    expect_vec2(e["semi_axes_m"], {want.semi_u_m, want.semi_w_m}, want.name);
    EXPECT_NEAR(e["semi_axes_m"][0].get<double>(), unit.ellipses[i].semi_u_m * lL, 1e-15);
    EXPECT_NEAR(e["semi_axes_m"][1].get<double>(), unit.ellipses[i].semi_w_m * lL, 1e-15);
  }
  ASSERT_EQ(g["surfaces"].size(), m.surfaces.size());
  for (std::size_t i = 0; i < m.surfaces.size(); ++i) {
    const json& s = g["surfaces"][i];
    const SurfaceParams& want = m.surfaces[i];
    EXPECT_EQ(s["name"], want.name);
    EXPECT_EQ(s["frame"], want.frame < 0 ? "vehicle" : kSegmentNames[want.frame]);
    EXPECT_EQ(s["segment"].get<int>(), want.frame);
    expect_vec2(s["p1_m"], want.p1_m, want.name);
    expect_vec2(s["p2_m"], want.p2_m, want.name);
    EXPECT_EQ(s["normal_side"].get<int>(), want.normal_side);
    // The seat's surfaces move with its track, which follows the occupant's stature.
    const int si = static_cast<int>(i);
    const bool seat = si == m.seat.cushion || si == m.seat.back || si == m.seat.head_restraint;
    const double f = want.frame < 0 ? 1.0 : lL;
    const double track = seat ? m.seat.track_m - unit.seat.track_m : 0.0;
    EXPECT_NEAR(s["p2_m"][0].get<double>(), unit.surfaces[i].p2_m.x() * f + track, 1e-15)
        << want.name;
  }
  const json& belt = g["belt"];
  EXPECT_TRUE(belt["enabled"].get<bool>());
  // The D-ring's height adjuster follows the stature too (raised for the taller occupant).
  EXPECT_GT(m.belt.a1_height_adjust_m, 0.0);
  expect_vec2(belt["anchors_m"]["A1"], m.belt.a1_m, "A1");
  EXPECT_NEAR(m.belt.a1_m.y(), unit.belt.a1_m.y() + m.belt.a1_height_adjust_m, 1e-15);
  EXPECT_EQ(m.belt.a1_m.x(), unit.belt.a1_m.x());
  expect_vec2(belt["anchors_m"]["A3"], m.belt.a3_m, "A3");
  for (int i = 0; i < 3; ++i) {
    const json& c = belt["body_points"][i];
    EXPECT_EQ(c["segment"].get<int>(), m.belt.c_segment[i]);
    expect_vec2(c["point_m"], m.belt.c_m[i], c["name"].get<std::string>());
    EXPECT_NEAR(c["point_m"][0].get<double>(), unit.belt.c_m[i].x() * lL, 1e-15);
  }
}

TEST(Output, GeometryJsonNamesEverySegmentWithItsParentAndMassAndEveryContactPair) {
  const Model m = test::load_config("standard_case.json");
  const json g = geometry_json(m);
  ASSERT_EQ(g["segments"].size(), static_cast<std::size_t>(kNumSegments));
  for (int i = 0; i < kNumSegments; ++i) {
    EXPECT_EQ(g["segments"][i]["name"], kSegmentNames[i]);
    EXPECT_EQ(g["segments"][i]["parent"].get<int>(), kParent[i]);
    expect_vec2(g["segments"][i]["joint_m"], m.segments[i].joint_m, kSegmentNames[i]);
    expect_vec2(g["segments"][i]["com_m"], m.segments[i].com_m, kSegmentNames[i]);
    EXPECT_EQ(g["segments"][i]["mass_kg"].get<double>(), m.segments[i].mass_kg);
  }
  ASSERT_EQ(g["contacts"].size(), m.contacts.size());
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    EXPECT_EQ(g["contacts"][i]["ellipse"], m.ellipses[m.contacts[i].ellipse].name);
    EXPECT_EQ(g["contacts"][i]["surface"], m.surfaces[m.contacts[i].surface].name);
  }
}

// The eleven elements of the belt system join anchors, nodes and body points as in
// docs/model.md: the webbing A1-B1-...-B6-A3, the buckle A2-B4, the body elements C_i to nodes.
TEST(Output, GeometryJsonJoinsTheBeltElementsAsTheModelDoes) {
  const json g = geometry_json(test::load_config("standard_case.json"));
  std::map<std::string, std::pair<std::string, std::string>> ends;
  for (const json& e : g["belt"]["elements"]) ends[e["name"]] = {e["from"], e["to"]};
  const std::map<std::string, std::pair<std::string, std::string>> want = {
      {"a1", {"A1", "B1"}}, {"b1", {"B1", "B2"}}, {"b2", {"B2", "B3"}}, {"b3", {"B3", "B4"}},
      {"b4", {"B4", "B5"}}, {"b5", {"B5", "B6"}}, {"a3", {"B6", "A3"}}, {"a2", {"A2", "B4"}},
      {"c1", {"C1", "B2"}}, {"c2", {"C2", "B3"}}, {"c3", {"C3", "B5"}}};
  EXPECT_EQ(ends, want);
}

TEST(Output, GeometryJsonOfAnUnbeltedRunSaysSoAndHasNoAnchors) {
  const json g = geometry_json(test::load_config("unbelted.json"));
  EXPECT_EQ(g["belt"], json({{"enabled", false}}));
}

// write_simulation_outputs puts geometry.json beside summary.json, equal to geometry_json.
TEST(Output, WriteSimulationOutputsWritesTheGeometryBesideTheSummary) {
  const test::ScratchDir dir;
  const Model m = test::load_config("standard_case.json", {"/occupant/scale=0.8"});
  SimulationResult r;
  r.series.names = {"t_s"};
  r.series.columns = {{0.0}};
  write_simulation_outputs(dir.path(), m, r, json::object());
  ASSERT_TRUE(fs::exists(dir.path() / "summary.json"));
  EXPECT_EQ(read_json(dir.path() / "geometry.json"), geometry_json(m));
}

}  // namespace
}  // namespace psos
