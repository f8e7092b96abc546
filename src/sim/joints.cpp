#include "sim/joints.hpp"

#include <algorithm>
#include <cmath>

namespace psos {

namespace {
// Progressive stop for an overshoot d >= 0: torque magnitude, engagement 0..1, stored energy.
struct StopResponse {
  double torque, engagement, energy;
};
StopResponse stop_response(const JointParams& j, double d) {
  const double r = j.stop_ramp_rad, k = j.stop_stiffness_Nm_per_rad;
  if (d <= 0) return {0, 0, 0};
  if (d < r) return {k * d * d / (2 * r), d / r, k * d * d * d / (6 * r)};
  return {k * (d - 0.5 * r), 1.0, k * r * r / 6 + 0.5 * k * (d * d - r * d)};
}
}  // namespace

JointTorque joint_torque(const JointParams& j, double phi, double phi_dot) {
  JointTorque out;
  const double dphi = phi - j.neutral_rad;
  const double spring = -j.stiffness_Nm_per_rad * dphi;
  const double damper = -j.damping_Nms_per_rad * phi_dot;
  const double friction =
      j.friction_Nm > 0 ? -j.friction_Nm * std::tanh(phi_dot / j.friction_velocity_radps) : 0.0;
  double stop = 0, stop_damper = 0, stop_energy = 0;
  if (phi > j.stop_max_rad) {
    const auto s = stop_response(j, phi - j.stop_max_rad);
    stop = -s.torque;
    stop_damper = -j.stop_damping_Nms_per_rad * s.engagement * phi_dot;
    stop_energy = s.energy;
  } else if (phi < j.stop_min_rad) {
    const auto s = stop_response(j, j.stop_min_rad - phi);
    stop = s.torque;
    stop_damper = -j.stop_damping_Nms_per_rad * s.engagement * phi_dot;
    stop_energy = s.energy;
  }
  out.torque_Nm = spring + damper + friction + stop + stop_damper;
  out.dissipation_W = -(damper + friction + stop_damper) * phi_dot;
  out.potential_J = 0.5 * j.stiffness_Nm_per_rad * dphi * dphi + stop_energy;
  return out;
}

}  // namespace psos
