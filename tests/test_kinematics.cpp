// Mass matrix, velocity-product terms and kinematics of the planar occupant tree.
#include <gtest/gtest.h>

#include <random>

#include "sim/dynamics.hpp"
#include "sim/kinematics.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

VecN random_q(std::mt19937& rng, const VecN& q0, double spread) {
  std::uniform_real_distribution<double> d(-spread, spread);
  VecN q = q0;
  for (int i = 0; i < kNumDof; ++i) q[i] += d(rng);
  return q;
}

TEST(Kinematics, CompositeRigidBodyMassMatrixEqualsJacobianSum) {
  const Model model = test::load_config("standard_case.json");
  std::mt19937 rng(7);
  const VecN q0 = initial_coordinates(model);
  for (int sample = 0; sample < 50; ++sample) {
    const VecN q = random_q(rng, q0, 1.5);
    Kinematics kin;
    forward_kinematics(model, q, VecN::Zero(), kin);
    const MatN Mc = mass_matrix_crba(model, kin);
    const MatN Mj = mass_matrix_jacobian(model, kin);
    EXPECT_LE((Mc - Mj).cwiseAbs().maxCoeff(), 1e-12 * Mj.cwiseAbs().maxCoeff()) << sample;
    EXPECT_LE((Mc - Mc.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<MatN> eig(Mc);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "posture " << sample;
  }
}

TEST(Kinematics, KineticEnergyEqualsHalfQdotMassQdot) {
  const Model model = test::load_config("standard_case.json");
  std::mt19937 rng(11);
  const VecN q = random_q(rng, initial_coordinates(model), 1.0);
  const VecN qd = random_q(rng, VecN::Zero(), 3.0);
  Kinematics kin;
  forward_kinematics(model, q, qd, kin);
  const double T = kinetic_energy(model, kin);
  EXPECT_NEAR(0.5 * qd.dot(mass_matrix_crba(model, kin) * qd), T, 1e-12 * T);
}

// C(q, q') = M'(q) q' - dT/dq by finite differences of the Lagrangian (independent derivation).
TEST(Kinematics, VelocityProductTermsMatchLagrangianDerivative) {
  const Model model = test::load_config("standard_case.json");
  std::mt19937 rng(5);
  const VecN q = random_q(rng, initial_coordinates(model), 0.8);
  const VecN qd = random_q(rng, VecN::Zero(), 2.0);
  auto M_at = [&](const VecN& qq) {
    Kinematics k;
    forward_kinematics(model, qq, VecN::Zero(), k);
    return mass_matrix_crba(model, k);
  };
  const double h = 1e-6;
  MatN Mdot = (M_at(q + h * qd) - M_at(q - h * qd)) / (2 * h);
  VecN dTdq;
  for (int i = 0; i < kNumDof; ++i) {
    VecN e = VecN::Zero();
    e[i] = h;
    dTdq[i] = 0.5 * qd.dot((M_at(q + e) - M_at(q - e)) / (2 * h) * qd);
  }
  const VecN C_ref = Mdot * qd - dTdq;
  Kinematics kin;
  forward_kinematics(model, q, qd, kin);
  const VecN C = velocity_product_terms(model, kin);
  EXPECT_LE((C - C_ref).cwiseAbs().maxCoeff(), 1e-6 * (1 + C_ref.cwiseAbs().maxCoeff()));
}

// The fixed-size L D L^T factor solves M x = b as a pivoted LU does, to round-off, in sampled
// postures (independent algorithm: Eigen's PartialPivLU).
TEST(Kinematics, MassFactorSolvesLikePivotedLu) {
  const Model model = test::load_config("standard_case.json");
  std::mt19937 rng(13);
  const VecN q0 = initial_coordinates(model);
  for (int sample = 0; sample < 50; ++sample) {
    Kinematics kin;
    forward_kinematics(model, random_q(rng, q0, 1.5), VecN::Zero(), kin);
    const MatN M = mass_matrix_crba(model, kin);
    const VecN b = random_q(rng, VecN::Zero(), 100.0);
    MassFactor f;
    ASSERT_TRUE(f.compute(M)) << sample;
    const VecN x = f.solve(b);
    const VecN x_lu = M.partialPivLu().solve(b);
    EXPECT_LE((x - x_lu).norm(), 1e-10 * x_lu.norm()) << sample;
    EXPECT_LE((M * x - b).norm(), 1e-12 * M.norm() * x.norm()) << sample;
  }
}

// A matrix that is not positive definite (one negative eigenvalue, or a zero pivot) is refused.
TEST(Kinematics, MassFactorRefusesAMatrixThatIsNotPositiveDefinite) {
  MatN A = MatN::Identity();
  A(3, 3) = -1e-3;
  MassFactor f;
  EXPECT_FALSE(f.compute(A));
  EXPECT_FALSE(f.ok());
  // Symmetric with positive diagonal but indefinite: [[1, 2], [2, 1]] in the top corner.
  MatN B = MatN::Identity();
  B(0, 1) = B(1, 0) = 2.0;
  EXPECT_FALSE(f.compute(B));
  EXPECT_TRUE(f.compute(MatN::Identity() * 2.0));
  EXPECT_EQ(f.solve(VecN::Constant(4.0)), VecN::Constant(2.0));
}

}  // namespace
}  // namespace psos
