#include "io/output.hpp"

#include <fmt/format.h>

#include <array>

#include "io/json_io.hpp"
#include "io/signal_io.hpp"
#include "sim/occupant.hpp"

namespace psos {

namespace {

nlohmann::json vec2(const Eigen::Vector2d& v) { return nlohmann::json::array({v.x(), v.y()}); }

const char* frame_name(int segment) { return segment < 0 ? "vehicle" : kSegmentNames[segment]; }

nlohmann::json segments_json(const Model& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < kNumSegments; ++i)
    out.push_back({{"index", i},
                   {"name", kSegmentNames[i]},
                   {"parent", kParent[i]},
                   {"mass_kg", m.segments[i].mass_kg},
                   {"joint_m", vec2(m.segments[i].joint_m)},
                   {"com_m", vec2(m.segments[i].com_m)}});
  return out;
}

nlohmann::json ellipses_json(const Model& m) {
  nlohmann::json out = nlohmann::json::array();
  for (const EllipseParams& e : m.ellipses)
    out.push_back({{"name", e.name},
                   {"segment", e.segment},
                   {"segment_name", kSegmentNames[e.segment]},
                   {"center_m", vec2(e.center_m)},
                   {"angle_rad", e.angle_rad},
                   {"semi_axes_m", {e.semi_u_m, e.semi_w_m}}});
  return out;
}

nlohmann::json surfaces_json(const Model& m) {
  nlohmann::json out = nlohmann::json::array();
  for (const SurfaceParams& s : m.surfaces)
    out.push_back({{"name", s.name},
                   {"frame", frame_name(s.frame)},
                   {"segment", s.frame},
                   {"p1_m", vec2(s.p1_m)},
                   {"p2_m", vec2(s.p2_m)},
                   {"normal_side", s.normal_side}});
  return out;
}

nlohmann::json contacts_json(const Model& m) {
  nlohmann::json out = nlohmann::json::array();
  for (const ContactPair& c : m.contacts)
    out.push_back({{"ellipse", m.ellipses[c.ellipse].name},
                   {"surface", m.surfaces[c.surface].name}});
  return out;
}

// The belt system's elements and the points each joins (docs/model.md, belt geometry): anchor
// elements a1..a3, webbing b1..b5 through the nodes B1..B6, body elements c1..c3.
constexpr std::array<std::array<const char*, 3>, 11> kBeltElements = {{
    {"a1", "A1", "B1"}, {"b1", "B1", "B2"}, {"b2", "B2", "B3"}, {"b3", "B3", "B4"},
    {"b4", "B4", "B5"}, {"b5", "B5", "B6"}, {"a3", "B6", "A3"}, {"a2", "A2", "B4"},
    {"c1", "C1", "B2"}, {"c2", "C2", "B3"}, {"c3", "C3", "B5"},
}};

nlohmann::json belt_json(const BeltParams& b) {
  if (!b.enabled) return {{"enabled", false}};
  nlohmann::json points = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    points.push_back({{"name", fmt::format("C{}", i + 1)},
                      {"segment", b.c_segment[i]},
                      {"segment_name", kSegmentNames[b.c_segment[i]]},
                      {"point_m", vec2(b.c_m[i])}});
  nlohmann::json elements = nlohmann::json::array();
  for (const auto& [name, from, to] : kBeltElements)
    elements.push_back({{"name", name}, {"from", from}, {"to", to}});
  return {{"enabled", true},
          {"anchors_m", {{"A1", vec2(b.a1_m)}, {"A2", vec2(b.a2_m)}, {"A3", vec2(b.a3_m)}}},
          {"body_points", points},
          {"elements", elements}};
}

}  // namespace

nlohmann::json geometry_json(const Model& model) {
  return {{"format_version", kGeometryFormatVersion},
          {"occupant_scale", model.occupant_scale},
          {"segments", segments_json(model)},
          {"ellipses", ellipses_json(model)},
          {"surfaces", surfaces_json(model)},
          {"contacts", contacts_json(model)},
          {"belt", belt_json(model.belt)}};
}

nlohmann::json summary_json(const SimulationResult& r, const nlohmann::json& resolved) {
  nlohmann::json s;
  s["metrics"] = nlohmann::json::object();
  for (const auto& [k, v] : r.metrics) s["metrics"][k] = v;
  const Diagnostics& d = r.diagnostics;
  const ode::Stats& st = d.solver;
  const EvaluationCounters& ec = d.evaluations;
  s["diagnostics"] = {{"belt_residual_max_N", ec.belt_residual_max_N},
                      {"belt_residual_max_time_s", ec.belt_residual_max_time_s},
                      {"steps", st.steps},
                      {"rhs_evaluations", ec.rhs_evaluations},
                      {"settle_steps", d.settle_steps},
                      {"initial_imbalance_g", d.initial_imbalance_g},
                      {"initial_seat_back_force_N", d.initial_seat_back_force_N},
                      {"seat_track_m", d.seat_track_m},
                      {"upper_anchor_height_adjust_m", d.upper_anchor_height_adjust_m},
                      {"uncontacted_penetration_peak_mm", d.uncontacted_penetration_peak_mm},
                      {"jacobian_evaluations", st.jacobian_evaluations},
                      {"jacobian_reuses", st.jacobian_reuses},
                      {"error_test_failures", st.error_test_failures},
                      {"convergence_failures", st.convergence_failures},
                      {"nonlinear_iterations", st.nonlinear_iterations},
                      {"linear_setups", st.linear_setups},
                      {"belt_restarts", st.rejected_steps},
                      {"belt_unconverged_evaluations", ec.belt_unconverged},
                      {"wall_time_s", d.wall_time_s},
                      {"joint_contact_energy_dissipated_J", d.energy_dissipated_J},
                      {"external_impulse_Ns", {d.impulse_Ns.x(), d.impulse_Ns.y()}},
                      {"body_load_impulse_Ns", {d.body_load_impulse_Ns.x(), d.body_load_impulse_Ns.y()}},
                      {"momentum_change_Ns", {d.momentum_change_Ns.x(), d.momentum_change_Ns.y()}},
                      {"psos_version", PSOS_VERSION}};
  s["config"] = resolved;
  return s;
}

std::string timeseries_csv(const TimeSeries& ts) {
  std::string out;
  out.reserve(ts.rows() * ts.names.size() * 12 + 1024);
  for (std::size_t c = 0; c < ts.names.size(); ++c) {
    if (c) out += ',';
    out += ts.names[c];
  }
  out += '\n';
  for (std::size_t r = 0; r < ts.rows(); ++r) {
    for (std::size_t c = 0; c < ts.names.size(); ++c) {
      if (c) out += ',';
      fmt::format_to(std::back_inserter(out), "{:.10g}", ts.columns[c][r]);
    }
    out += '\n';
  }
  return out;
}

namespace {

void write_simulation_files(const std::filesystem::path& dir, const Model& model,
                            const SimulationResult& result, const nlohmann::json& resolved) {
  write_file_atomic(dir / "timeseries.csv", timeseries_csv(result.series));
  write_file_atomic(dir / "geometry.json", geometry_json(model).dump(2) + "\n");
  if (model.output.isomme && result.series.rows() > 1) {
    criteria::IsoMmeTest test;
    test.test_name = "psos";
    test.test_type = "SLED";
    test.test_object_name = model.name;
    test.instrumentation_standard = "SAE J211-1";
    test.comments = "PSOS simulation, unfiltered channels";
    const auto& t = result.series.at("t_s");
    const double dt = model.output.interval_s;
    const std::string dummy = criteria_dummy(model);  // "" (code 00) for a resized occupant
    // The first nine keep their file numbers; the load cells follow where the run has them.
    for (const char* col : {"head_acc_res_g", "chest_acc_res_g", "defl_c1_m", "F_b1_N", "F_b2_N",
                            "F_b3_N", "F_b4_N", "F_b5_N", "vehicle_acc_x_mps2", "neck_Fx_N",
                            "neck_Fz_N", "neck_My_Nm", "femur_F_N"})
      if (result.series.has(col))
        test.channels.push_back(criteria::psos_isomme_channel(col, result.series.at(col), dt,
                                                              t.front(), 0, dummy));
    criteria::write_isomme(dir / "isomme", test);
  }
  write_file_atomic(dir / "summary.json", summary_json(result, resolved).dump(2) + "\n");
}

}  // namespace

void write_simulation_outputs(const std::filesystem::path& dir, const Model& model,
                              const SimulationResult& result, const nlohmann::json& resolved) {
  // summary.json, written last, marks a whole result: an earlier one goes first, and a failed
  // write (a full disk) removes what this run wrote, so old and new files never mix.
  std::error_code ec;
  std::filesystem::remove(dir / "summary.json", ec);
  try {
    write_simulation_files(dir, model, result, resolved);
  } catch (...) {
    std::filesystem::remove(dir / "timeseries.csv", ec);
    std::filesystem::remove_all(dir / "isomme", ec);
    throw;
  }
}

}  // namespace psos
