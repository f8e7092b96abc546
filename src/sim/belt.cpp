#include "sim/belt.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/error.hpp"
#include "sim/belt_geometry.hpp"
#include "sim/element_law.hpp"

namespace psos {

namespace {

// Sign of each node offset in its unknown: body elements shorten with their deflection, the
// buckle element lengthens with its pay-out.
constexpr std::array<double, 4> kOffsetSign = {-1, -1, +1, -1};
// The unknowns that move nodes B2..B5: defl_c1, defl_c2, defl_a2, defl_c3 (in node order).
constexpr std::array<int, 4> kNodeUnknown = {kDeflC1, kDeflC2, kDeflA2, kDeflC3};
// Weights the stick rows like force rows: N per (m/s).
constexpr double kStickScale = 1e5;

using ElementForces = Eigen::Matrix<double, 11, 1>;  // a1..a3, c1..c3, b1..b5
using JacobianMatrix = Eigen::Matrix<double, kBeltUnknowns, kBeltUnknowns>;
using GlideModes = std::array<GlideMode, 4>;

Vec2 unit(const Vec2& v) {
  const double n = v.norm();
  return n > 0 ? Vec2(v / n) : Vec2(0, 0);
}

// The geometry solve's input: nodes at their element ends (c1, c2, a2, c3), b1 and b5 from the
// anchors.
BeltGeometryInput geometry_input(const BeltParams& belt, const std::array<Vec2, 3>& p_VC,
                                 const BeltVector& u, const std::array<Vec2, 4>& side,
                                 const std::array<Vec2, 4>* start, double buckle_pull_in_m) {
  BeltGeometryInput in;
  in.base = {p_VC[0], p_VC[1], belt.a2_m, p_VC[2]};
  in.offset = {belt.c_length_m[0] - u[kDeflC1], belt.c_length_m[1] - u[kDeflC2],
               belt.a2_length_m + u[kDeflA2] - buckle_pull_in_m, belt.c_length_m[2] - u[kDeflC3]};
  in.a1 = belt.a1_m;
  in.a3 = belt.a3_m;
  in.side = side;
  in.start = start;
  return in;
}

// Where a geometry solve starts: the last accepted step's element directions, if any.
const std::array<Vec2, 4>* geometry_start(const BeltHistory& history) {
  return history.has_node_dir ? &history.node_dir : nullptr;
}

// Node geometry and the segment lengths (b1 and b5 less the anchor pay-out).
BeltPositionStage compute_geometry(const BeltParams& belt, const std::array<Vec2, 3>& p_VC,
                                   const BeltVector& u, const std::array<Vec2, 4>& side,
                                   const std::array<Vec2, 4>* start,
                                   BeltGeometrySensitivity* sens, double buckle_pull_in_m = 0) {
  BeltPositionStage g;
  g.nodes = solve_belt_geometry(geometry_input(belt, p_VC, u, side, start, buckle_pull_in_m), sens);
  g.buckle_pull_in_m = buckle_pull_in_m;
  g.length_m = g.nodes.chord;
  for (int end = 0; end < 2; ++end) {
    const int j = end == 0 ? 0 : 4;
    const double chord = g.nodes.chord[j], lateral = belt.lateral_offset_m[end];
    const double length = std::hypot(chord, lateral);
    g.length_m[j] = length;
    g.in_plane[j] = length > 0 ? chord / length : 1.0;
  }
  g.length_m[0] -= u[kDeflA1];
  g.length_m[4] -= u[kDeflA3];
  return g;
}

// Size of the forces in a residual vector, for relative tolerances.
double force_scale(const BeltVector& r) { return r.cwiseAbs().maxCoeff(); }

// Unstretched lengths of b1..b5: webbing gliding past B(k+1) leaves b(k+1) and enters b(k);
// webbing paid out of the retractor enters b1, an anchor pretensioner's pull-in leaves b5.
std::array<double, 5> rest_lengths(const BeltFit& fit, const BeltVector& u,
                                   double anchor_pull_in_m) {
  return {fit.length_m[0] + u[kGlideB12] + u[kPayoutA1],
          fit.length_m[1] - u[kGlideB12] + u[kGlideB23],
          fit.length_m[2] - u[kGlideB23] + u[kGlideB34],
          fit.length_m[3] - u[kGlideB34] + u[kGlideB45],
          fit.length_m[4] - u[kGlideB45] - anchor_pull_in_m};
}

// The fit's outward element directions in the vehicle frame for the current segment angles.
std::array<Vec2, 4> reference_directions(const BeltFit& fit, const std::array<double, 3>& theta_C) {
  return {rotate(theta_C[0], fit.n_ref_local[0]), rotate(theta_C[1], fit.n_ref_local[1]),
          fit.n_ref_local[2], rotate(theta_C[2], fit.n_ref_local[3])};
}

// What one solve knows before its iterations: the elements' strains and elastic forces, the
// affine map from the unknown rates x = u' to the webbing strain rates, and the coefficients of
// the equilibrium and capstan equations.
struct BeltProblem {
  const BeltParams& belt;
  std::array<double, 5> rest_m{}, strain{};
  std::array<double, 3> defl_anchor_m{}, defl_body_m{};
  std::array<double, 5> elastic_webbing_N{};
  std::array<double, 3> elastic_anchor_N{}, elastic_body_N{};
  // strain_rate = strain_rate_offset + strain_rate_map x
  std::array<double, 5> strain_rate_offset{};
  Eigen::Matrix<double, 5, kBeltUnknowns> strain_rate_map =
      Eigen::Matrix<double, 5, kBeltUnknowns>::Zero();
  // Equilibrium rows: residual_i = sum_e equilibrium(i, e) F_e over the 11 element forces.
  Eigen::Matrix<double, 6, 11> equilibrium = Eigen::Matrix<double, 6, 11>::Zero();
  std::array<double, 4> capstan{};  // exp(mu theta) at B2..B5
  SpoolForce spool{};               // the retractor's law (without a retractor: unused)
  double anchor_pull_in_m = 0, anchor_rate_mps = 0;  // anchor pretensioners at A3
};

// Element forces of one x and their derivatives with respect to x.
struct Forces {
  std::array<double, 3> a, c;
  std::array<double, 5> b, strain_rate;
  Eigen::Matrix<double, 11, kBeltUnknowns> d;  // rows: a1..a3, c1..c3, b1..b5
  ElementForces vector() const {
    ElementForces v;
    v << a[0], a[1], a[2], c[0], c[1], c[2], b[0], b[1], b[2], b[3], b[4];
    return v;
  }
};

// Strains with the circulation guard: webbing glided away until less than a tenth of a segment's
// fitted length is left is webbing circulating through near-zero forces, not a belt.
void element_strains(const BeltFit& fit, const BeltPositionStage& pos, const BeltVector& u,
                     BeltProblem& p) {
  p.rest_m = rest_lengths(fit, u, p.anchor_pull_in_m);
  for (int j = 0; j < 5; ++j)
    if (!(p.rest_m[j] > 0.1 * fit.length_m[j]))
      throw SimulationError(fmt::format(
          "belt segment b{} has an unstretched length of {:.3f} m, below a tenth of its fitted "
          "{:.3f} m (webbing circulating across the gliding points)",
          j + 1, p.rest_m[j], fit.length_m[j]));
  for (int j = 0; j < 5; ++j) p.strain[j] = pos.length_m[j] / p.rest_m[j] - 1.0;
  p.defl_anchor_m = {u[kDeflA1], u[kDeflA2], u[kDeflA3]};
  p.defl_body_m = {u[kDeflC1], u[kDeflC2], u[kDeflC3]};
}

// Elastic parts depend on the position state only: evaluated once per solve.
void elastic_forces(const BeltHistory& history, BeltProblem& p) {
  const BeltParams& belt = p.belt;
  for (int j = 0; j < 5; ++j)
    if (p.strain[j] > 0)
      p.elastic_webbing_N[j] = elastic_force(belt.webbing[j], p.strain[j],
                                             std::max(history.strain_max[j], p.strain[j]));
  for (int i = 0; i < 3; ++i) {
    const double da = p.defl_anchor_m[i], dc = p.defl_body_m[i];
    p.elastic_anchor_N[i] =
        elastic_force(belt.anchor[i], da, std::max(history.anchor_max[i], da));
    // Body elements only push: no elastic force in extension.
    p.elastic_body_N[i] =
        dc > 0 ? elastic_force(belt.body[i], dc, std::max(history.body_max[i], dc)) : 0.0;
  }
}

// Webbing strain rates are affine in x: the geometry's sensitivities to the node unknowns and to
// the motion of the torso points, and gliding, which changes the unstretched lengths.
void strain_rate_map(const BeltPositionStage& pos, const std::array<Vec2, 3>& v_VC,
                     BeltProblem& p) {
  const BeltGeometrySensitivity& sens = pos.sens;
  Eigen::Matrix<double, 5, 4> dlength_dnode;
  for (int c = 0; c < 4; ++c) dlength_dnode.col(c) = kOffsetSign[c] * sens.dchord_doffset.col(c);
  for (int j : {0, 4}) dlength_dnode.row(j) *= pos.in_plane[j];
  std::array<double, 5> length_rate{};
  const std::array<Vec2, 4> v_base = {v_VC[0], v_VC[1], Vec2(0, 0), v_VC[2]};
  for (int j = 0; j < 5; ++j) {
    for (int k = 0; k < 4; ++k)
      length_rate[j] += sens.dchord_dbase(j, 2 * k) * v_base[k].x() +
                        sens.dchord_dbase(j, 2 * k + 1) * v_base[k].y();
    length_rate[j] *= pos.in_plane[j];
  }
  for (int j = 0; j < 5; ++j) {
    const double inv = 1.0 / p.rest_m[j];
    const double dstrain_dglide = pos.length_m[j] / (p.rest_m[j] * p.rest_m[j]);
    p.strain_rate_offset[j] = length_rate[j] * inv;
    for (int c = 0; c < 4; ++c) p.strain_rate_map(j, kNodeUnknown[c]) = dlength_dnode(j, c) * inv;
    // Webbing passing B(k+1) enters segment k and leaves segment k+1.
    if (j < 4) p.strain_rate_map(j, kGlideB12 + j) -= dstrain_dglide;
    if (j > 0) p.strain_rate_map(j, kGlideB12 + j - 1) += dstrain_dglide;
    // Pretensioners: a2 shortening moves B4; the anchor's pull-in shortens b5's webbing.
    p.strain_rate_offset[j] -= dlength_dnode(j, 2) * pos.buckle_rate_mps * inv;
    if (j == 4) p.strain_rate_offset[j] += dstrain_dglide * p.anchor_rate_mps;
    if (j == 0) p.strain_rate_map(j, kPayoutA1) -= dstrain_dglide;
  }
  p.strain_rate_map(0, kDeflA1) -= 1.0 / p.rest_m[0];
  p.strain_rate_map(4, kDeflA3) -= 1.0 / p.rest_m[4];
}

// Equilibrium along the elements at B1..B6 (b1 and b5 pull in the plane with their in-plane
// share) and the capstan factors at B2..B5.
void equilibrium_rows(const BeltPositionStage& pos, BeltProblem& p) {
  const BeltGeometry& g = pos.nodes;
  auto& C = p.equilibrium;
  C(0, 0) = 1; C(0, 6) = -1;                                          // a1 = b1
  C(1, 3) = 1; C(1, 6) = -g.cos_alpha[0] * pos.in_plane[0]; C(1, 7) = -g.cos_alpha[1];  // c1
  C(2, 4) = 1; C(2, 7) = -g.cos_alpha[2]; C(2, 8) = -g.cos_alpha[3];  // c2
  C(3, 1) = 1; C(3, 8) = -g.cos_alpha[4]; C(3, 9) = -g.cos_alpha[5];  // a2
  C(4, 5) = 1; C(4, 9) = -g.cos_alpha[6]; C(4, 10) = -g.cos_alpha[7] * pos.in_plane[4];  // c3
  C(5, 2) = 1; C(5, 10) = -1;                                         // a3 = b5
  for (int k = 0; k < 4; ++k) p.capstan[k] = std::exp(p.belt.friction[k] * g.wrap[k]);
}

// One webbing segment's force: a physical part (elastic + viscous) while taut, plus the
// regularising damping, which keeps equations (1) determined (docs/model.md, belt). Webbing
// never pushes: the sum is clipped at zero, so the force is continuous where the physical
// part vanishes; loose webbing in its permanent set carries the regularising force alone.
void webbing_force(const BeltProblem& p, int j, const BeltVector& x, bool with_derivative,
                   Forces& f) {
  const ElementLaw& law = p.belt.webbing[j];
  const double v = p.strain_rate_offset[j] + p.strain_rate_map.row(j).dot(x);
  f.strain_rate[j] = v;
  f.b[j] = 0.0;
  if (p.strain[j] <= 0) return;  // slack: no force at all
  const double phys = p.elastic_webbing_N[j] + rate_force(law, v);
  const bool taut = p.elastic_webbing_N[j] > 0 && phys > 0;
  const double total = (taut ? phys : 0.0) + law.regularization_damping * v;
  if (total > 0) {
    f.b[j] = total;
    if (with_derivative)
      f.d.row(6 + j) = ((taut ? rate_force_slope(law, v) : 0.0) + law.regularization_damping) *
                       p.strain_rate_map.row(j);
  }
}

// Anchor element i and body element i (body elements only push: their physical part is
// clipped at zero, the regularising damping is not).
void anchor_and_body_forces(const BeltProblem& p, int i, const BeltVector& x,
                            bool with_derivative, Forces& f) {
  const ElementLaw& al = p.belt.anchor[i];
  const ElementLaw& bl = p.belt.body[i];
  const double ra = x[kDeflA1 + i], rc = x[kDeflC1 + i];
  f.a[i] = p.elastic_anchor_N[i] + rate_force(al, ra) + al.regularization_damping * ra;
  const double phys = p.elastic_body_N[i] + rate_force(bl, rc);
  f.c[i] = std::max(0.0, phys) + bl.regularization_damping * rc;
  if (with_derivative) {
    f.d(i, kDeflA1 + i) = rate_force_slope(al, ra) + al.regularization_damping;
    f.d(3 + i, kDeflC1 + i) =
        (phys > 0 ? rate_force_slope(bl, rc) : 0.0) + bl.regularization_damping;
  }
}

Forces element_forces(const BeltProblem& p, const BeltVector& x, bool with_derivative) {
  Forces f;
  if (with_derivative) f.d.setZero();
  for (int j = 0; j < 5; ++j) webbing_force(p, j, x, with_derivative, f);
  for (int i = 0; i < 3; ++i) anchor_and_body_forces(p, i, x, with_derivative, f);
  return f;
}

// The retractor's row: F_b1 equals the spool's force (elastic part + damping x pay-out rate);
// without a retractor the pay-out stays zero.
void spool_row(const BeltProblem& p, const Forces& f, const BeltVector& x, BeltVector& r,
               JacobianMatrix* J) {
  const int row = kPayoutA1;
  if (!p.belt.retractor.present) {
    r[row] = kStickScale * x[kPayoutA1];
    if (J) {
      J->row(row).setZero();
      (*J)(row, kPayoutA1) = kStickScale;
    }
    return;
  }
  r[row] = f.b[0] - p.spool.elastic_N - p.spool.damping_Ns_per_m * x[kPayoutA1];
  if (J) {
    J->row(row) = f.d.row(6);
    (*J)(row, kPayoutA1) -= p.spool.damping_Ns_per_m;
  }
}

// Residual of equations (1) for rates x and glide modes, with its Jacobian if asked.
BeltVector residual(const BeltProblem& p, const BeltVector& x, const GlideModes& mode,
                    JacobianMatrix* J) {
  const Forces f = element_forces(p, x, J != nullptr);
  BeltVector r;
  r.head<6>() = p.equilibrium.lazyProduct(f.vector());
  if (J) J->topRows<6>() = p.equilibrium.lazyProduct(f.d);
  const double glide_damping = p.belt.glide_damping_Ns_per_m;
  for (int k = 0; k < 4; ++k) {
    const int row = 6 + k;
    switch (mode[k]) {
      case GlideMode::kStick:
        r[row] = kStickScale * x[kGlideB12 + k];
        if (J) {
          J->row(row).setZero();
          (*J)(row, kGlideB12 + k) = kStickScale;
        }
        break;
      case GlideMode::kSlipForward:  // webbing moves towards b(k): F_b(k) = F_b(k+1) e^(mu theta)
        r[row] = f.b[k] - p.capstan[k] * f.b[k + 1] - glide_damping * x[kGlideB12 + k];
        if (J) {
          J->row(row) = f.d.row(6 + k) - p.capstan[k] * f.d.row(7 + k);
          (*J)(row, kGlideB12 + k) -= glide_damping;
        }
        break;
      case GlideMode::kSlipBackward:
        r[row] = f.b[k + 1] - p.capstan[k] * f.b[k] + glide_damping * x[kGlideB12 + k];
        if (J) {
          J->row(row) = f.d.row(7 + k) - p.capstan[k] * f.d.row(6 + k);
          (*J)(row, kGlideB12 + k) += glide_damping;
        }
        break;
    }
  }
  spool_row(p, f, x, r, J);
  return r;
}

// The Newton step: LU, or the minimum-norm least-squares step where J is (nearly) singular
// (forces clipped at zero make rows insensitive; a step of rates above 1 km/s says so).
BeltVector newton_step(const JacobianMatrix& J, const BeltVector& r) {
  BeltVector step = -J.partialPivLu().solve(r);
  if (!step.allFinite() || step.cwiseAbs().maxCoeff() > 1e3 ||
      (J * step + r).cwiseAbs().maxCoeff() > 1e-9 * (10.0 + force_scale(r))) {
    Eigen::CompleteOrthogonalDecomposition<JacobianMatrix> cod;
    cod.setThreshold(1e-9);
    cod.compute(J);
    step = -cod.solve(r);
  }
  return step;
}

// Damped Newton iteration for one set of glide modes (backtracking line search); returns the
// residual at the final x.
BeltVector solve_modes(const BeltProblem& p, BeltVector& x, const GlideModes& mode) {
  JacobianMatrix J;
  BeltVector r = residual(p, x, mode, &J);
  bool have_J = true;  // J belongs to x; after a step it is formed only if another is needed
  double rn = r.squaredNorm();
  for (int it = 0; it < 40; ++it) {
    if (r.cwiseAbs().maxCoeff() < 1e-9 * (10.0 + force_scale(r))) break;
    if (!have_J) r = residual(p, x, mode, &J);
    have_J = true;
    const BeltVector step = newton_step(J, r);
    double alpha = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      const BeltVector xn = x + alpha * step;
      const BeltVector rnew = residual(p, xn, mode, nullptr);
      if (rnew.squaredNorm() < rn * (1 - 1e-4 * alpha) || rnew.squaredNorm() == 0) {
        x = xn;
        r = rnew;
        have_J = false;
        rn = r.squaredNorm();
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;
  }
  return r;
}

// The mode a gliding point should have at rates x: a stuck point slips once its force ratio
// leaves the capstan range by more than 10 mN (and the pulling side has elastic tension); a
// slipping point sticks when it reverses by more than 1 um/s or loses its pulling tension.
GlideMode next_mode(const BeltProblem& p, const Forces& f, const BeltVector& x, int k,
                    GlideMode mode) {
  const double fin = f.b[k], fout = f.b[k + 1], tol = 1e-2 + 1e-9 * (fin + fout);
  const double v = x[kGlideB12 + k], v_tol = 1e-6;
  // Only webbing with elastic tension draws webbing across a gliding point (no circulation
  // through slack segments or ones in their permanent set).
  const bool pull_in = p.elastic_webbing_N[k] > 0, pull_out = p.elastic_webbing_N[k + 1] > 0;
  if (mode == GlideMode::kStick) {
    if (fin > p.capstan[k] * fout + tol && pull_in) return GlideMode::kSlipForward;
    if (fout > p.capstan[k] * fin + tol && pull_out) return GlideMode::kSlipBackward;
  } else if (mode == GlideMode::kSlipForward && (v < -v_tol || !pull_in)) {
    return GlideMode::kStick;
  } else if (mode == GlideMode::kSlipBackward && (v > v_tol || !pull_out)) {
    return GlideMode::kStick;
  }
  return mode;
}

// Whether the modes agree with the rates x (the residual of the final solve is reported, not
// tested: Newton can stall a few millinewtons short at the kinks of clipped laws).
bool modes_consistent(const BeltProblem& p, const BeltVector& x, const GlideModes& mode,
                      GlideModes* next) {
  const Forces f = element_forces(p, x, false);
  bool ok = true;
  for (int k = 0; k < 4; ++k) {
    const GlideMode m = next_mode(p, f, x, k, mode[k]);
    if (m != mode[k]) ok = false;
    if (next) (*next)[k] = m;
  }
  return ok;
}

struct ActiveSet {
  GlideModes mode{};
  BeltVector x = BeltVector::Zero(), r = BeltVector::Zero();
  bool settled = false;
};

// All 81 combinations of modes, for the rare cycling of the mode iteration: the consistent one
// with the smallest residual.
ActiveSet all_mode_combinations(const BeltProblem& p, const ActiveSet& last) {
  double best = std::numeric_limits<double>::infinity();
  ActiveSet out = last;
  for (int combo = 0; combo < 81; ++combo) {
    GlideModes m;
    for (int k = 0, c = combo; k < 4; ++k, c /= 3) m[k] = static_cast<GlideMode>(c % 3 - 1);
    BeltVector xc = BeltVector::Zero();
    const BeltVector rc = solve_modes(p, xc, m);
    const bool ok = modes_consistent(p, xc, m, nullptr);
    const double score = rc.cwiseAbs().maxCoeff() + (ok ? 0.0 : 1e12);
    if (score < best) {
      best = score;
      out = {m, xc, rc, ok};
    }
  }
  return out;
}

// Active set of the gliding points from the modes of the last accepted step: switch points whose
// force ratio leaves the capstan range to slip, slipping ones that reverse to stick.
ActiveSet solve_active_set(const BeltProblem& p, const GlideModes& start) {
  ActiveSet s;
  s.mode = start;
  for (int pass = 0; pass < 8 && !s.settled; ++pass) {
    s.x.setZero();
    s.r = solve_modes(p, s.x, s.mode);
    GlideModes next;
    s.settled = modes_consistent(p, s.x, s.mode, &next);
    if (!s.settled) s.mode = next;
  }
  return s.settled ? s : all_mode_combinations(p, s);
}

BeltSolution assemble(const BeltProblem& p, const BeltPositionStage& pos, const BeltVector& u,
                      const ActiveSet& s) {
  const BeltGeometry& g = pos.nodes;
  const Forces f = element_forces(p, s.x, false);
  BeltSolution sol;
  sol.u_dot = s.x;
  sol.F_a = f.a;
  sol.F_c = f.c;
  sol.F_b = f.b;
  sol.strain = p.strain;
  sol.strain_rate = f.strain_rate;
  sol.length_m = pos.length_m;
  sol.rest_length_m = p.rest_m;
  sol.wrap_rad = g.wrap;
  sol.mode = s.mode;
  for (int k = 0; k < 4; ++k) sol.p_VB[k + 1] = g.node[k];
  sol.p_VB[0] = p.belt.a1_m + u[kDeflA1] * unit(g.node[0] - p.belt.a1_m);
  sol.p_VB[5] = p.belt.a3_m + u[kDeflA3] * unit(g.node[3] - p.belt.a3_m);
  sol.n_c = {g.n[0], g.n[1], g.n[3]};
  sol.n_node = g.n;
  double res = 0;
  for (int i = 0; i < 6; ++i) res = std::max(res, std::abs(s.r[i]));
  for (int k = 0; k < 4; ++k)
    if (s.mode[k] != GlideMode::kStick) res = std::max(res, std::abs(s.r[6 + k]));
  if (p.belt.retractor.present) res = std::max(res, std::abs(s.r[kPayoutA1]));
  sol.residual_max_N = res;
  sol.spool = p.spool;
  sol.buckle_pull_in_m = pos.buckle_pull_in_m;
  sol.anchor_pull_in_m = p.anchor_pull_in_m;
  sol.buckle_rate_mps = pos.buckle_rate_mps;
  sol.anchor_rate_mps = p.anchor_rate_mps;
  sol.converged = s.settled;
  return sol;
}

}  // namespace

BeltFit fit_belt(const BeltParams& belt, const std::array<Vec2, 3>& p_VC,
                 const std::array<double, 3>& theta_C) {
  // At the fit the body elements point forward, out of the torso, and the buckle element up.
  const std::array<Vec2, 4> side = {Vec2(1, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 0)};
  const BeltPositionStage geo =
      compute_geometry(belt, p_VC, BeltVector::Zero(), side, nullptr, nullptr);
  const BeltGeometry& g = geo.nodes;
  BeltFit fit;
  fit.n_ref_local = {rotate(-theta_C[0], g.n[0]), rotate(-theta_C[1], g.n[1]), g.n[2],
                     rotate(-theta_C[2], g.n[3])};
  double total = 0;
  for (double l : geo.length_m) total += l;
  for (int j = 0; j < 5; ++j) fit.length_m[j] = geo.length_m[j] * (1.0 + belt.slack_m / total);
  return fit;
}

void belt_position(const BeltParams& belt, const BeltFit& fit, const BeltHistory& history,
                   const std::array<Vec2, 3>& p_VC, const std::array<double, 3>& theta_C,
                   const BeltVector& u, BeltPositionStage& stage, double t) {
  double pull_in_m = 0, rate_mps = 0;
  pretensioner_shortening(belt.pretensioners, fit.schedule, PretensionerParams::Kind::kBuckle, t,
                          pull_in_m, rate_mps);
  stage.sens = BeltGeometrySensitivity{};
  const BeltPositionStage computed =
      compute_geometry(belt, p_VC, u, reference_directions(fit, theta_C),
                       geometry_start(history), &stage.sens, pull_in_m);
  stage.nodes = computed.nodes;
  stage.length_m = computed.length_m;
  stage.in_plane = computed.in_plane;
  stage.buckle_pull_in_m = pull_in_m;
  stage.buckle_rate_mps = rate_mps;
}

BeltSolution solve_belt(const BeltParams& belt, const BeltFit& fit, const BeltHistory& history,
                        const BeltPositionStage& position, const std::array<Vec2, 3>& v_VC,
                        const BeltVector& u, double t) {
  BeltProblem p{.belt = belt};
  if (belt.retractor.present)
    p.spool = spool_force(belt.retractor, belt.pretensioners, fit.schedule, history.retractor, t,
                          u[kPayoutA1]);
  pretensioner_shortening(belt.pretensioners, fit.schedule, PretensionerParams::Kind::kAnchor, t,
                          p.anchor_pull_in_m, p.anchor_rate_mps);
  element_strains(fit, position, u, p);
  elastic_forces(history, p);
  strain_rate_map(position, v_VC, p);
  equilibrium_rows(position, p);
  return assemble(p, position, u, solve_active_set(p, history.mode));
}

std::array<double, 5> belt_strains(const BeltParams& belt, const BeltFit& fit,
                                   const BeltHistory& history, const std::array<Vec2, 3>& p_VC,
                                   const std::array<double, 3>& theta_C, const BeltVector& u,
                                   double t) {
  double buckle_m = 0, anchor_m = 0, rate_mps = 0;
  pretensioner_shortening(belt.pretensioners, fit.schedule, PretensionerParams::Kind::kBuckle, t,
                          buckle_m, rate_mps);
  pretensioner_shortening(belt.pretensioners, fit.schedule, PretensionerParams::Kind::kAnchor, t,
                          anchor_m, rate_mps);
  // The same start as the step's solves, so that the history sees the geometry they saw.
  const BeltPositionStage g = compute_geometry(belt, p_VC, u, reference_directions(fit, theta_C),
                                               geometry_start(history), nullptr, buckle_m);
  const std::array<double, 5> rest = rest_lengths(fit, u, anchor_m);
  std::array<double, 5> strain{};
  for (int j = 0; j < 5; ++j) strain[j] = g.length_m[j] / rest[j] - 1.0;
  return strain;
}

void update_belt_history(const std::array<double, 5>& strain, const BeltVector& u,
                         BeltHistory& h) {
  for (int i = 0; i < 3; ++i) {
    h.anchor_max[i] = std::max(h.anchor_max[i], u[kDeflA1 + i]);
    h.body_max[i] = std::max(h.body_max[i], u[kDeflC1 + i]);
  }
  for (int j = 0; j < 5; ++j) h.strain_max[j] = std::max(h.strain_max[j], strain[j]);
}

void remember_belt_solution(const BeltSolution& solution, BeltHistory& history) {
  history.mode = solution.mode;
  history.node_dir = solution.n_node;
  history.has_node_dir = true;
}

}  // namespace psos
