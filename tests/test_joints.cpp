// Joint torque law (src/sim/joints.hpp): spring, damper, regularised Coulomb friction and
// progressive stops.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/joints.hpp"

namespace psos {
namespace {

// A lumbar-like joint with every term on, neutral angle off zero and asymmetric stops.
JointParams full_joint() {
  JointParams j;
  j.stiffness_Nm_per_rad = 450;
  j.damping_Nms_per_rad = 7;
  j.friction_Nm = 10;
  j.friction_velocity_radps = 0.05;
  j.neutral_rad = 0.1;
  j.stop_min_rad = 0.1 - 0.5;
  j.stop_max_rad = 0.1 + 0.3;
  j.stop_stiffness_Nm_per_rad = 3000;
  j.stop_ramp_rad = 0.14;
  j.stop_damping_Nms_per_rad = 20;
  return j;
}

// Angles where the stop law changes form: stop start and end of the ramp, both sides.
std::vector<double> kinks(const JointParams& j) {
  return {j.stop_max_rad, j.stop_max_rad + j.stop_ramp_rad, j.stop_min_rad,
          j.stop_min_rad - j.stop_ramp_rad};
}

TEST(Joints, StopTorqueIsContinuousAtStopAngleAndAtEndOfRamp) {
  const JointParams j = full_joint();
  const double eps = 1e-9;
  for (const double rate : {0.0, 0.7, -1.3}) {
    // Largest slope dT/dphi near a kink: spring + full stop stiffness + stop damping times the
    // rate of engagement (1/ramp).
    const double slope = j.stiffness_Nm_per_rad + j.stop_stiffness_Nm_per_rad +
                         j.stop_damping_Nms_per_rad * std::abs(rate) / j.stop_ramp_rad;
    for (const double phi : kinks(j)) {
      const double below = joint_torque(j, phi - eps, rate).torque_Nm;
      const double above = joint_torque(j, phi + eps, rate).torque_Nm;
      // A continuous torque changes by at most slope * 2 eps (plus rounding of ~1e-13 Nm); a
      // jump of the stop law would be of the order of the stop torque, 10..1000 Nm.
      EXPECT_LE(std::abs(above - below), slope * 2 * eps + 1e-12)
          << "phi " << phi << " rate " << rate;
    }
  }
}

// The stop stiffness rises linearly over the ramp and then stays: tangent stiffness of the stop
// (total minus spring) is half of stop_stiffness in the middle of the ramp, all of it beyond.
TEST(Joints, StopStiffnessRisesLinearlyOverRampThenStays) {
  JointParams j = full_joint();
  j.damping_Nms_per_rad = 0;
  j.friction_Nm = 0;
  const double h = 1e-6;
  auto tangent = [&](double phi) {
    return -(joint_torque(j, phi + h, 0).torque_Nm - joint_torque(j, phi - h, 0).torque_Nm) /
           (2 * h);
  };
  const double k = j.stiffness_Nm_per_rad, ks = j.stop_stiffness_Nm_per_rad, r = j.stop_ramp_rad;
  // Central differences of a piecewise quadratic torque are exact up to rounding (1e-6 Nm/rad).
  EXPECT_NEAR(tangent(j.neutral_rad), k, 1e-3);
  EXPECT_NEAR(tangent(j.stop_max_rad + 0.5 * r), k + 0.5 * ks, 1e-3);
  EXPECT_NEAR(tangent(j.stop_max_rad + 2 * r), k + ks, 1e-3);
  EXPECT_NEAR(tangent(j.stop_min_rad - 0.25 * r), k + 0.25 * ks, 1e-3);
  EXPECT_NEAR(tangent(j.stop_min_rad - 3 * r), k + ks, 1e-3);
  // Stops push back towards the neutral range.
  EXPECT_LT(joint_torque(j, j.stop_max_rad + r, 0).torque_Nm,
            -k * (j.stop_max_rad + r - j.neutral_rad));
  EXPECT_GT(joint_torque(j, j.stop_min_rad - r, 0).torque_Nm,
            -k * (j.stop_min_rad - r - j.neutral_rad));
}

TEST(Joints, FrictionTorqueOpposesRate) {
  JointParams j;
  j.stiffness_Nm_per_rad = 0;
  j.friction_Nm = 15;
  j.friction_velocity_radps = 0.05;
  EXPECT_EQ(joint_torque(j, 0.2, 0.0).torque_Nm, 0.0);
  for (const double rate : {1e-4, 0.01, 0.05, 0.3, 2.0, 20.0}) {
    for (const double sign : {1.0, -1.0}) {
      const JointTorque t = joint_torque(j, 0.2, sign * rate);
      EXPECT_LT(t.torque_Nm * sign, 0.0) << "rate " << sign * rate;
      EXPECT_LE(std::abs(t.torque_Nm), j.friction_Nm);
      EXPECT_GE(t.dissipation_W, 0.0);
    }
  }
  // Well above the regularisation velocity the full Coulomb level acts (tanh(40) = 1 - 4e-35).
  EXPECT_NEAR(joint_torque(j, 0.2, 2.0).torque_Nm, -j.friction_Nm, 1e-12);
  // The full joint: damping, friction and stop damping together still oppose the rate.
  const JointParams f = full_joint();
  for (const double phi : {0.0, f.stop_max_rad + 0.05, f.stop_min_rad - 0.2})
    for (const double rate : {-3.0, -0.02, 0.02, 3.0}) {
      const double dissipative =
          joint_torque(f, phi, rate).torque_Nm - joint_torque(f, phi, 0.0).torque_Nm;
      EXPECT_LT(dissipative * rate, 0.0) << "phi " << phi << " rate " << rate;
    }
}

// The potential energy of spring and stops is the integral of the elastic torque: dV/dphi = -T.
TEST(Joints, PotentialEnergyDerivativeIsMinusElasticTorque) {
  const JointParams j = full_joint();
  const double h = 1e-5;
  for (double phi = j.stop_min_rad - 0.4; phi <= j.stop_max_rad + 0.4; phi += 0.0137) {
    const double dV = (joint_torque(j, phi + h, 0).potential_J -
                       joint_torque(j, phi - h, 0).potential_J) /
                      (2 * h);
    // V is piecewise cubic and C2: the central difference errs by h^2/6 V''' <= h^2/6 ks/ramp
    // (4e-7 Nm); rounding of V (up to ~500 J) adds 1e-16 * 500 / h = 5e-9 Nm.
    EXPECT_NEAR(dV, -joint_torque(j, phi, 0).torque_Nm, 1e-6) << "phi " << phi;
  }
  EXPECT_EQ(joint_torque(j, j.neutral_rad, 0).potential_J, 0.0);
}

// The reported dissipation is the power of the non-conservative part of the torque.
TEST(Joints, DissipationIsPowerOfDampingFrictionAndStopDamping) {
  const JointParams j = full_joint();
  for (const double phi : {0.0, j.stop_max_rad + 0.03, j.stop_max_rad + 0.5, j.stop_min_rad - 0.1})
    for (const double rate : {-2.0, -0.01, 0.04, 1.5}) {
      const JointTorque t = joint_torque(j, phi, rate);
      const double nonconservative = t.torque_Nm - joint_torque(j, phi, 0.0).torque_Nm;
      EXPECT_NEAR(t.dissipation_W, -nonconservative * rate, 1e-12 * (1 + std::abs(t.torque_Nm)));
      EXPECT_GT(t.dissipation_W, 0.0);
    }
}

}  // namespace
}  // namespace psos
