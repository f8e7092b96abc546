#include "sim/belt.hpp"

#include <algorithm>
#include <cmath>

#include "sim/element_law.hpp"

namespace psos {

namespace {

// Belt geometry for given torso points and unknowns: the nodes B2..B5 sit at the end of their
// element (c1, c2, a2, c3), whose direction bisects the belt at the node (the paper's angles
// beta2..beta5); b1 and b5 run straight from their anchors.
struct Geometry {
  std::array<Vec2, 4> node;     // B2..B5
  std::array<Vec2, 4> n;        // element directions, from base point to node
  std::array<double, 5> len{};  // geometric lengths of b1..b5 (b1, b5 less the anchor pay-out)
  std::array<double, 8> cos_alpha{};
  std::array<double, 4> wrap{};
};

// Sign of the element direction relative to the sum of the belt unit vectors at the node:
// body elements push the node outward (against the belt's pull), the buckle element pulls.
constexpr std::array<double, 4> kSide = {-1, -1, +1, -1};

Vec2 unit(const Vec2& v) {
  const double n = v.norm();
  return n > 0 ? Vec2(v / n) : Vec2(0, 0);
}

Geometry compute_geometry(const BeltParams& belt, const std::array<Vec2, 3>& p_VC,
                          const BeltVector& u) {
  const std::array<Vec2, 4> base = {p_VC[0], p_VC[1], belt.a2_m, p_VC[2]};
  const std::array<double, 4> offset = {belt.c_length_m[0] - u[kDc1],
                                        belt.c_length_m[1] - u[kDc2], belt.a2_length_m + u[kDa2],
                                        belt.c_length_m[2] - u[kDc3]};
  Geometry g;
  auto neighbours = [&](int k, const std::array<Vec2, 4>& nodes) -> std::pair<Vec2, Vec2> {
    const Vec2 prev = k == 0 ? belt.a1_m : nodes[k - 1];
    const Vec2 next = k == 3 ? belt.a3_m : nodes[k + 1];
    return {prev, next};
  };
  auto direction = [&](int k, const Vec2& at, const Vec2& prev, const Vec2& next,
                       const Vec2& old) -> Vec2 {
    const Vec2 sum = unit(prev - at) + unit(next - at);
    if (sum.norm() > 1e-9) return kSide[k] * unit(sum);
    // Straight belt through the node: the element stands perpendicular to it.
    Vec2 p = perp(unit(next - prev));
    return p.dot(old) >= 0 ? p : Vec2(-p);
  };
  // Start: directions from the base points themselves, then Gauss-Seidel sweeps to the fixed
  // point where each direction bisects the belt at its own node.
  for (int k = 0; k < 4; ++k) {
    auto [prev, next] = neighbours(k, base);
    g.n[k] = direction(k, base[k], prev, next, Vec2(kSide[k] < 0 ? 1 : 0, kSide[k] < 0 ? 0 : 1));
    g.node[k] = base[k] + offset[k] * g.n[k];
  }
  for (int it = 0; it < 200; ++it) {
    double change = 0;
    for (int k = 0; k < 4; ++k) {
      auto [prev, next] = neighbours(k, g.node);
      g.n[k] = direction(k, g.node[k], prev, next, g.n[k]);
      const Vec2 node = base[k] + offset[k] * g.n[k];
      change = std::max(change, (node - g.node[k]).norm());
      g.node[k] = node;
    }
    if (change < 1e-14) break;
  }
  // Lengths, angles between belt and element, wrap angles.
  g.len[0] = (g.node[0] - belt.a1_m).norm() - u[kDa1];
  g.len[1] = (g.node[1] - g.node[0]).norm();
  g.len[2] = (g.node[2] - g.node[1]).norm();
  g.len[3] = (g.node[3] - g.node[2]).norm();
  g.len[4] = (belt.a3_m - g.node[3]).norm() - u[kDa3];
  for (int k = 0; k < 4; ++k) {
    auto [prev, next] = neighbours(k, g.node);
    const Vec2 e_prev = unit(prev - g.node[k]), e_next = unit(next - g.node[k]);
    g.cos_alpha[2 * k] = (kSide[k] < 0 ? -1.0 : 1.0) * e_prev.dot(g.n[k]);
    g.cos_alpha[2 * k + 1] = (kSide[k] < 0 ? -1.0 : 1.0) * e_next.dot(g.n[k]);
    g.wrap[k] = std::acos(std::clamp(-e_prev.dot(e_next), -1.0, 1.0));
  }
  return g;
}

// Indices of the node unknowns that move nodes: dc1, dc2, da2, dc3 (in node order).
constexpr std::array<int, 4> kNodeUnknown = {kDc1, kDc2, kDa2, kDc3};

}  // namespace

BeltFit fit_belt(const BeltParams& belt, const std::array<Vec2, 3>& p_VC) {
  const Geometry g = compute_geometry(belt, p_VC, BeltVector::Zero());
  BeltFit fit;
  double total = 0;
  for (double l : g.len) total += l;
  for (int j = 0; j < 5; ++j) fit.length_m[j] = g.len[j] * (1.0 + belt.slack_m / total);
  return fit;
}

BeltSolution solve_belt(const BeltParams& belt, const BeltFit& fit, const BeltHistory& history,
                        const std::array<Vec2, 3>& p_VC, const std::array<Vec2, 3>& v_VC,
                        const BeltVector& u) {
  BeltSolution sol;
  // Position stage: geometry, and its sensitivities to the node unknowns and to the motion of
  // the torso points (central differences of the exact geometry).
  const Geometry g = compute_geometry(belt, p_VC, u);
  Eigen::Matrix<double, 5, 4> dlen_du;
  const double h_u = 1e-7;
  for (int c = 0; c < 4; ++c) {
    BeltVector up = u, um = u;
    up[kNodeUnknown[c]] += h_u;
    um[kNodeUnknown[c]] -= h_u;
    const Geometry gp = compute_geometry(belt, p_VC, up), gm = compute_geometry(belt, p_VC, um);
    for (int j = 0; j < 5; ++j) dlen_du(j, c) = (gp.len[j] - gm.len[j]) / (2 * h_u);
  }
  std::array<double, 5> len_rate0{};
  {
    const double h_t = 1e-6;
    std::array<Vec2, 3> cp, cm;
    for (int i = 0; i < 3; ++i) {
      cp[i] = p_VC[i] + h_t * v_VC[i];
      cm[i] = p_VC[i] - h_t * v_VC[i];
    }
    const Geometry gp = compute_geometry(belt, cp, u), gm = compute_geometry(belt, cm, u);
    for (int j = 0; j < 5; ++j) len_rate0[j] = (gp.len[j] - gm.len[j]) / (2 * h_t);
  }
  const std::array<double, 5> rest = {fit.length_m[0] + u[kG12],
                                      fit.length_m[1] - u[kG12] + u[kG23],
                                      fit.length_m[2] - u[kG23] + u[kG34],
                                      fit.length_m[3] - u[kG34] + u[kG45],
                                      fit.length_m[4] - u[kG45]};
  std::array<double, 5> strain{};
  for (int j = 0; j < 5; ++j) strain[j] = g.len[j] / rest[j] - 1.0;
  const std::array<double, 3> da = {u[kDa1], u[kDa2], u[kDa3]};
  const std::array<double, 3> dc = {u[kDc1], u[kDc2], u[kDc3]};

  // Velocity and force stage as a function of the unknown rates x = u'.
  struct Forces {
    std::array<double, 3> a, c;
    std::array<double, 5> b, strain_rate;
  };
  auto forces = [&](const BeltVector& x) {
    Forces f;
    std::array<double, 5> len_rate{};
    for (int j = 0; j < 5; ++j) {
      len_rate[j] = len_rate0[j];
      for (int c = 0; c < 4; ++c) len_rate[j] += dlen_du(j, c) * x[kNodeUnknown[c]];
    }
    len_rate[0] -= x[kDa1];
    len_rate[4] -= x[kDa3];
    const std::array<double, 5> rest_rate = {x[kG12], -x[kG12] + x[kG23], -x[kG23] + x[kG34],
                                             -x[kG34] + x[kG45], -x[kG45]};
    for (int j = 0; j < 5; ++j) {
      f.strain_rate[j] = len_rate[j] / rest[j] - g.len[j] * rest_rate[j] / (rest[j] * rest[j]);
      // Webbing carries tension only; a slack segment carries nothing.
      if (strain[j] > 0) {
        const ElementLaw& law = belt.webbing[j];
        f.b[j] = std::max(0.0, elastic_force(law, strain[j], std::max(history.strain_max[j],
                                                                       strain[j])) +
                                   rate_force(law, f.strain_rate[j]));
      } else {
        f.b[j] = 0.0;
      }
    }
    const std::array<double, 3> da_rate = {x[kDa1], x[kDa2], x[kDa3]};
    const std::array<double, 3> dc_rate = {x[kDc1], x[kDc2], x[kDc3]};
    for (int i = 0; i < 3; ++i) {
      const ElementLaw& al = belt.anchor[i];
      f.a[i] = elastic_force(al, da[i], std::max(history.anchor_max[i], da[i])) +
               rate_force(al, da_rate[i]);
      // Body elements only push: no elastic force in extension, total clipped at zero.
      const ElementLaw& bl = belt.body[i];
      const double el = dc[i] > 0 ? elastic_force(bl, dc[i], std::max(history.body_max[i], dc[i]))
                                  : 0.0;
      f.c[i] = std::max(0.0, el + rate_force(bl, dc_rate[i]));
    }
    return f;
  };
  auto equilibrium = [&](const Forces& f) {
    return std::array<double, 6>{
        f.a[0] - f.b[0],
        f.c[0] - (f.b[0] * g.cos_alpha[0] + f.b[1] * g.cos_alpha[1]),
        f.c[1] - (f.b[1] * g.cos_alpha[2] + f.b[2] * g.cos_alpha[3]),
        f.a[1] - (f.b[2] * g.cos_alpha[4] + f.b[3] * g.cos_alpha[5]),
        f.c[2] - (f.b[3] * g.cos_alpha[6] + f.b[4] * g.cos_alpha[7]),
        f.a[2] - f.b[4]};
  };
  std::array<double, 4> capstan{};
  for (int k = 0; k < 4; ++k) capstan[k] = std::exp(belt.friction[k] * g.wrap[k]);
  const double stick_scale = 1e5;  // N per (m/s): weights the stick rows like force rows
  auto residual = [&](const BeltVector& x, const std::array<GlideMode, 4>& mode) {
    const Forces f = forces(x);
    const auto eq = equilibrium(f);
    BeltVector r;
    for (int i = 0; i < 6; ++i) r[i] = eq[i];
    for (int k = 0; k < 4; ++k) {
      switch (mode[k]) {
        case GlideMode::kStick: r[6 + k] = stick_scale * x[kG12 + k]; break;
        case GlideMode::kSlipForward: r[6 + k] = f.b[k] - capstan[k] * f.b[k + 1]; break;
        case GlideMode::kSlipBackward: r[6 + k] = f.b[k + 1] - capstan[k] * f.b[k]; break;
      }
    }
    return r;
  };

  // Damped Newton on x for one stick/slip mode; returns the final residual norm.
  auto newton = [&](BeltVector& x, const std::array<GlideMode, 4>& mode) {
    BeltVector r = residual(x, mode);
    double rn = r.squaredNorm();
    for (int it = 0; it < 40; ++it) {
      const double scale = 10.0 + r.cwiseAbs().maxCoeff();
      if (r.cwiseAbs().maxCoeff() < 1e-9 * scale) break;
      Eigen::Matrix<double, kBeltUnknowns, kBeltUnknowns> J;
      for (int c = 0; c < kBeltUnknowns; ++c) {
        const double h = 1e-6 * (1.0 + std::abs(x[c]));
        BeltVector xp = x;
        xp[c] += h;
        J.col(c) = (residual(xp, mode) - r) / h;
      }
      const BeltVector step = -J.completeOrthogonalDecomposition().solve(r);
      double alpha = 1.0;
      bool accepted = false;
      for (int ls = 0; ls < 30; ++ls) {
        const BeltVector xn = x + alpha * step;
        const BeltVector rnew = residual(xn, mode);
        if (rnew.squaredNorm() < rn * (1 - 1e-4 * alpha) || rnew.squaredNorm() == 0) {
          x = xn;
          r = rnew;
          rn = r.squaredNorm();
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) break;
    }
    return r;
  };

  // Active set of the gliding points: start from stick everywhere, switch points whose force
  // ratio leaves the capstan range to slip, and slipping points whose rate reverses to stick.
  std::array<GlideMode, 4> mode{};
  mode.fill(GlideMode::kStick);
  BeltVector x = BeltVector::Zero(), r;
  bool settled = false;
  for (int pass = 0; pass < 12 && !settled; ++pass) {
    x.setZero();
    r = newton(x, mode);
    const Forces f = forces(x);
    settled = true;
    for (int k = 0; k < 4; ++k) {
      const double fin = f.b[k], fout = f.b[k + 1], tol = 1e-9 * (1 + fin + fout);
      GlideMode next = mode[k];
      if (mode[k] == GlideMode::kStick) {
        if (fin > capstan[k] * fout + tol) next = GlideMode::kSlipForward;
        else if (fout > capstan[k] * fin + tol) next = GlideMode::kSlipBackward;
      } else if (mode[k] == GlideMode::kSlipForward && x[kG12 + k] < 0) {
        next = GlideMode::kStick;
      } else if (mode[k] == GlideMode::kSlipBackward && x[kG12 + k] > 0) {
        next = GlideMode::kStick;
      }
      if (next != mode[k]) settled = false;
      mode[k] = next;
    }
  }

  // Outputs.
  const Forces f = forces(x);
  sol.u_dot = x;
  sol.F_a = f.a;
  sol.F_c = f.c;
  sol.F_b = f.b;
  sol.strain = strain;
  sol.strain_rate = f.strain_rate;
  sol.length_m = g.len;
  sol.rest_length_m = rest;
  sol.wrap_rad = g.wrap;
  sol.mode = mode;
  for (int k = 0; k < 4; ++k) sol.p_VB[k + 1] = g.node[k];
  sol.p_VB[0] = belt.a1_m + u[kDa1] * unit(g.node[0] - belt.a1_m);
  sol.p_VB[5] = belt.a3_m + u[kDa3] * unit(g.node[3] - belt.a3_m);
  sol.n_c = {g.n[0], g.n[1], g.n[3]};
  double res = 0;
  for (int i = 0; i < 6; ++i) res = std::max(res, std::abs(r[i]));
  for (int k = 0; k < 4; ++k)
    if (mode[k] != GlideMode::kStick) res = std::max(res, std::abs(r[6 + k]));
  sol.residual_max_N = res;
  sol.converged = settled;
  return sol;
}

void update_belt_history(const BeltSolution& s, const BeltVector& u, BeltHistory& h) {
  for (int i = 0; i < 3; ++i) {
    h.anchor_max[i] = std::max(h.anchor_max[i], u[kDa1 + i]);
    h.body_max[i] = std::max(h.body_max[i], u[kDc1 + i]);
  }
  for (int j = 0; j < 5; ++j) h.strain_max[j] = std::max(h.strain_max[j], s.strain[j]);
}

}  // namespace psos
