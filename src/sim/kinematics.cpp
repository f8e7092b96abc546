#include "sim/kinematics.hpp"

namespace psos {

bool is_ancestor_or_self(int a, int s) {
  for (int k = s; k >= 0; k = kParent[k])
    if (k == a) return true;
  return false;
}

void forward_kinematics(const Model& model, const VecN& q, const VecN& qd, Kinematics& kin) {
  kinematic_positions(model, q, kin);
  kinematic_velocities(model, qd, kin);
}

void kinematic_positions(const Model& model, const VecN& q, Kinematics& kin) {
  // Segments are numbered so that every parent precedes its children.
  for (int s = 0; s < kNumSegments; ++s) {
    const SegmentParams& seg = model.segments[s];
    if (s == kPelvis) {
      kin.p_Vo[s] = {q[0], q[1]};
      kin.theta[s] = q[2];
    } else {
      const int p = kParent[s];
      kin.p_Vo[s] = kin.p_Vo[p] + rotate(kin.cos_theta[p], kin.sin_theta[p], seg.joint_m);
      kin.theta[s] = kin.theta[p] + q[rotation_dof(s)];
    }
    // One cos/sin per segment, reused for its children's joints and for every point on it.
    // (A local angle lets the compiler fuse the two calls into one sincos.)
    const double th = kin.theta[s];
    kin.cos_theta[s] = std::cos(th);
    kin.sin_theta[s] = std::sin(th);
    kin.p_Vcm[s] = kin.p_Vo[s] + rotate(kin.cos_theta[s], kin.sin_theta[s], seg.com_m);
  }
}

void kinematic_velocities(const Model& model, const VecN& qd, Kinematics& kin) {
  for (int s = 0; s < kNumSegments; ++s) {
    const SegmentParams& seg = model.segments[s];
    if (s == kPelvis) {
      kin.v_Vo[s] = {qd[0], qd[1]};
      kin.omega[s] = qd[2];
    } else {
      const int p = kParent[s];
      const Vec2 r = rotate(kin.cos_theta[p], kin.sin_theta[p], seg.joint_m);
      kin.v_Vo[s] = kin.v_Vo[p] + kin.omega[p] * perp(r);
      kin.omega[s] = kin.omega[p] + qd[rotation_dof(s)];
    }
    const Vec2 c = rotate(kin.cos_theta[s], kin.sin_theta[s], seg.com_m);
    kin.v_Vcm[s] = kin.v_Vo[s] + kin.omega[s] * perp(c);
  }
}

void add_point_force(const Kinematics& kin, int s, const Vec2& p_V, const Vec2& F, VecN& Q) {
  Q[0] += F.x();
  Q[1] += F.y();
  // Each rotation on the path to the root turns p about the origin of the segment it moves.
  for (int k = s; k >= 0; k = kParent[k]) Q[rotation_dof(k)] += cross(p_V - kin.p_Vo[k], F);
}

void add_torque(int s, double torque, VecN& Q) {
  for (int k = s; k >= 0; k = kParent[k]) Q[rotation_dof(k)] += torque;
}

bool MassFactor::compute(const MatN& M) {
  ok_ = false;
  // Row by row: w_k = L_jk d_k, d_j = M_jj - sum L_jk w_k, L_ij = (M_ij - sum L_ik w_k) / d_j.
  double d[kNumDof];
  for (int j = 0; j < kNumDof; ++j) {
    double w[kNumDof];
    double dj = M(j, j);
    for (int k = 0; k < j; ++k) {
      w[k] = L_[j][k] * d[k];
      dj -= L_[j][k] * w[k];
    }
    if (!(dj > 0)) return false;
    d[j] = dj;
    inv_d_[j] = 1.0 / dj;
    for (int i = j + 1; i < kNumDof; ++i) {
      double s = M(i, j);
      for (int k = 0; k < j; ++k) s -= L_[i][k] * w[k];
      L_[i][j] = s * inv_d_[j];
    }
  }
  ok_ = true;
  return true;
}

VecN MassFactor::solve(const VecN& b) const {
  // L y = b (rows of L), z = D^-1 y, then L^T x = z (again by rows of L, as column updates).
  double x[kNumDof];
  for (int i = 0; i < kNumDof; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= L_[i][k] * x[k];
    x[i] = s;
  }
  for (int i = 0; i < kNumDof; ++i) x[i] *= inv_d_[i];
  for (int i = kNumDof - 1; i > 0; --i)
    for (int k = 0; k < i; ++k) x[k] -= L_[i][k] * x[i];
  return Eigen::Map<const VecN>(x);
}

MatN mass_matrix_crba(const Model& model, const Kinematics& kin) {
  // Composite bodies: mass, centre of mass and inertia about it, accumulated from the leaves.
  std::array<double, kNumSegments> mc{};
  std::array<Vec2, kNumSegments> first_moment;  // sum m r
  first_moment.fill(Vec2::Zero());
  std::array<double, kNumSegments> second_moment{};  // sum (I + m |r|^2), about the V origin
  for (int s = kNumSegments - 1; s >= 0; --s) {
    const SegmentParams& seg = model.segments[s];
    mc[s] += seg.mass_kg;
    first_moment[s] += seg.mass_kg * kin.p_Vcm[s];
    second_moment[s] += seg.inertia_kgm2 + seg.mass_kg * kin.p_Vcm[s].squaredNorm();
    if (kParent[s] >= 0) {
      mc[kParent[s]] += mc[s];
      first_moment[kParent[s]] += first_moment[s];
      second_moment[kParent[s]] += second_moment[s];
    }
  }
  MatN M = MatN::Zero();
  M(0, 0) = M(1, 1) = mc[kPelvis];
  for (int j = 0; j < kNumSegments; ++j) {
    const int dj = rotation_dof(j);
    const Vec2 R = first_moment[j] / mc[j];
    const double Ic = second_moment[j] - mc[j] * R.squaredNorm();  // about the composite CoM
    const Vec2 rj = R - kin.p_Vo[j];
    M(0, dj) = M(dj, 0) = -mc[j] * rj.y();
    M(1, dj) = M(dj, 1) = mc[j] * rj.x();
    // Rotations i on the path from j to the root move the whole composite body j.
    for (int i = j; i >= 0; i = kParent[i]) {
      const int di = rotation_dof(i);
      const double v = Ic + mc[j] * (R - kin.p_Vo[i]).dot(rj);
      M(di, dj) = M(dj, di) = v;
    }
  }
  return M;
}

MatN mass_matrix_jacobian(const Model& model, const Kinematics& kin) {
  MatN M = MatN::Zero();
  for (int b = 0; b < kNumSegments; ++b) {
    Eigen::Matrix<double, 2, kNumDof> Jv = Eigen::Matrix<double, 2, kNumDof>::Zero();
    Eigen::Matrix<double, 1, kNumDof> Jw = Eigen::Matrix<double, 1, kNumDof>::Zero();
    Jv(0, 0) = 1;
    Jv(1, 1) = 1;
    for (int k = b; k >= 0; k = kParent[k]) {
      Jv.col(rotation_dof(k)) = perp(kin.p_Vcm[b] - kin.p_Vo[k]);
      Jw(0, rotation_dof(k)) = 1;
    }
    const SegmentParams& seg = model.segments[b];
    M += seg.mass_kg * Jv.transpose() * Jv + seg.inertia_kgm2 * Jw.transpose() * Jw;
  }
  return M;
}

VecN velocity_product_terms(const Model& model, const Kinematics& kin) {
  // Acceleration of each frame origin and CoM at q'' = 0: centripetal terms -omega^2 r of every
  // link vector on the path; C = sum_b Jv_b^T m_b a_b.
  std::array<Vec2, kNumSegments> a_o;
  a_o.fill(Vec2::Zero());
  VecN C = VecN::Zero();
  for (int s = 0; s < kNumSegments; ++s) {
    if (s != kPelvis) {
      const int p = kParent[s];
      a_o[s] = a_o[p] - kin.omega[p] * kin.omega[p] * (kin.p_Vo[s] - kin.p_Vo[p]);
    }
    const Vec2 a_cm = a_o[s] - kin.omega[s] * kin.omega[s] * (kin.p_Vcm[s] - kin.p_Vo[s]);
    add_point_force(kin, s, kin.p_Vcm[s], model.segments[s].mass_kg * a_cm, C);
  }
  return C;
}

double kinetic_energy(const Model& model, const Kinematics& kin) {
  double T = 0;
  for (int s = 0; s < kNumSegments; ++s) {
    const SegmentParams& seg = model.segments[s];
    T += 0.5 * seg.mass_kg * kin.v_Vcm[s].squaredNorm() +
         0.5 * seg.inertia_kgm2 * kin.omega[s] * kin.omega[s];
  }
  return T;
}

MassCentre mass_centre(const Model& model, const Kinematics& kin) {
  MassCentre mc;
  for (int s = 0; s < kNumSegments; ++s) {
    const double m = model.segments[s].mass_kg;
    mc.mass_kg += m;
    mc.p_V += m * kin.p_Vcm[s];
    mc.v_V += m * kin.v_Vcm[s];
  }
  mc.p_V /= mc.mass_kg;
  mc.v_V /= mc.mass_kg;
  return mc;
}

}  // namespace psos
