#include "sim/contact.hpp"

#include <algorithm>
#include <cmath>

namespace psos {

ContactNormal contact_normal_force(const ContactLaw& law, double d, double d_rate,
                                   double d_max) {
  ContactNormal out;
  if (d <= 0) return out;
  const double loading = law.loading_N(d);
  double elastic = loading;
  if (law.unloading_stiffness_N_per_m > 0 && d < d_max) {
    const double unload = law.loading_N(d_max) - law.unloading_stiffness_N_per_m * (d_max - d);
    elastic = std::clamp(unload, 0.0, loading);
  }
  out.elastic_N = elastic;
  out.force_N = std::max(0.0, elastic + law.damping_Ns_per_m * d_rate);
  return out;
}

Ellipse world_ellipse(const EllipseParams& e, const Kinematics& kin) {
  return Ellipse{kin.point(e.segment, e.center_m), kin.theta[e.segment] + e.angle_rad, e.semi_u_m,
                 e.semi_w_m};
}

LineSegment world_surface(const SurfaceParams& s, const Kinematics& kin) {
  if (s.frame < 0) return LineSegment{s.p1_m, s.p2_m, s.normal_side};
  return LineSegment{kin.point(s.frame, s.p1_m), kin.point(s.frame, s.p2_m), s.normal_side};
}

ContactResult evaluate_contact(const Model& model, const ContactPair& pair,
                               const Kinematics& kin, double depth_max) {
  ContactResult out;
  const EllipseParams& ep = model.ellipses[pair.ellipse];
  const SurfaceParams& sp = model.surfaces[pair.surface];
  out.geometry = ellipse_segment_contact(world_ellipse(ep, kin), world_surface(sp, kin));
  if (out.geometry.kind == ContactKind::kNone || out.geometry.depth_m <= 0) return out;
  out.active = true;
  // Relative velocity of the ellipse's material point against the surface at the contact point.
  const Vec2& p = out.geometry.point;
  const Vec2& N = out.geometry.normal;
  Vec2 v_rel = kin.velocity(ep.segment, p);
  if (sp.frame >= 0) v_rel -= kin.velocity(sp.frame, p);
  out.depth_rate_mps = -v_rel.dot(N);
  const auto normal = contact_normal_force(pair.law, out.geometry.depth_m, out.depth_rate_mps,
                                           depth_max);
  out.normal_N = normal.force_N;
  // Regularised Coulomb friction opposing the tangential slip.
  const Vec2 T = perp(N);
  const double v_t = v_rel.dot(T);
  const double F_t = -pair.law.friction * normal.force_N *
                     std::tanh(v_t / pair.law.friction_velocity_mps);
  out.F_V = normal.force_N * N + F_t * T;
  out.dissipation_W = (normal.force_N - normal.elastic_N) * out.depth_rate_mps - F_t * v_t;
  return out;
}

double contact_elastic_energy(const ContactLaw& law, double depth) {
  return depth > 0 ? law.loading_N.integral(0.0, depth) : 0.0;
}

}  // namespace psos
