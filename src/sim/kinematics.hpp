// Kinematics and mass properties of the planar 8-segment, 10-DOF occupant tree.
// Frames: all vectors are in the vehicle frame V (x forward, z up); p_Vo is the position of a
// segment frame origin (its joint to the parent), angles from +x towards +z.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>

#include "sim/model.hpp"

namespace psos {

using Vec2 = Eigen::Vector2d;
using VecN = Eigen::Matrix<double, kNumDof, 1>;
using MatN = Eigen::Matrix<double, kNumDof, kNumDof>;

/// Planar rotation of a local (u, w) vector by the angle with cosine c and sine s.
inline Vec2 rotate(double c, double s, const Vec2& v) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}
/// Planar rotation of a local (u, w) vector by angle a.
inline Vec2 rotate(double a, const Vec2& v) { return rotate(std::cos(a), std::sin(a), v); }
/// Turns a vector +90 degrees (from +x towards +z).
inline Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }
/// Planar cross product a x b (scalar).
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// DOF index of the joint that moves segment s (s >= 1); the pelvis rotation is DOF 2.
inline constexpr int rotation_dof(int s) { return s == kPelvis ? 2 : s + 2; }

/// Positions and velocities of all segments for one (q, q').
struct Kinematics {
  std::array<double, kNumSegments> theta{};    // absolute angle of each segment
  std::array<double, kNumSegments> omega{};    // absolute angular velocity
  // cos and sin of theta, computed once by forward_kinematics for every rotation by theta.
  std::array<double, kNumSegments> cos_theta{};
  std::array<double, kNumSegments> sin_theta{};
  std::array<Vec2, kNumSegments> p_Vo{};       // frame origin (joint to parent)
  std::array<Vec2, kNumSegments> v_Vo{};
  std::array<Vec2, kNumSegments> p_Vcm{};      // centre of mass
  std::array<Vec2, kNumSegments> v_Vcm{};

  /// Position of a point given in the frame of segment s.
  Vec2 point(int s, const Vec2& p_local) const {
    return p_Vo[s] + rotate(cos_theta[s], sin_theta[s], p_local);
  }
  /// Velocity of the material point of segment s currently at p_V.
  Vec2 velocity(int s, const Vec2& p_V) const { return v_Vo[s] + omega[s] * perp(p_V - p_Vo[s]); }
};

/// Forward kinematics: positions (always), velocities, and cos/sin of the segment angles.
void forward_kinematics(const Model& model, const VecN& q, const VecN& qd, Kinematics& kin);
/// Its two passes: positions, angles and their cos/sin from q; then the velocities from q',
/// which use the positions already in `kin`.
void kinematic_positions(const Model& model, const VecN& q, Kinematics& kin);
void kinematic_velocities(const Model& model, const VecN& qd, Kinematics& kin);

/// Adds J_p^T F to Q for a force F applied at point p_V of segment s.
void add_point_force(const Kinematics& kin, int s, const Vec2& p_V, const Vec2& F, VecN& Q);
/// Adds the generalised force of a pure torque acting on segment s.
void add_torque(int s, double torque, VecN& Q);

/// Factor L D L^T of the mass matrix (unit lower L, diagonal D) at fixed size. Without square
/// roots and with compile-time loop bounds it costs a third of Eigen's LLT on run-time blocks,
/// which took a sixth of a right-hand side.
class MassFactor {
 public:
  /// Factors a symmetric matrix (its lower triangle is read); false unless positive definite.
  bool compute(const MatN& M);
  bool ok() const { return ok_; }
  /// x = M^-1 b for the last factored M.
  VecN solve(const VecN& b) const;

 private:
  double L_[kNumDof][kNumDof] = {};  // row-major, strictly lower part used
  double inv_d_[kNumDof] = {};
  bool ok_ = false;
};

/// Mass matrix by a composite rigid-body pass (planar CRBA).
MatN mass_matrix_crba(const Model& model, const Kinematics& kin);
/// Mass matrix as the Jacobian sum sum_i m_i Jv^T Jv + I_i Jw^T Jw (independent check).
MatN mass_matrix_jacobian(const Model& model, const Kinematics& kin);
/// Velocity-product terms C(q, q') of M q'' + C = Q.
VecN velocity_product_terms(const Model& model, const Kinematics& kin);

/// Kinetic energy 1/2 q'^T M q' computed segment by segment.
double kinetic_energy(const Model& model, const Kinematics& kin);
/// Occupant centre of mass and its velocity; total mass.
struct MassCentre {
  double mass_kg = 0;
  Vec2 p_V{0, 0};
  Vec2 v_V{0, 0};
};
MassCentre mass_centre(const Model& model, const Kinematics& kin);

/// True if segment `a` is `s` or an ancestor of `s`.
bool is_ancestor_or_self(int a, int s);

}  // namespace psos
