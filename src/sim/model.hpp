// The constant model of a PSOS run: occupant, vehicle interior, belt, pulse, solver and output
// settings, all in SI units. Built once from the configuration (sim/config.hpp) and never changed
// by a simulation; per-run data lives in sim/state.hpp.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "base/table.hpp"
#include "base/units.hpp"
#include "criteria/signal_rating.hpp"

namespace psos {

inline constexpr int kNumSegments = 8;
inline constexpr int kNumDof = 10;

/// Segment indices (docs/model.md, Occupant). Segment 0 is the floating base.
enum Segment : int {
  kPelvis = 0,     // lower torso, floating base: x, z, theta
  kAbdomen = 1,    // middle torso, lower spine joint
  kThorax = 2,     // upper torso, upper spine joint
  kHead = 3,       // head with neck, neck joint
  kUpperArm = 4,   // shoulder
  kLowerArm = 5,   // elbow
  kThigh = 6,      // hip
  kLowerLeg = 7,   // knee
};

/// Generalised coordinates: q = [x, z, theta_pelvis, phi_lower_spine, phi_upper_spine, phi_neck,
/// phi_shoulder, phi_elbow, phi_hip, phi_knee]. Joint j (0..6) is DOF 3 + j and moves segment j+1.
inline constexpr std::array<const char*, kNumSegments> kSegmentNames = {
    "pelvis", "abdomen", "thorax", "head", "upper_arm", "lower_arm", "thigh", "lower_leg"};
inline constexpr std::array<const char*, kNumSegments - 1> kJointNames = {
    "lower_spine", "upper_spine", "neck", "shoulder", "elbow", "hip", "knee"};
inline constexpr std::array<int, kNumSegments> kParent = {-1, kPelvis, kAbdomen, kThorax,
                                                          kThorax, kUpperArm, kPelvis, kThigh};

/// A rigid segment. Its frame has the origin at the joint to its parent (the pelvis: the hip joint,
/// the H-point), local axis u from that joint towards the distal end, w = u turned +90 degrees.
struct SegmentParams {
  double mass_kg = 0;
  double inertia_kgm2 = 0;           // about the centre of mass, lateral axis
  Eigen::Vector2d com_m{0, 0};       // centre of mass in the segment frame (u, w)
  Eigen::Vector2d joint_m{0, 0};     // position of this segment's joint in the PARENT frame
  double initial_angle_rad = 0;      // absolute angle of u in the vehicle frame at t = 0
};

/// A viscoelastic joint with Coulomb friction and progressive stops (docs/model.md, Occupant).
/// Torque = -k (phi - phi0) - c phi' - friction(phi') - stop(phi, phi').
struct JointParams {
  double stiffness_Nm_per_rad = 0;
  double damping_Nms_per_rad = 0;
  double friction_Nm = 0;                 // Coulomb level
  double friction_velocity_radps = 0.05;  // regularisation: tanh(phi'/v)
  double neutral_rad = 0;                 // phi0 (relative angle)
  bool neutral_at_posture = false;        // phi0 is the initial posture's (moves with seating)
  double stop_min_rad = -3;               // relative angle where the lower stop starts
  double stop_max_rad = 3;                // relative angle where the upper stop starts
  double stop_stiffness_Nm_per_rad = 0;   // reached after the ramp
  double stop_ramp_rad = 0.1;             // stiffness grows linearly over this angle
  double stop_damping_Nms_per_rad = 0;    // scaled with the stop's engagement
};

/// A contact ellipse fixed to a segment.
struct EllipseParams {
  std::string name;
  int segment = 0;
  Eigen::Vector2d center_m{0, 0};  // in the segment frame
  double angle_rad = 0;            // of its first semi-axis relative to the segment's u axis
  double semi_u_m = 0.05;          // semi-axis along its own u
  double semi_w_m = 0.05;          // semi-axis along its own w
};

/// Force-penetration characteristic of a contact: loading table, linear unloading with a permanent
/// set fraction, damping on the penetration rate and regularised Coulomb friction.
struct ContactLaw {
  Table loading_N;                       // F(depth_m), depth >= 0, F(0) = 0
  double unloading_stiffness_N_per_m =
      0;  // slope of the unloading line; 0: elastic (no hysteresis)
  double damping_Ns_per_m = 0;
  double friction = 0;
  double friction_velocity_mps = 0.01;
};

/// A straight surface: a line segment fixed to the vehicle (frame = -1) or to an occupant segment
/// (frame = segment index, for contacts between limbs). The contact normal points to the side
/// `normal_side` (+1: rot90(p2 - p1), -1 the other side), where the occupant is.
struct SurfaceParams {
  std::string name;
  int frame = -1;
  Eigen::Vector2d p1_m{0, 0}, p2_m{0, 0};
  int normal_side = 1;
};

/// An ellipse-surface pair that may touch, with its force law.
struct ContactPair {
  int ellipse = 0;
  int surface = 0;
  ContactLaw law;
  /// Only the surface's end points push (a cushion's front edge on the calf): an ellipse that
  /// reaches the face from behind the line is not in contact.
  bool edges_only = false;
};

/// Crash pulse a_V(t): vehicle acceleration along +x (a frontal crash decelerates: a_V < 0), and
/// optionally along z. Stored as tables after scaling.
struct Pulse {
  Table ax_mps2;
  Table az_mps2;
  double delta_v_mps = 0;   // velocity change of the scaled pulse (positive number)
  double duration_s = 0;    // end of the non-zero part: a discontinuity time for the integrator
  std::vector<double> breakpoints_s;  // times where a_V has a kink or a jump
};

/// Force law of one belt-system element: F(d, d') = elastic(d, history) + rate(d') with cut-offs by
/// element kind. Tabular elastic part with a loading table and either an unloading table (the
/// scaled-branch hysteresis of the webbing data) or none; or a polynomial sum k_i d^i.
struct ElementLaw {
  enum class Elastic { kTable, kPolynomial };
  Elastic elastic = Elastic::kTable;
  Table loading;                    // F(d) on first loading
  Table unloading;                  // F(d) unloading from the table's last point; empty: elastic
  std::vector<double> poly_k;       // k_1, k_2, ... (F = sum k_i d^i)
  std::vector<double> poly_c;       // c_1, c_2, ... (F += sum c_j |d'|^j sign(d'))
  double regularization_damping = 0;  // eta: always-on viscous part that keeps the belt
                                      // equations solvable (sim/belt.hpp)
};

/// The three-point belt (docs/model.md, Belt).
inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// The torsion bar (or other limiter) in the locked retractor.
struct LoadLimiterParams {
  enum class Kind { kNone, kConstant, kTwoStage, kTable, kSpool };
  Kind kind = Kind::kNone;
  double force_N = 4000;           // constant; the first stage of a two-stage limiter
  double stage2_force_N = 2000;    // two-stage: the level after the switch
  double switch_time_s = kNever;   // two-stage: switch at this time ...
  double switch_payout_m = kNever; // ... or at this pay-out since the lock, whichever first
  Table force_payout;              // table: force against pay-out since the lock
  double torque_Nm = 0;            // spool: the torsion bar's torque
  double spool_radius_m = 0.02;    // spool: effective radius with the webbing of t = 0
  double webbing_thickness_m = 1.5e-3;  // spool: r^2 = r0^2 - t payout / pi
  double stroke_m = kNever;        // limiter pay-out after which it no longer gives way
};

/// Film-spool stiffness when no law is given (docs/restraints.md): 150 kN/m, a calibrated
/// assumption (about 25 mm of film-spool pay-out at 4 kN).
inline constexpr double kDefaultFilmSpoolStiffness_N_per_m = 1.5e5;

/// A retractor at the upper anchor A1: free against its rewind spring until it locks.
struct RetractorParams {
  bool present = false;
  double rewind_force_N = 4.0;          // spring force on the free spool
  double free_damping_Ns_per_m = 2.0;   // the free spool's resistance to its rate
  bool vehicle_sensitive = false;       // locks at vehicle deceleration above a threshold ...
  double vehicle_threshold_g = 0.45;
  double vehicle_delay_s = 0.010;       // ... after this delay
  bool webbing_sensitive = false;       // locks at a pay-out rate above a threshold
  double webbing_rate_mps = 1.5;
  double locking_payout_m = 0.010;      // webbing paid out between the trigger and the lock
  ElementLaw film_spool;                // force against film-spool pay-out after the lock
  double spool_webbing_m = 0.8;         // webbing on the spool at t = 0
  LoadLimiterParams limiter;
};

/// A pretensioner, fired once at a time or by the crash sensor.
struct PretensionerParams {
  enum class Kind { kRetractor, kBuckle, kAnchor };
  Kind kind = Kind::kRetractor;
  double fire_time_s = kNever;     // fired at this time (or by the sensor)
  bool by_sensor = false;          // vehicle deceleration above level for duration, plus delay
  double sensor_level_g = 10, sensor_duration_s = 0.002, sensor_delay_s = 0.002;
  Table force_time_N;              // retractor: force against time since firing, or ...
  Table pull_in_time_m;            // ... pull-in against time since firing, up to force_N
  double force_N = 0;              // retractor, pull-in law: its largest force
  double stroke_m = 0.1;           // retractor: most pull-in; buckle/anchor: the shortening
  double duration_s = 0.008;       // buckle/anchor: the stroke's duration (linear in time)
  double free_speed_mps = 20;      // retractor: pull-in speed at its peak force and no load
};

struct BeltParams {
  bool enabled = true;
  Eigen::Vector2d a1_m{0, 0}, a2_m{0, 0}, a3_m{0, 0};  // anchors in the vehicle frame
  // The upper anchor's height adjuster, added to a1_m's z when the occupant is seated; by
  // occupant: mid travel up to the 50th male's stature, rising to the top for the 95th's.
  double a1_height_adjust_m = 0;
  bool a1_height_by_occupant = true;
  double a1_height_travel_m = 0.12;  // full travel of the adjuster, centred on a1_m
  std::array<Eigen::Vector2d, 3> c_m;                  // C1..C3 in their segment frames
  std::array<int, 3> c_segment = {kThorax, kAbdomen, kPelvis};
  std::array<double, 3> c_length_m = {0.1, 0.08, 0.05};  // unloaded lengths of c1..c3
  double a2_length_m = 0.09;                           // unloaded length of the buckle element a2
  std::array<ElementLaw, 3> anchor;                    // a1..a3, deflection in m
  std::array<ElementLaw, 3> body;                      // c1..c3, compression in m
  std::array<ElementLaw, 5> webbing;                   // b1..b5, strain (-)
  std::array<double, 4> friction = {0.05, 0.05, 0.2, 0.05};  // mu at B2..B5
  double slack_m = 0.0;                                // extra webbing at t = 0
  /// Lateral distance of A1 and A3 from where b1 and b5 meet the body (the side view leaves it
  /// out): the webbing's length is the hypotenuse of it and the side-view chord.
  std::array<double, 2> lateral_offset_m = {0, 0};
  double regularization_time_s = 2e-4;  // time constant of the regularising damping (s)
  /// Viscous resistance of a slipping gliding point (N per m/s): the capstan balance is off by
  /// it, so that a point with no tension on either side does not glide.
  double glide_damping_Ns_per_m = 1.0;
  RetractorParams retractor;                     // at A1 (docs/restraints.md)
  std::vector<PretensionerParams> pretensioners;
};

struct SolverParams {
  enum class Method { kCvode, kRk4 };
  Method method = Method::kCvode;
  double rtol = 1e-6;
  double atol_position_m = 1e-7;
  double atol_velocity_mps = 1e-5;
  double atol_belt = 1e-6;
  double step_s = 1e-5;          // RK4
  double max_step_s = 5e-4;      // CVODE
  double end_time_s = 0.2;
  int max_steps = 20000;
  double max_wall_s = 600;       // wall-clock limit of one integration phase, s
  double settle_time_s = 0.4;    // pre-simulation under gravity for the settled posture; 0: none
};

struct OutputParams {
  double interval_s = 1e-4;
  bool isomme = true;
};

/// Published totals of an occupant data set (docs/parameters.md section 7); zero when unknown.
struct Anthropometry {
  double mass_kg = 0;
  double stature_m = 0;
  double sitting_height_m = 0;
};

/// A named point of the body in a segment frame (belt fit, seating).
struct Landmark {
  std::string name;
  int segment = 0;
  Eigen::Vector2d point_m{0, 0};
};

/// The seat: which surfaces move with its track, and where the track stands.
struct SeatParams {
  int cushion = -1, back = -1, head_restraint = -1;  // surface indices; -1: none
  int floor = -1;               // where the feet are put (-1: legs as configured)
  double travel_m = 0.24;       // full fore-aft travel of the track
  bool track_by_occupant = true;  // 5th female full forward, 50th mid-track, 95th rearmost
  double track_m = 0;           // forward offset from mid-track (set by seat_occupant if by occupant)
};

struct Model {
  std::string name = "psos";
  double gravity_mps2 = kStandardGravity_mps2;
  double occupant_scale = 1.0;
  std::string family;                       // occupant data set, e.g. "hybrid3_50m"; "" inline
  bool occupant_resized = false;            // scaled from its family (scale_occupant)
  Anthropometry anthropometry;
  std::vector<Landmark> landmarks;
  std::array<SegmentParams, kNumSegments> segments;
  std::array<JointParams, kNumSegments - 1> joints;
  bool hpoint_seated = true;                // H-point placed by the seating procedure
  Eigen::Vector2d hpoint_m{0, 0};           // initial position of the pelvis frame origin
  SeatParams seat;
  std::vector<EllipseParams> ellipses;
  std::vector<SurfaceParams> surfaces;
  std::vector<ContactPair> contacts;
  Pulse pulse;
  BeltParams belt;
  SolverParams solver;
  OutputParams output;
  // The measured test the iso18571_* metrics rate the run against; null for none. Shared: the
  // channels are read once and held by every model built from the same test.
  std::shared_ptr<const criteria::ReferenceTest> reference_test;
  // Switches for physics tests.
  bool joints_enabled = true;
  bool contacts_enabled = true;
};

}  // namespace psos
