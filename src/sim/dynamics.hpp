// The right-hand side of the occupant ODE, written as MuJoCo writes its step: position stage,
// velocity stage, force stage, acceleration stage.
#pragma once

#include <vector>

#include "sim/belt.hpp"
#include "sim/contact.hpp"
#include "sim/kinematics.hpp"
#include "sim/model.hpp"

namespace psos {

/// Layout of the ODE state y.
inline constexpr int kIdxQ = 0;                          // q, 10
inline constexpr int kIdxQd = kNumDof;                   // q', 10
inline constexpr int kIdxBelt = 2 * kNumDof;             // belt unknowns u, 10
inline constexpr int kIdxDissipated = kIdxBelt + kBeltUnknowns;  // joint + contact dissipation, J
inline constexpr int kIdxImpulse = kIdxDissipated + 1;   // impulse of belt + vehicle contacts, 2
inline constexpr int kIdxBeltWork = kIdxImpulse + 2;     // work of the body on webbing and anchors, J
inline constexpr int kStateSize = kIdxBeltWork + 1;
using StateVector = Eigen::Matrix<double, kStateSize, 1>;

/// Names of the state components, for integrator failure messages.
const char* state_name(int i);

/// Rate-independent history: largest contact depths and belt deflections. Changed only after an
/// accepted step (update_history), read-only inside the right-hand side.
struct History {
  std::vector<double> contact_depth_max;
  BeltHistory belt;
};

/// A history with nothing loaded yet (every contact at zero depth, belt unstretched).
History fresh_history(const Model& model);

/// Per-run constants that are not part of the Model: the belt fit and which loads are on.
struct RunSetup {
  BeltFit belt_fit;
  bool belt_active = false;
  bool pulse_active = true;
  // Pre-simulation only (settling on the seat): contact forces ramp up from zero over
  // contact_ramp_s, and mass-proportional damping Q -= alpha M q' removes the energy that initial
  // overlaps of a scaled occupant with the interior would otherwise turn into motion.
  double contact_ramp_s = 0;
  double mass_damping_per_s = 0;
};

/// What an evaluation computed from the coordinates q alone (besides the positions in
/// Evaluation::kin): kept so that the next evaluation at bit-identical q, as in the velocity and
/// belt columns of the integrator's difference-quotient Jacobian, skips it. Never changes a
/// result.
struct PositionStage {
  bool valid = false;
  const Model* model = nullptr;
  VecN q = VecN::Zero();
  std::vector<ContactGeometry> contact_geometry;
  MatN M = MatN::Zero();
  MassFactor mass_factor;
};

/// Everything one right-hand-side evaluation computes; kept for outputs.
struct Evaluation {
  double t = 0;
  Kinematics kin;
  Vec2 a_V{0, 0};                      // vehicle acceleration
  VecN qdd = VecN::Zero();
  std::array<Vec2, kNumSegments> a_Vcm_rel{};  // CoM accelerations relative to the vehicle
  std::array<double, kNumSegments - 1> joint_torque{};
  std::vector<ContactResult> contacts;
  BeltSolution belt;
  std::array<Vec2, 3> p_VC{}, F_VC{};  // belt body points and the force on the body there
  Vec2 F_external{0, 0};               // belt + vehicle contacts on the occupant
  double dissipation_W = 0;
  double belt_power_W = 0;             // into webbing and anchors (d/dt of the belt-work state)
  /// Set by an integrator (whose model and run setup stay fixed while it uses this Evaluation):
  /// the next evaluation with it reuses the position stage and the belt geometry where their
  /// inputs are bit for bit unchanged.
  bool reuse_stages = false;
  PositionStage position_stage;
  BeltGeometryCache belt_geometry;
};

/// The torso points C1..C3 of the belt's body elements: positions, velocities and the angles of
/// the segments that carry them.
struct BeltBodyPoints {
  std::array<Vec2, 3> p_VC, v_VC;
  std::array<double, 3> theta_C{};
};
BeltBodyPoints belt_body_points(const Model& model, const Kinematics& kin);

/// Evaluates the model at (t, y): fills `ev` and the state derivative `ydot`.
/// Throws SimulationError if the belt equations cannot be solved.
void evaluate(const Model& model, const RunSetup& setup, const History& history, double t,
              const StateVector& y, Evaluation& ev, StateVector& ydot);

/// Updates the history from an evaluation at the end of an accepted step.
void update_history(const Evaluation& ev, const StateVector& y, History& history);
/// The same from the state alone (positions only, no forces): what an integrator calls after an
/// accepted step when it has no evaluation at the step's end.
void update_history(const Model& model, const RunSetup& setup, const StateVector& y,
                    History& history);

/// Mechanical energy without pulse: kinetic + gravity + joint springs and stops + elastic contact
/// energy on the loading curves (for conservation tests).
double mechanical_energy(const Model& model, const StateVector& y);

/// Initial q from the model's initial posture (absolute angles converted to relative ones).
VecN initial_coordinates(const Model& model);

/// Segment CoM accelerations relative to the vehicle from q, q', q''.
std::array<Vec2, kNumSegments> com_accelerations(const Model& model, const Kinematics& kin,
                                                 const VecN& qdd);

}  // namespace psos
