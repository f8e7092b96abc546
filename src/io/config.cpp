#include "io/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "base/error.hpp"
#include "base/units.hpp"
#include "io/json_io.hpp"
#include "io/json_reader.hpp"
#include "io/occupant_family.hpp"
#include "io/reference_test.hpp"
#include "sim/occupant.hpp"
#include "sim/pulse.hpp"
#include "sim/seating.hpp"
#include "io/signal_io.hpp"

namespace psos {

using nlohmann::json;

namespace {

constexpr double kDeg = kRadPerDeg;
// How the configuration sizes the occupant.
struct OccupantSize {
  double scale = 1.0;
  std::optional<double> mass_kg, stature_m;
};

int segment_index(ObjectReader& n, const std::string& key, bool allow_vehicle) {
  std::vector<std::string> names(kSegmentNames.begin(), kSegmentNames.end());
  if (allow_vehicle) names.push_back("vehicle");
  const int i = n.choice(key, names);
  return i == kNumSegments ? -1 : i;
}

Table read_table(ObjectReader n, const std::string& xkey, const std::string& ykey, const Range& xr,
                 const Range& yr, bool increasing_y) {
  Table t;
  t.x = n.numbers(xkey, xr, 2, true);
  t.y = n.numbers(ykey, yr, 2, false);
  if (t.x.size() != t.y.size())
    n.fail_expected(ykey, fmt::format("{} values, one per entry of {}", t.x.size(), xkey));
  if (increasing_y)
    for (std::size_t i = 1; i < t.y.size(); ++i)
      if (t.y[i] < t.y[i - 1])
        n.fail_at(n.at(ykey) + "/" + std::to_string(i),
                  "expected a non-decreasing force (a loading curve must be monotonic)");
  n.finish();
  return t;
}

// The data set's published totals and landmarks (composed from /occupant/family).
void read_anthropometry(ObjectReader& n, Model& m) {
  if (n.has("anthropometry")) {
    ObjectReader a = n.object("anthropometry");
    m.anthropometry.mass_kg = a.number("mass_kg", kPositive);
    m.anthropometry.stature_m = a.number("stature_m", kPositive);
    m.anthropometry.sitting_height_m = a.number("sitting_height_m", kPositive);
    a.finish();
  }
  if (!n.has("landmarks")) return;
  ObjectReader lm = n.object("landmarks");
  for (const std::string& name : lm.keys()) {
    ObjectReader l = lm.object(name);
    m.landmarks.push_back({name, segment_index(l, "segment", false), l.vec2("point_m")});
    l.finish();
  }
  lm.finish();
}

// Size: the isometric /occupant/scale, or a mass and a stature of the occupant's own.
void read_size(ObjectReader& n, OccupantSize& size) {
  size.scale = n.number_or("scale", size.scale, Range{0.2, 5.0, false});
  if (n.has("mass_kg")) size.mass_kg = n.number("mass_kg", Range{10, 300, false});
  else n.mark("mass_kg");
  if (n.has("stature_m")) size.stature_m = n.number("stature_m", Range{0.8, 2.5, false});
  else n.mark("stature_m");
  if (size.scale != 1.0 && (size.mass_kg || size.stature_m))
    n.fail_expected("scale", "1 (the default) with mass_kg or stature_m: one way to size at once",
                    n.get("scale"));
}

void read_segments(ObjectReader segs, Model& m) {
  for (int s = 0; s < kNumSegments; ++s) {
    ObjectReader g = segs.object(kSegmentNames[s]);
    SegmentParams& p = m.segments[s];
    p.mass_kg = g.number("mass_kg", kPositive);
    p.inertia_kgm2 = g.number("inertia_kgm2", kPositive);
    p.com_m = g.vec2("com_m");
    if (s != kPelvis) p.joint_m = g.vec2("joint_m");
    p.initial_angle_rad = g.number("initial_angle_deg", Range{-360, 360}) * kDeg;
    g.finish();
  }
  segs.finish();
}

// One joint j; its neutral angle "initial" is the relative angle of the initial posture.
void read_joint(ObjectReader g, const Model& m, int j, JointParams& p) {
  p.stiffness_Nm_per_rad = g.number("stiffness_Nm_per_rad", kNonNegative);
  p.damping_Nms_per_rad = g.number("damping_Nms_per_rad", kNonNegative);
  p.friction_Nm = g.number("friction_Nm", kNonNegative);
  p.friction_velocity_radps =
      g.number_or("friction_velocity_radps", p.friction_velocity_radps, kPositive);
  const int s = j + 1;
  const double initial_rel =
      m.segments[s].initial_angle_rad - m.segments[kParent[s]].initial_angle_rad;
  p.neutral_at_posture = g.is_keyword("neutral_deg", "initial");
  if (p.neutral_at_posture) p.neutral_rad = initial_rel;
  else if (const json& nv = g.require("neutral_deg"); nv.is_number())
    p.neutral_rad = nv.get<double>() * kDeg;
  else g.fail_expected("neutral_deg", "a number of degrees or \"initial\"", &nv);
  // Stops are measured from the neutral angle: stop_min_deg <= 0 <= stop_max_deg.
  p.stop_min_rad = p.neutral_rad + g.number("stop_min_deg", Range{-360, 0}) * kDeg;
  p.stop_max_rad = p.neutral_rad + g.number("stop_max_deg", Range{0, 360}) * kDeg;
  p.stop_stiffness_Nm_per_rad = g.number("stop_stiffness_Nm_per_rad", kNonNegative);
  p.stop_ramp_rad = g.number("stop_ramp_deg", kPositive) * kDeg;
  p.stop_damping_Nms_per_rad =
      g.number_or("stop_damping_Nms_per_rad", p.stop_damping_Nms_per_rad, kNonNegative);
  g.finish();
}

void read_ellipses(ObjectReader& n, Model& m) {
  const json& ell = n.array("ellipses", 1, 20);
  for (std::size_t i = 0; i < ell.size(); ++i) {
    ObjectReader e = n.element("ellipses", i);
    EllipseParams p;
    p.name = e.string("name");
    for (const auto& other : m.ellipses)
      if (other.name == p.name) e.fail_expected("name", "a name not used by another ellipse");
    p.segment = segment_index(e, "segment", false);
    p.center_m = e.vec2("center_m");
    p.angle_rad = e.number_or("angle_deg", p.angle_rad / kDeg, Range{-360, 360}) * kDeg;
    const Eigen::Vector2d ax = e.vec2("semi_axes_m");
    if (!(ax.x() > 0) || !(ax.y() > 0)) e.fail_expected("semi_axes_m", "two positive semi-axes");
    p.semi_u_m = ax.x();
    p.semi_w_m = ax.y();
    e.finish();
    m.ellipses.push_back(p);
  }
}

void read_occupant(ObjectReader n, Model& m, OccupantSize& size) {
  if (const json* f = n.get("family")) m.family = f->get<std::string>();  // composed before
  n.mark("composed_from");
  read_size(n, size);
  m.occupant_scale = size.scale;
  read_anthropometry(n, m);
  m.hpoint_seated = n.is_keyword("hpoint_m", "seated");
  if (!m.hpoint_seated) m.hpoint_m = n.vec2("hpoint_m");
  read_segments(n.object("segments"), m);
  ObjectReader joints = n.object("joints");
  for (int j = 0; j < kNumSegments - 1; ++j)
    read_joint(joints.object(kJointNames[j]), m, j, m.joints[j]);
  joints.finish();
  read_ellipses(n, m);
  n.finish();
}

ContactLaw read_contact_law(ObjectReader n) {
  ContactLaw law;
  law.loading_N = read_table(n.object("loading"), "depth_m", "force_N", kNonNegative,
                             kNonNegative, true);
  if (law.loading_N.x.front() != 0.0 || law.loading_N.y.front() != 0.0)
    n.fail_expected("loading", "a table starting at depth 0 with force 0");
  law.unloading_stiffness_N_per_m =
      n.number_or("unloading_stiffness_N_per_m", law.unloading_stiffness_N_per_m, kNonNegative);
  law.damping_Ns_per_m = n.number_or("damping_Ns_per_m", law.damping_Ns_per_m, kNonNegative);
  law.friction = n.number_or("friction", law.friction, Range{0, 5, false});
  law.friction_velocity_mps =
      n.number_or("friction_velocity_mps", law.friction_velocity_mps, kPositive);
  n.finish();
  return law;
}

// The seat: its surfaces by name, and the track position (by occupant unless a number).
void read_seat(ObjectReader& n, Model& m) {
  if (!n.has("seat")) {
    n.mark("seat");
    return;
  }
  ObjectReader seat = n.object("seat");
  std::vector<std::string> names;
  for (const SurfaceParams& sf : m.surfaces)
    if (sf.frame < 0) names.push_back(sf.name);
  auto surface = [&](const std::string& key) {
    const std::string name = names[seat.choice(key, names)];
    for (std::size_t i = 0; i < m.surfaces.size(); ++i)
      if (m.surfaces[i].name == name) return static_cast<int>(i);
    return -1;
  };
  m.seat.cushion = surface("cushion");
  m.seat.back = surface("back");
  m.seat.head_restraint = seat.has("head_restraint") ? surface("head_restraint") : -1;
  m.seat.floor = seat.has("floor") ? surface("floor") : -1;
  m.seat.travel_m = seat.number_or("travel_m", m.seat.travel_m, Range{0, 1, false});
  m.seat.track_by_occupant = seat.is_keyword("track_m", "by_occupant");
  if (!m.seat.track_by_occupant) {
    m.seat.track_m = seat.number("track_m", Range{-m.seat.travel_m / 2, m.seat.travel_m / 2});
  }
  seat.finish();
}

void read_vehicle(ObjectReader n, Model& m) {
  const json& surf = n.array("surfaces", 1, 30);
  int fixed = 0;
  for (std::size_t i = 0; i < surf.size(); ++i) {
    ObjectReader e = n.element("surfaces", i);
    SurfaceParams p;
    p.name = e.string("name");
    for (const auto& other : m.surfaces)
      if (other.name == p.name) e.fail_expected("name", "a name not used by another surface");
    p.frame = e.has("frame") ? segment_index(e, "frame", true) : -1;
    e.set_default("frame", "vehicle");
    e.mark("frame");
    p.p1_m = e.vec2("p1_m");
    p.p2_m = e.vec2("p2_m");
    if ((p.p2_m - p.p1_m).norm() < 1e-6) e.fail_expected("p2_m", "a point distinct from p1_m");
    const long long side = e.integer("normal_side");
    if (side != 1 && side != -1) e.fail_expected("normal_side", "+1 or -1", e.get("normal_side"));
    p.normal_side = static_cast<int>(side);
    if (p.frame < 0 && ++fixed > 10)
      e.fail_expected("frame",
                      "at most 10 vehicle line segments (docs/model.md, Interior and contacts)");
    e.finish();
    m.surfaces.push_back(p);
  }
  ObjectReader laws = n.object("contact_laws");
  std::map<std::string, ContactLaw> law_map;
  for (const auto& k : laws.keys()) law_map[k] = read_contact_law(laws.object(k));
  laws.finish();
  const json& pairs = n.array("contacts", 0, 200);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    ObjectReader e = n.element("contacts", i);
    ContactPair cp;
    std::vector<std::string> enames, snames, lnames;
    for (const auto& x : m.ellipses) enames.push_back(x.name);
    for (const auto& x : m.surfaces) snames.push_back(x.name);
    for (const auto& [k, v] : law_map) lnames.push_back(k);
    cp.ellipse = e.choice("ellipse", enames);
    cp.surface = e.choice("surface", snames);
    cp.law = law_map.at(lnames[e.choice("law", lnames)]);
    cp.edges_only = e.boolean_or("edges_only", cp.edges_only);
    if (m.surfaces[cp.surface].frame == m.ellipses[cp.ellipse].segment)
      e.fail_expected("surface", "a surface on another segment than the ellipse's own");
    e.finish();
    m.contacts.push_back(cp);
  }
  read_seat(n, m);
  n.finish();
}

// /pulse/table: times and accelerations in g.
Table read_pulse_table(ObjectReader& n) {
  Table t;
  ObjectReader tab = n.object("table");
  t.x = tab.numbers("t_s", kAnyNumber, 2, true);
  t.y = tab.numbers("a_g", kAnyNumber, 2, false);
  if (t.y.size() != t.x.size()) tab.fail_expected("a_g", fmt::format("{} values", t.x.size()));
  for (double& a : t.y) a *= kStandardGravity_mps2;
  tab.finish();
  return t;
}

// /pulse/file: a CSV, ISO-MME or NHTSA signal, in the unit the config or the file states.
Table read_pulse_file(ObjectReader& n, const std::filesystem::path& base_dir) {
  const std::string file = n.string("file");
  const int format = n.choice_or("format", "csv", {"csv", "isomme", "nhtsa"});
  const auto path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                              : base_dir / file;
  // The resolved document names the file absolutely, so that it works from anywhere.
  n.resolved("file") = std::filesystem::absolute(path).lexically_normal().string();
  criteria::Signal sig;
  if (format == 0)
    sig = criteria::read_csv_signal(path, n.string("time_column"), n.string("accel_column"));
  else if (format == 1)
    sig = criteria::read_isomme_channel(path);
  else
    sig = criteria::read_nhtsa_ascii(path);
  // The unit: stated in the config, else the file's own; one of them must say it.
  const std::string file_unit = criteria::canonical_unit(sig.unit);
  const std::string unit_default = file_unit == "m/s2" ? "m/s2" : "g";
  if (!n.has("accel_unit") && file_unit != "g" && file_unit != "m/s2")
    n.fail_expected("accel_unit",
                    fmt::format("\"g\" or \"m/s2\" (the file {} does not state a known "
                                "acceleration unit)",
                                path.string()));
  const int unit = n.choice_or("accel_unit", unit_default, {"g", "m/s2"});
  Table t;
  t.x = sig.t_s;
  t.y = sig.values;
  if (t.x.size() < 2) n.fail_expected("file", "a signal with at least two samples");
  if (unit == 0)
    for (double& a : t.y) a *= kStandardGravity_mps2;
  return t;
}

// Sign convention of a table or file: a frontal crash decelerates, a_x < 0. Accept either sign
// and store the deceleration as negative (stated in docs/config.md).
void store_as_deceleration(Table& t) {
  double area = 0;
  for (std::size_t i = 1; i < t.x.size(); ++i)
    area += 0.5 * (t.y[i] + t.y[i - 1]) * (t.x[i] - t.x[i - 1]);
  if (area > 0)
    for (double& a : t.y) a = -a;
}

void read_pulse(ObjectReader n, Model& m, const std::filesystem::path& base_dir) {
  const int type = n.choice("type", {"half_sine", "trapezoid", "table", "file"});
  const double dv = n.number("delta_v_mps", Range{0, 100, true});
  const int scaling = n.choice_or("scaling", "amplitude", {"amplitude", "time"});
  const auto sc = scaling == 0 ? PulseScaling::kAmplitude : PulseScaling::kTime;
  if (type == 0) {
    m.pulse = make_half_sine_pulse(dv, n.number("duration_s", Range{1e-3, 1, false}));
  } else if (type == 1) {
    const double d = n.number("duration_s", Range{1e-3, 1, false});
    const double rise = n.number("rise_s", kNonNegative), fall = n.number("fall_s", kNonNegative);
    if (rise + fall > d) n.fail_expected("fall_s", "rise_s + fall_s no longer than duration_s");
    m.pulse = make_trapezoid_pulse(dv, d, rise, fall);
  } else {
    Table t = type == 2 ? read_pulse_table(n) : read_pulse_file(n, base_dir);
    store_as_deceleration(t);
    if (pulse_delta_v(t) <= 0)
      n.fail_expected("delta_v_mps", "a pulse with a non-zero velocity change");
    m.pulse = make_table_pulse(t, dv, sc);
  }
  n.finish();
}

ElementLaw read_element_law(ObjectReader n, bool strain_axis, double regularization_time_s) {
  ElementLaw law;
  const std::string xkey = strain_axis ? "strain" : "deflection_m";
  const int kind = n.choice("elastic", {"table", "polynomial"});
  if (kind == 0) {
    law.elastic = ElementLaw::Elastic::kTable;
    law.loading = read_table(n.object("loading"), xkey, "force_N", kNonNegative, kNonNegative,
                             true);
    if (law.loading.x.front() != 0 || law.loading.y.front() != 0)
      n.fail_expected("loading", "a table starting at " + xkey + " 0 with force 0");
    if (n.has("unloading")) {
      law.unloading = read_table(n.object("unloading"), xkey, "force_N", kNonNegative,
                                 kNonNegative, true);
      // The unloading table is given from the loading table's last point downwards.
      if (std::abs(law.unloading.x.back() - law.loading.x.back()) > 1e-12 ||
          std::abs(law.unloading.y.back() - law.loading.y.back()) > 1e-6 * law.loading.y.back())
        n.fail_expected("unloading", "a table ending at the last point of the loading table");
    }
  } else {
    law.elastic = ElementLaw::Elastic::kPolynomial;
    law.poly_k = n.numbers("k", kAnyNumber, 1, false);
  }
  if (n.has("c")) law.poly_c = n.numbers("c", kNonNegative, 0, false);
  else n.set_default("c", json::array());
  n.mark("c");
  // The regularising damping: time constant times the law's reference stiffness (the largest
  // loading slope of a table, or k1 of a polynomial).
  double k_ref = 0;
  if (kind == 0) {
    for (std::size_t i = 1; i < law.loading.x.size(); ++i)
      k_ref = std::max(k_ref, (law.loading.y[i] - law.loading.y[i - 1]) /
                                  (law.loading.x[i] - law.loading.x[i - 1]));
  } else {
    k_ref = std::abs(law.poly_k[0]);
  }
  law.regularization_damping = regularization_time_s * k_ref;
  n.finish();
  return law;
}

// The point of a named landmark of the occupant on `segment`.
Vec2 landmark_point(ObjectReader& n, const std::string& key, const Model& m, int segment) {
  const std::string name = n.string(key);
  for (const Landmark& l : m.landmarks)
    if (l.name == name) {
      if (l.segment != segment)
        n.fail_expected(key, fmt::format("a landmark on {}, not on {}", kSegmentNames[segment],
                                         kSegmentNames[l.segment]));
      return l.point_m;
    }
  std::vector<std::string> names;
  for (const Landmark& l : m.landmarks) names.push_back(l.name);
  n.fail_expected(key, fmt::format("a landmark of the occupant ({})",
                                   names.empty() ? "it has none" : fmt::format("{}", fmt::join(names, ", "))),
                  n.get(key));
}

// True if /belt/elements/<element> names the law `lname`.
bool elements_json_uses(ObjectReader& belt_node, const std::string& element,
                        const std::string& lname) {
  const json& e = belt_node.require("elements");
  return e.contains(element) && e[element].is_string() && e[element].get<std::string>() == lname;
}

// When a pretensioner fires: {"time_s": t} or {"sensor": {"level_g", "duration_s", "delay_s"}}.
void read_firing(ObjectReader f, PretensionerParams& pt) {
  if (f.has("time_s") == f.has("sensor"))
    f.fail_expected("time_s", "exactly one of time_s and sensor");
  if (f.has("time_s")) {
    pt.fire_time_s = f.number("time_s", Range{0, 10, false});
  } else {
    pt.by_sensor = true;
    ObjectReader s = f.object("sensor");
    pt.sensor_level_g = s.number_or("level_g", pt.sensor_level_g, kPositive);
    pt.sensor_duration_s = s.number_or("duration_s", pt.sensor_duration_s, Range{0, 1, false});
    pt.sensor_delay_s = s.number_or("delay_s", pt.sensor_delay_s, Range{0, 1, false});
    s.finish();
  }
  f.finish();
}

// /belt/pretensioners/N: retractor (force against time, up to a stroke), buckle or anchor (a
// stroke over a duration).
PretensionerParams read_pretensioner(ObjectReader n, bool has_retractor) {
  PretensionerParams pt;
  const int kind = n.choice("type", {"retractor", "buckle", "anchor"});
  pt.kind = static_cast<PretensionerParams::Kind>(kind);
  if (pt.kind == PretensionerParams::Kind::kRetractor && !has_retractor)
    n.fail_expected("type", "buckle or anchor (a retractor pretensioner needs /belt/retractor)");
  read_firing(n.object("fire"), pt);
  pt.stroke_m = n.number("stroke_m", Range{0, 0.5, true});
  if (pt.kind == PretensionerParams::Kind::kRetractor) {
    if (n.has("force_time") == n.has("pull_in_time"))
      n.fail_expected("force_time", "exactly one of force_time and pull_in_time");
    if (n.has("force_time")) {
      pt.force_time_N = read_table(n.object("force_time"), "time_s", "force_N", kNonNegative,
                                   kNonNegative, false);
      pt.force_time_N.extrapolate_linear = false;
    } else {
      pt.pull_in_time_m = read_table(n.object("pull_in_time"), "time_s", "pull_in_m",
                                     kNonNegative, Range{0, pt.stroke_m, false}, false);
      pt.pull_in_time_m.extrapolate_linear = false;
      pt.force_N = n.number("force_N", kPositive);
    }
    pt.free_speed_mps = n.number_or("free_speed_mps", pt.free_speed_mps, kPositive);
  } else {
    pt.duration_s = n.number("duration_s", Range{0, 1, true});
  }
  n.finish();
  return pt;
}

// /belt/load_limiter: the limiter in the locked retractor.
LoadLimiterParams read_load_limiter(ObjectReader n) {
  using Kind = LoadLimiterParams::Kind;
  LoadLimiterParams l;
  l.kind = static_cast<Kind>(1 + n.choice("type", {"constant", "two_stage", "table", "spool"}));
  if (l.kind == Kind::kConstant || l.kind == Kind::kTwoStage)
    l.force_N = n.number("force_N", kPositive);
  if (l.kind == Kind::kTwoStage) {
    l.stage2_force_N = n.number("stage2_force_N", kPositive);
    if (n.has("switch_time_s") == n.has("switch_payout_m"))
      n.fail_expected("switch_time_s", "exactly one of switch_time_s and switch_payout_m");
    if (n.has("switch_time_s")) l.switch_time_s = n.number("switch_time_s", kPositive);
    else l.switch_payout_m = n.number("switch_payout_m", kPositive);
  } else if (l.kind == Kind::kTable) {
    l.force_payout = read_table(n.object("force_payout"), "payout_m", "force_N", kNonNegative,
                                kPositive, false);
    l.force_payout.extrapolate_linear = false;
  } else if (l.kind == Kind::kSpool) {
    l.torque_Nm = n.number("torque_Nm", kPositive);
    l.spool_radius_m = n.number("spool_radius_m", Range{0.001, 0.2, false});
    l.webbing_thickness_m = n.number_or("webbing_thickness_m", l.webbing_thickness_m,
                                        Range{1e-4, 0.01, false});
  }
  if (n.has("stroke_m")) l.stroke_m = n.number("stroke_m", kPositive);
  n.finish();
  return l;
}

// /belt/retractor: free against its rewind spring until it locks (vehicle- or webbing-sensitive),
// then the film spool's law.
RetractorParams read_retractor(ObjectReader n, double regularization_time_s) {
  RetractorParams r;
  r.present = true;
  r.rewind_force_N = n.number_or("rewind_force_N", r.rewind_force_N, Range{0, 100, false});
  r.free_damping_Ns_per_m =
      n.number_or("free_damping_Ns_per_m", r.free_damping_Ns_per_m, Range{0.01, 1e4, false});
  r.spool_webbing_m = n.number_or("spool_webbing_m", r.spool_webbing_m, kPositive);
  ObjectReader lock = n.object("locking");
  r.locking_payout_m = lock.number_or("payout_m", r.locking_payout_m, Range{0, 0.2, false});
  if (lock.has("vehicle")) {
    ObjectReader v = lock.object("vehicle");
    r.vehicle_sensitive = true;
    r.vehicle_threshold_g = v.number_or("threshold_g", r.vehicle_threshold_g, kPositive);
    r.vehicle_delay_s = v.number_or("delay_s", r.vehicle_delay_s, Range{0, 1, false});
    v.finish();
  }
  if (lock.has("webbing")) {
    ObjectReader w = lock.object("webbing");
    r.webbing_sensitive = true;
    r.webbing_rate_mps = w.number_or("rate_mps", r.webbing_rate_mps, kPositive);
    w.finish();
  }
  lock.finish();
  if (n.has("film_spool")) {
    r.film_spool = read_element_law(n.object("film_spool"), false, regularization_time_s);
  } else {
    // Without data: a stiff linear spool (docs/restraints.md, film spool).
    r.film_spool.elastic = ElementLaw::Elastic::kPolynomial;
    r.film_spool.poly_k = {kDefaultFilmSpoolStiffness_N_per_m};
    r.film_spool.regularization_damping = regularization_time_s * kDefaultFilmSpoolStiffness_N_per_m;
  }
  n.finish();
  return r;
}

void read_belt_hardware(ObjectReader& n, BeltParams& b) {
  const double tau = b.regularization_time_s;
  if (n.has("retractor")) b.retractor = read_retractor(n.object("retractor"), tau);
  if (n.has("load_limiter")) {
    if (!b.retractor.present)
      n.fail_expected("load_limiter",
                      "a /belt/retractor to sit in (a limiter is part of its spool)");
    b.retractor.limiter = read_load_limiter(n.object("load_limiter"));
    const LoadLimiterParams& l = b.retractor.limiter;
    if (l.kind == LoadLimiterParams::Kind::kSpool &&
        !(l.spool_radius_m * l.spool_radius_m >
          l.webbing_thickness_m * b.retractor.spool_webbing_m / std::numbers::pi))
      n.fail_expected("load_limiter", "a spool radius that holds /belt/retractor/spool_webbing_m");
  }
  if (n.has("pretensioners")) {
    const json& arr = n.array("pretensioners", 0, 8);
    for (std::size_t i = 0; i < arr.size(); ++i)
      b.pretensioners.push_back(read_pretensioner(n.element("pretensioners", i),
                                                  b.retractor.present));
  }
}

// /belt/anchors_m, the upper anchor's height adjuster and the lateral offsets.
void read_belt_anchors(ObjectReader& n, BeltParams& b) {
  ObjectReader anchors = n.object("anchors_m");
  b.a1_m = anchors.vec2("A1");
  b.a2_m = anchors.vec2("A2");
  b.a3_m = anchors.vec2("A3");
  anchors.finish();
  // The upper anchor's height adjuster moves A1 vertically, by occupant unless a number; the
  // seating adds it to A1 (src/sim/seating.cpp).
  ObjectReader upper = n.object_or_empty("upper_anchor");
  b.a1_height_travel_m =
      upper.number_or("travel_m", b.a1_height_travel_m, Range{0, 0.3, false});
  b.a1_height_by_occupant = upper.is_keyword("height_adjust_m", "by_occupant");
  if (!b.a1_height_by_occupant)
    b.a1_height_adjust_m = upper.number("height_adjust_m", Range{-0.15, 0.15, false});
  upper.finish();
  ObjectReader lateral = n.object_or_empty("lateral_offsets_m");
  b.lateral_offset_m[0] = lateral.number_or("A1", b.lateral_offset_m[0], Range{0, 1, false});
  b.lateral_offset_m[1] = lateral.number_or("A3", b.lateral_offset_m[1], Range{0, 1, false});
  lateral.finish();
}

// /belt/body_points: C1..C3 on their segments, at a landmark or a point.
void read_belt_body_points(ObjectReader& n, Model& m) {
  BeltParams& b = m.belt;
  ObjectReader points = n.object("body_points");
  static const std::array<const char*, 3> cnames = {"C1", "C2", "C3"};
  for (int i = 0; i < 3; ++i) {
    ObjectReader c = points.object(cnames[i]);
    b.c_segment[i] = segment_index(c, "segment", false);
    b.c_length_m[i] = c.number("length_m", kPositive);
    // At a landmark where the belt lies on the body: C_i is length_m inside it, towards +w (the
    // front of the torso segments is their -w side, docs/config.md 2.2).
    if (c.has("landmark")) {
      b.c_m[i] = landmark_point(c, "landmark", m, b.c_segment[i]) + Vec2(0, b.c_length_m[i]);
      c.mark("point_m");
    } else {
      b.c_m[i] = c.vec2("point_m");
      c.mark("landmark");
    }
    c.finish();
  }
  points.finish();
}

// /belt/laws and /belt/elements: the law of each of the 11 elements.
void read_belt_laws(ObjectReader& n, BeltParams& b) {
  const double tau = b.regularization_time_s;
  ObjectReader laws = n.object("laws");
  ObjectReader elements = n.object("elements");
  static const std::array<const char*, 11> enames = {"a1", "a2", "a3", "c1", "c2", "c3",
                                                     "b1", "b2", "b3", "b4", "b5"};
  std::vector<std::string> lnames = laws.keys();
  for (int e = 0; e < 11; ++e) {
    const std::string lname = lnames.empty() ? "" : lnames[elements.choice(enames[e], lnames)];
    if (lnames.empty()) elements.fail_expected(enames[e], "a law name (no laws defined)");
    const bool strain = e >= 6;
    ElementLaw law = read_element_law(laws.object(lname), strain, tau);
    if (e < 3) b.anchor[e] = law;
    else if (e < 6) b.body[e - 3] = law;
    else b.webbing[e - 6] = law;
  }
  elements.finish();
  // Laws that no element uses (kept for variants and --set) are still validated.
  for (const auto& lname : lnames) {
    bool used = false;
    for (int e = 0; e < 11; ++e) used = used || elements_json_uses(n, enames[e], lname);
    if (!used) {
      ObjectReader lawnode = laws.object(lname);
      const bool strain = lawnode.has("loading") && lawnode.object("loading").has("strain");
      read_element_law(laws.object(lname), strain, tau);
    }
  }
  laws.finish();
}

void read_belt(ObjectReader n, Model& m) {
  BeltParams& b = m.belt;
  b.enabled = n.boolean_or("enabled", b.enabled);
  if (!b.enabled) {
    // A disabled belt may keep its data (to switch it on by --set); it is not validated.
    for (const auto& k : n.keys()) n.mark(k);
    n.finish();
    return;
  }
  read_belt_anchors(n, b);
  b.a2_length_m = n.number("buckle_length_m", kPositive);
  read_belt_body_points(n, m);
  const auto mu = n.numbers("friction", Range{0, 2, false}, 4, false);
  if (mu.size() != 4) n.fail_expected("friction", "four friction coefficients (B2, B3, B4, B5)");
  for (int k = 0; k < 4; ++k) b.friction[k] = mu[k];
  b.slack_m = n.number_or("slack_m", b.slack_m, Range{0, 0.5, false});
  b.regularization_time_s =
      n.number_or("regularization_time_s", b.regularization_time_s, Range{1e-6, 1e-2, false});
  b.glide_damping_Ns_per_m =
      n.number_or("glide_damping_Ns_per_m", b.glide_damping_Ns_per_m, Range{0, 1e4, false});
  read_belt_laws(n, b);
  read_belt_hardware(n, b);
  n.finish();
}

void read_solver(ObjectReader n, Model& m) {
  SolverParams& s = m.solver;
  s.method = n.choice_or("method", "cvode", {"cvode", "rk4"}) == 0 ? SolverParams::Method::kCvode
                                                                     : SolverParams::Method::kRk4;
  s.rtol = n.number_or("rtol", s.rtol, Range{1e-12, 1e-2, false});
  s.atol_position_m = n.number_or("atol_position_m", s.atol_position_m, kPositive);
  s.atol_velocity_mps = n.number_or("atol_velocity_mps", s.atol_velocity_mps, kPositive);
  s.atol_belt = n.number_or("atol_belt", s.atol_belt, kPositive);
  s.step_s = n.number_or("step_s", s.step_s, Range{1e-8, 1e-2, false});
  s.max_step_s = n.number_or("max_step_s", s.max_step_s, Range{1e-7, 0.1, false});
  s.end_time_s = n.number_or("end_time_s", s.end_time_s, Range{1e-4, 10, false});
  s.max_steps = n.integer_or("max_steps", s.max_steps, 10, 100000000);
  s.max_wall_s = n.number_or("max_wall_s", s.max_wall_s, Range{1e-3, 1e6, false});
  s.settle_time_s = n.number_or("settle_time_s", s.settle_time_s, Range{0, 10, false});
  n.finish();
}

void read_output(ObjectReader n, Model& m) {
  m.output.interval_s = n.number_or("interval_s", m.output.interval_s, Range{1e-6, 0.1, false});
  m.output.isomme = n.boolean_or("isomme", m.output.isomme);
  n.finish();
}

// Merge patch (RFC 7386) of `patch` into `target`.
void merge_patch(json& target, const json& patch) {
  if (!patch.is_object()) {
    target = patch;
    return;
  }
  if (!target.is_object()) target = json::object();
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    if (it.value().is_null()) target.erase(it.key());
    else merge_patch(target[it.key()], it.value());
  }
}

// The relative files of a base's /reference_test/channels ({"file": PATH}) made absolute.
void rebase_channel_files(json& doc, const std::filesystem::path& base_dir) {
  const auto ref = doc.find("reference_test");
  if (ref == doc.end() || !ref->is_object() || !ref->contains("channels") ||
      !(*ref)["channels"].is_object())
    return;
  for (auto& [column, value] : (*ref)["channels"].items())
    if (value.is_object() && value.contains("file") && value["file"].is_string() &&
        std::filesystem::path(value["file"].get<std::string>()).is_relative())
      value["file"] = std::filesystem::absolute(base_dir / value["file"].get<std::string>())
                          .lexically_normal()
                          .string();
}

json load_with_extends(const std::filesystem::path& file, int depth) {
  if (depth > 8)
    throw InputError(file.string(), "/extends", "chain longer than 8 files");
  json doc = load_json_file(file);
  if (!doc.is_object())
    throw InputError(file.string(), "/", "expected a JSON object");
  if (doc.contains("extends")) {
    if (!doc["extends"].is_string())
      throw InputError(file.string(), "/extends", "expected a file name string");
    const auto base = file.parent_path() / doc["extends"].get<std::string>();
    json merged = load_with_extends(base, depth + 1);
    // A relative file of the base (pulse, reference test) lies next to the base, not next to the
    // config that extends it (build_model resolves relative paths against the extending config).
    for (const auto& [block, key] : {std::pair{"pulse", "file"}, {"reference_test", "isomme"}})
      if (merged.contains(block) && merged[block].is_object() && merged[block].contains(key) &&
          merged[block][key].is_string()) {
        const std::filesystem::path file = merged[block][key].get<std::string>();
        if (file.is_relative())
          merged[block][key] =
              std::filesystem::absolute(base.parent_path() / file).lexically_normal().string();
      }
    rebase_channel_files(merged, base.parent_path());
    doc.erase("extends");
    merge_patch(merged, doc);
    return merged;
  }
  return doc;
}

}  // namespace

void compose_and_override(json& doc, const std::string& source,
                          const std::filesystem::path& base_dir,
                          const std::vector<std::string>& overrides) {
  // The occupant data set first, so that --set reaches its keys.
  compose_occupant_family(doc, source, base_dir);
  // A key with a default may be set although the file leaves it out; a misspelt key is then
  // rejected by the strict reader as unknown, with its pointer.
  for (const auto& o : overrides) apply_override(doc, o, "--set", /*allow_new_key=*/true);
}

json load_config_document(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides) {
  json doc = load_with_extends(file, 0);
  compose_and_override(doc, file.string(), file.parent_path(), overrides);
  return doc;
}

// Sizes the occupant: isometrically by scale, or to a mass and a stature (docs/model.md).
void size_occupant(Model& m, const OccupantSize& size) {
  if (size.scale != 1.0) {
    scale_occupant(m, OccupantScaling::isometric(size.scale));
    return;
  }
  if (!size.mass_kg && !size.stature_m) return;
  const OccupantScaling s{.mass = size.mass_kg ? *size.mass_kg / occupant_mass_kg(m) : 1.0,
                          .length = size.stature_m ? *size.stature_m / occupant_stature_m(m)
                                                   : 1.0};
  scale_occupant(m, s);
  if (size.mass_kg) m.anthropometry.mass_kg = *size.mass_kg;
  if (size.stature_m) m.anthropometry.stature_m = *size.stature_m;
}

Model build_model(const json& doc, const std::string& source,
                  const std::filesystem::path& base_dir, json* resolved) {
  json work = doc;
  compose_occupant_family(work, source, base_dir);
  Model m;
  OccupantSize size;
  ObjectReader root(work, "", source, &work);
  m.name = root.string("name", m.name);
  root.string("description", "");
  m.gravity_mps2 = root.number_or("gravity_mps2", m.gravity_mps2, kNonNegative);
  read_occupant(root.object("occupant"), m, size);
  read_vehicle(root.object("vehicle"), m);
  read_pulse(root.object("pulse"), m, base_dir);
  read_belt(root.object("belt"), m);
  read_solver(root.object_or_empty("solver"), m);
  read_output(root.object_or_empty("output"), m);
  if (root.has("reference_test"))
    m.reference_test =
        read_reference_test(root.object("reference_test"), base_dir, m.solver.end_time_s);
  ObjectReader sw = root.object_or_empty("physics");
  m.joints_enabled = sw.boolean_or("joints", m.joints_enabled);
  m.contacts_enabled = sw.boolean_or("contacts", m.contacts_enabled);
  sw.finish();
  root.finish();
  if (m.solver.method == SolverParams::Method::kRk4 &&
      m.output.interval_s < m.solver.step_s * (1 - 1e-9))
    throw InputError(source, "/output/interval_s",
                     fmt::format("expected at least /solver/step_s ({})", m.solver.step_s));
  size_occupant(m, size);
  if (m.hpoint_seated && (m.seat.cushion < 0 || m.seat.back < 0))
    throw InputError(source, "/vehicle/seat",
                     "expected a seat (cushion and back) for the seated H-point of "
                     "/occupant/hpoint_m");
  seat_occupant(m);
  if (resolved) *resolved = work;
  return m;
}

Model load_model(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                 json* resolved) {
  const json doc = load_config_document(file, overrides);
  return build_model(doc, file.string(), file.parent_path(), resolved);
}

}  // namespace psos
