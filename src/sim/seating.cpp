#include "sim/seating.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "base/error.hpp"
#include "base/units.hpp"
#include "sim/contact.hpp"
#include "sim/dynamics.hpp"
#include "sim/kinematics.hpp"
#include "sim/occupant.hpp"
#include "sim/simulate.hpp"

namespace psos {

namespace {

// The statures where the track stands full forward, mid-track and rearmost (docs/parameters.md
// section 7: FMVSS 208 S16.2.10.3.2 and S8.1.2, and research practice for the 95th).
constexpr std::array<double, 3> kTrackStature_m = {1.501, 1.753, 1.880};

void move_surface(Model& m, int surface, const Vec2& by) {
  if (surface < 0) return;
  m.surfaces[surface].p1_m += by;
  m.surfaces[surface].p2_m += by;
}

// Unit normal of a vehicle surface towards the occupant's side.
Vec2 surface_normal(const SurfaceParams& s) {
  const Vec2 t = (s.p2_m - s.p1_m).normalized();
  return s.normal_side * perp(t);
}

// For the initial posture with the H-point at the origin: the largest n . (p1 - r_E) + h_E over
// the ellipses of `segments`, i.e. where n . H must lie for the deepest of them to just touch.
double touching_offset(const Model& m, const Kinematics& kin, const SurfaceParams& surface,
                       std::initializer_list<int> segments) {
  const Vec2 n = surface_normal(surface);
  double d = -std::numeric_limits<double>::infinity();
  for (const EllipseParams& e : m.ellipses) {
    if (std::find(segments.begin(), segments.end(), e.segment) == segments.end()) continue;
    const double a = kin.theta[e.segment] + e.angle_rad;
    const Vec2 u(std::cos(a), std::sin(a)), w = perp(u);
    const double h = std::hypot(e.semi_u_m * u.dot(n), e.semi_w_m * w.dot(n));
    d = std::max(d, n.dot(surface.p1_m - kin.point(e.segment, e.center_m)) + h);
  }
  return d;
}

// How far a lab pushes the occupant into the seat back before letting it settle.
constexpr double kBackPreload_m = 0.01;

// The H-point for which the seated ellipses just touch cushion and seat back.
void place_hpoint(Model& m) {
  PSOS_CHECK(m.seat.cushion >= 0 && m.seat.back >= 0, "seated H-point without cushion and back");
  m.hpoint_m.setZero();
  VecN q = initial_coordinates(m);
  Kinematics kin;
  kinematic_positions(m, q, kin);
  const SurfaceParams& cushion = m.surfaces[m.seat.cushion];
  const SurfaceParams& back = m.surfaces[m.seat.back];
  const Vec2 nc = surface_normal(cushion), nb = surface_normal(back);
  const double dc = touching_offset(m, kin, cushion, {kPelvis, kThigh});
  // Pushed into the seat back by kBackPreload_m, as a lab pushes the dummy back against it.
  const double db = touching_offset(m, kin, back, {kPelvis}) - kBackPreload_m;
  Eigen::Matrix2d A;
  A << nc.x(), nc.y(), nb.x(), nb.y();
  const Vec2 h = A.partialPivLu().solve(Vec2(dc, db));
  PSOS_CHECK(h.allFinite(), "seat cushion and back are parallel: no seated H-point");
  m.hpoint_m = h;
}

// Signed clearance of the lower leg's ellipses (shank, foot) above a vehicle line (min over them),
// and their deepest penetration into a bounded surface.
double lowest_clearance(const Model& m, const Kinematics& kin, const SurfaceParams& line) {
  const Vec2 n = surface_normal(line);
  double c = std::numeric_limits<double>::infinity();
  for (const EllipseParams& e : m.ellipses) {
    if (e.segment != kLowerLeg) continue;
    const double a = kin.theta[e.segment] + e.angle_rad;
    const Vec2 u(std::cos(a), std::sin(a)), w = perp(u);
    const double h = std::hypot(e.semi_u_m * u.dot(n), e.semi_w_m * w.dot(n));
    c = std::min(c, n.dot(kin.point(e.segment, e.center_m) - line.p1_m) - h);
  }
  return c;
}
// Deepest penetration of the lower leg's ellipses into a surface raised by `margin` along its
// normal (the seat's foam gives way under the occupant by about that much).
double deepest_leg_penetration(const Model& m, const Kinematics& kin, int surface,
                               double margin) {
  Model raised = m;
  SurfaceParams& s = raised.surfaces[surface];
  const Vec2 lift = margin * surface_normal(s);
  s.p1_m += lift;
  s.p2_m += lift;
  double d = 0;
  ContactPair pair;
  pair.surface = surface;
  for (pair.ellipse = 0; pair.ellipse < static_cast<int>(m.ellipses.size()); ++pair.ellipse)
    if (m.ellipses[pair.ellipse].segment == kLowerLeg)
      d = std::max(d, contact_geometry(raised, pair, kin).depth_m);
  return d;
}

// How far the occupant sinks into the cushion foam when it sits down (about 3 cm for the
// 50th's seated weight on the standard seat foam, docs/model.md, Seating).
constexpr double kFoamGive_m = 0.03;

// Turns the lower leg about the knee by the least angle (up to 60 degrees) that takes the calf
// out of the cushion and the feet out of the floor, as a lab places a dummy's legs; the knee's
// neutral angle turns with it where it is the posture's.
void place_feet(Model& m) {
  const double theta0 = m.segments[kLowerLeg].initial_angle_rad;
  auto fits = [&](double theta) {
    m.segments[kLowerLeg].initial_angle_rad = theta;
    Kinematics kin;
    kinematic_positions(m, initial_coordinates(m), kin);
    return deepest_leg_penetration(m, kin, m.seat.cushion, kFoamGive_m) <= 1e-4 &&
           lowest_clearance(m, kin, m.surfaces[m.seat.floor]) >= -1e-4;
  };
  double theta = theta0;
  for (int k = 0; k <= 240 && !fits(theta); ++k)
    for (double sign : {+1.0, -1.0})
      if (fits(theta0 + sign * k * 0.25 * kRadPerDeg)) {
        theta = theta0 + sign * k * 0.25 * kRadPerDeg;
        break;
      }
  if (!fits(theta)) theta = theta0;  // nothing within reach: as configured
  m.segments[kLowerLeg].initial_angle_rad = theta;
  JointParams& knee = m.joints[kLowerLeg - 1];
  if (knee.neutral_at_posture) {
    knee.neutral_rad += theta - theta0;
    knee.stop_min_rad += theta - theta0;
    knee.stop_max_rad += theta - theta0;
  }
}

// One damped settling phase of the occupant alone.
void settle_phase(const Model& model, double duration_s, double ramp_s, double damping_per_s,
                  StateVector& y, long& steps) {
  Data data;
  data.phase.pulse_active = false;
  data.phase.belt_active = false;
  data.phase.contact_ramp_s = ramp_s;
  data.phase.mass_damping_per_s = damping_per_s;
  data.history = fresh_history(model);
  ode::Stats stats;
  integrate_phase(model, data, 0.0, duration_s, y, 0.0, nullptr, stats);
  steps += stats.steps;
}

}  // namespace

double seat_track_for_stature(double stature_m, double travel_m) {
  const std::array<double, 3> track = {0.5 * travel_m, 0.0, -0.5 * travel_m};
  if (stature_m <= kTrackStature_m[0]) return track[0];
  if (stature_m >= kTrackStature_m[2]) return track[2];
  const int k = stature_m < kTrackStature_m[1] ? 0 : 1;
  const double f = (stature_m - kTrackStature_m[k]) / (kTrackStature_m[k + 1] - kTrackStature_m[k]);
  return track[k] + f * (track[k + 1] - track[k]);
}

double d_ring_adjust_for_stature(double stature_m, double travel_m) {
  if (stature_m <= kTrackStature_m[1]) return 0.0;
  const double f = std::min(1.0, (stature_m - kTrackStature_m[1]) /
                                     (kTrackStature_m[2] - kTrackStature_m[1]));
  return 0.5 * travel_m * f;
}

void seat_occupant(Model& m) {
  const double stature =
      m.anthropometry.stature_m > 0 ? m.anthropometry.stature_m : occupant_stature_m(m);
  if (m.seat.track_by_occupant) m.seat.track_m = seat_track_for_stature(stature, m.seat.travel_m);
  if (m.belt.a1_height_by_occupant)
    m.belt.a1_height_adjust_m = d_ring_adjust_for_stature(stature, m.belt.a1_height_travel_m);
  m.belt.a1_m.y() += m.belt.a1_height_adjust_m;
  for (int s : {m.seat.cushion, m.seat.back, m.seat.head_restraint})
    move_surface(m, s, Vec2(m.seat.track_m, 0));
  if (!m.hpoint_seated) return;
  place_hpoint(m);
  if (m.seat.floor >= 0) place_feet(m);
}

StateVector settle(const Model& model, long* steps) {
  StateVector y = StateVector::Zero();
  y.segment<kNumDof>(kIdxQ) = initial_coordinates(model);
  long n = 0;
  if (model.solver.settle_time_s > 0) {
    Model sm = model;
    sm.solver.method = SolverParams::Method::kCvode;
    sm.solver.max_step_s = 0.01;
    // Sitting down is a first loading: the posture comes to rest on the loading curves, where
    // the crash phase's contact history is reset to (docs/model.md, Seating).
    for (ContactPair& c : sm.contacts) c.law.unloading_stiffness_N_per_m = 0;
    // Time constant 50 ms: the occupant comes to rest quasi-statically, initial overlaps ramped.
    const double T = model.solver.settle_time_s;
    settle_phase(sm, T, 0.5 * T, 20.0, y, n);
    // Then without the added damping, so that the state at the end holds by the model's own
    // forces: regularised friction holds by creeping below its regularisation speed.
    settle_phase(sm, T, 0.0, 0.0, y, n);
  }
  if (steps) *steps = n;
  y.segment<kBeltUnknowns>(kIdxBelt).setZero();
  y.tail<kStateSize - kIdxDissipated>().setZero();  // the bookkeeping integrals
  return y;
}

}  // namespace psos
