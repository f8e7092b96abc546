// Contact forces between occupant ellipses and surfaces (vehicle interior or other limbs).
#pragma once

#include "sim/ellipse_contact.hpp"
#include "sim/kinematics.hpp"
#include "sim/model.hpp"

namespace psos {

/// Normal force of a contact law at depth d and penetration rate d_rate after a largest depth
/// d_max: loading table on first loading, a straight unloading line of the given stiffness below
/// d_max (never above the loading curve, never negative), plus damping; clipped at zero.
struct ContactNormal {
  double force_N = 0;
  double elastic_N = 0;  // the rate-independent part
};
ContactNormal contact_normal_force(const ContactLaw& law, double depth, double depth_rate,
                                   double depth_max);

/// Evaluated contact between one ellipse and one surface.
struct ContactResult {
  bool active = false;
  ContactGeometry geometry;
  double depth_rate_mps = 0;
  Vec2 F_V{0, 0};            // force on the ellipse's segment at geometry.point
  double normal_N = 0;
  double dissipation_W = 0;  // damping and friction power (>= 0), hysteresis excluded
};

/// World-frame ellipse and surface of a pair for the current kinematics.
Ellipse world_ellipse(const EllipseParams& e, const Kinematics& kin);
LineSegment world_surface(const SurfaceParams& s, const Kinematics& kin);

/// Geometry of one contact pair for the current kinematics: ellipse_segment_contact of
/// world_ellipse and world_surface (reusing the kinematics' cos and sin where they apply).
ContactGeometry contact_geometry(const Model& model, const ContactPair& pair,
                                 const Kinematics& kin);

/// Evaluates one contact pair; the reaction on the surface's segment (if any) is -F_V.
ContactResult evaluate_contact(const Model& model, const ContactPair& pair,
                               const Kinematics& kin, double depth_max);
/// The same with the pair's geometry for these kinematics already computed (contact_geometry).
ContactResult evaluate_contact(const Model& model, const ContactPair& pair,
                               const Kinematics& kin, double depth_max,
                               const ContactGeometry& geometry);

/// Elastic energy stored in a contact at depth d on the loading curve (energy tests).
double contact_elastic_energy(const ContactLaw& law, double depth);

}  // namespace psos
