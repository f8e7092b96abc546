// Joint torque law: spring, damper, regularised Coulomb friction and progressive stops.
#pragma once

#include "sim/model.hpp"

namespace psos {

struct JointTorque {
  double torque_Nm = 0;      // acting on the child segment (and -torque on the parent)
  double dissipation_W = 0;  // power lost in damping and friction (>= 0)
  double potential_J = 0;    // elastic energy of spring and stops
};

/// Torque of one joint at relative angle phi and rate phi_dot.
/// Friction is regularised: -T_f tanh(phi'/v_f), v_f = friction_velocity_radps (docs/model.md).
/// Stops: beyond stop_max the stiffness rises linearly from 0 to stop_stiffness over stop_ramp,
/// then stays; stop damping is scaled by the same engagement (0..1). Mirror for stop_min.
JointTorque joint_torque(const JointParams& j, double phi, double phi_dot);

}  // namespace psos
