// The three-point belt of MODEL.md section 4 (the paper's figure 2 and equations (1)).
//
// Formulation (docs/model.md, "Belt"): the ten unknowns of the paper,
//   u = [da1, da2, da3, dc1, dc2, dc3, db12, db23, db34, db45],
// are states of the ODE. Every element law has a rate part (a physical viscous term, or for
// rate-independent laws a small regularising damping eta), so equations (1) can be solved for
// u' at every right-hand-side evaluation: six equilibrium equations along the elements and, at each
// gliding point, either stick (db' = 0, force ratio inside the capstan range) or slip with
// F_out = F_in exp(mu theta) in the gliding direction. The active set of stick/slip is found by a
// deterministic mode iteration; each mode's equations are solved by a damped Newton iteration.
#pragma once

#include <array>

#include "sim/belt_geometry.hpp"
#include "sim/kinematics.hpp"
#include "sim/model.hpp"

namespace psos {

inline constexpr int kBeltUnknowns = 10;
using BeltVector = Eigen::Matrix<double, kBeltUnknowns, 1>;

/// Indices into u.
enum BeltIndex : int { kDa1 = 0, kDa2, kDa3, kDc1, kDc2, kDc3, kG12, kG23, kG34, kG45 };

enum class GlideMode : int { kStick = 0, kSlipForward = 1, kSlipBackward = -1 };

/// Largest deflections reached: a1..a3, c1..c3 (m) and webbing strains b1..b5; updated only at
/// accepted steps so that a rejected step cannot corrupt it.
struct BeltHistory {
  std::array<double, 3> anchor_max{};
  std::array<double, 3> body_max{};
  std::array<double, 5> strain_max{};
  /// Stick or slip at B2..B5 at the last accepted step: where the next step's mode iteration
  /// starts. Only a starting guess: the modes are decided by equations (1) and the consistency
  /// rules, and only where two modes are both consistent (inside the dead zones) does the
  /// previous one persist.
  std::array<GlideMode, 4> mode{};
  /// Element directions at B2..B5 at the last accepted step, where the next step's geometry
  /// solve starts (it converges to 1e-13 rad from there); none before the first.
  std::array<Vec2, 4> node_dir{};
  bool has_node_dir = false;
};

/// Unstretched lengths of b1..b5 at zero gliding, fixed when the belt is fitted at t = 0.
struct BeltFit {
  std::array<double, 5> length_m{};
  /// Outward element directions at the fit (c1, c2, a2, c3): in the segment frame of C1, C2, C3,
  /// in the vehicle frame for the buckle. They tell the body side of each node (lift-off).
  std::array<Vec2, 4> n_ref_local;
};

/// Everything the belt computes at one instant.
struct BeltSolution {
  BeltVector u_dot = BeltVector::Zero();
  std::array<double, 3> F_a{}, F_c{};       // N
  std::array<double, 5> F_b{}, strain{}, strain_rate{}, length_m{}, rest_length_m{};
  std::array<Vec2, 6> p_VB{};               // nodes B1..B6
  std::array<Vec2, 3> n_c{};                // unit direction of c1..c3, from C_i to its node
  std::array<Vec2, 4> n_node{};             // element directions at B2..B5 (c1, c2, a2, c3)
  std::array<double, 4> wrap_rad{};         // wrap angle at B2..B5
  std::array<GlideMode, 4> mode{};
  double residual_max_N = 0;                // largest residual of equations (1)
  bool converged = true;
};

/// Fits the belt at t = 0: unstretched lengths equal the geometric lengths at u = 0, plus the
/// configured slack distributed in proportion to the segment lengths.
/// `theta_C` are the angles of the segments that carry C1..C3.
BeltFit fit_belt(const BeltParams& belt, const std::array<Vec2, 3>& p_VC,
                 const std::array<double, 3>& theta_C);

/// The position stage of the last belt solve (node geometry and its sensitivities) with what it
/// was computed from. A solve whose inputs to the geometry are bit for bit the same reuses it
/// instead of solving the geometry again: the integrator's difference-quotient Jacobian columns
/// of q' and of the gliding distances. Reuse never changes a result.
struct BeltGeometryCache {
  bool valid = false;
  // What the geometry depends on.
  const BeltParams* belt = nullptr;
  const BeltFit* fit = nullptr;
  std::array<Vec2, 3> p_VC{};
  std::array<double, 3> theta_C{};
  std::array<double, 6> u_geometry{};  // da1, da2, da3, dc1, dc2, dc3
  bool has_start = false;
  std::array<Vec2, 4> start{};
  // What it gave.
  BeltGeometry nodes;
  std::array<double, 5> len{};
  BeltGeometrySensitivity sens;
};

/// Solves equations (1) for u' given the torso points C1..C3 (positions and velocities), the
/// belt state u and the history. With a cache, the geometry of the last solve is reused when its
/// inputs are unchanged, and the cache holds this solve's geometry afterwards.
BeltSolution solve_belt(const BeltParams& belt, const BeltFit& fit, const BeltHistory& history,
                        const std::array<Vec2, 3>& p_VC, const std::array<Vec2, 3>& v_VC,
                        const std::array<double, 3>& theta_C, const BeltVector& u,
                        BeltGeometryCache* cache = nullptr);

/// Strains of b1..b5 for the state u (geometry only, no solve).
std::array<double, 5> belt_strains(const BeltParams& belt, const BeltFit& fit,
                                   const BeltHistory& history, const std::array<Vec2, 3>& p_VC,
                                   const std::array<double, 3>& theta_C, const BeltVector& u);

/// Updates the history after an accepted step from the webbing strains and the state u.
void update_belt_history(const std::array<double, 5>& strain, const BeltVector& u,
                         BeltHistory& history);

/// Keeps what the next step's belt solves start from: the glide modes and element directions of
/// a solution at (or, for CVODE, the corrector's last iterate of) an accepted step.
void remember_belt_solution(const BeltSolution& solution, BeltHistory& history);

}  // namespace psos
