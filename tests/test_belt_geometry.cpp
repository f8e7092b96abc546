// The node geometry of the belt (sim/belt_geometry.hpp): Newton's method on the element angles
// against the independent Gauss-Seidel fixed point, the rule each node obeys, and the analytic
// sensitivities of the chords against central differences of the fixed point.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/belt_geometry.hpp"

namespace psos {
namespace {

// The standard case's anchors and element lengths (configs/standard_case.json) with torso points
// C1..C3 close to the settled posture's.
BeltGeometryInput standard_geometry() {
  BeltGeometryInput in;
  in.a1 = {-0.33, 0.58};
  in.a3 = {-0.22, -0.43};
  in.base = {Vec2(-0.12, 0.45), Vec2(-0.06, 0.17), Vec2(-0.21, -0.43), Vec2(0.03, 0.06)};
  in.offset = {0.10, 0.08, 0.094, 0.05};
  in.side = {Vec2(1, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 0)};
  return in;
}

// The same with the abdomen point C2 pulled back behind the chord C1-C3's belt: there the belt
// would bend away from the body at B3, which lifts off.
BeltGeometryInput lifted_geometry() {
  BeltGeometryInput in = standard_geometry();
  in.base[1] = {-0.25, 0.17};
  return in;
}

void expect_same_nodes(const BeltGeometry& a, const BeltGeometry& b, double tol_m) {
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(a.node[k].x(), b.node[k].x(), tol_m) << "node " << k;
    EXPECT_NEAR(a.node[k].y(), b.node[k].y(), tol_m) << "node " << k;
  }
}

// Each element bisects the belt at its node (bisector rule) or stands perpendicular to the chord
// between the node's neighbours (lift-off), and points to the body's side.
void expect_rules_hold(const BeltGeometryInput& in, const BeltGeometry& g, double tol) {
  for (int k = 0; k < 4; ++k) {
    const Vec2 prev = k == 0 ? in.a1 : g.node[k - 1];
    const Vec2 next = k == 3 ? in.a3 : g.node[k + 1];
    if (g.lift_off[k]) {
      EXPECT_NEAR(g.n[k].dot((next - prev).normalized()), 0.0, tol) << "node " << k;
    } else {
      const Vec2 s = (prev - g.node[k]).normalized() + (next - g.node[k]).normalized();
      EXPECT_NEAR(cross(g.n[k], s.normalized()), 0.0, tol) << "node " << k;
      EXPECT_GT(kBeltElementSide[k] * g.n[k].dot(s), 0.0) << "node " << k;
    }
    EXPECT_GT(g.n[k].dot(in.side[k]), 0.0) << "node " << k;
    EXPECT_NEAR((g.node[k] - in.base[k]).norm(), in.offset[k], 1e-14) << "node " << k;
  }
}

TEST(BeltGeometry, NewtonReachesTheGaussSeidelFixedPoint) {
  for (const BeltGeometryInput& in : {standard_geometry(), lifted_geometry()}) {
    const BeltGeometry newton = solve_belt_geometry(in);
    const BeltGeometry sweeps = belt_geometry_fixed_point(in);
    ASSERT_TRUE(newton.converged);
    ASSERT_TRUE(sweeps.converged);
    // Gauss-Seidel stops once no node moves by 1e-13 m; its error is a few times that.
    expect_same_nodes(newton, sweeps, 1e-11);
    expect_rules_hold(in, newton, 1e-12);
    // Newton needs a handful of iterations where the sweeps need tens.
    EXPECT_LE(newton.iterations, 8);
    EXPECT_LT(newton.iterations, sweeps.iterations);
  }
}

TEST(BeltGeometry, ANodePulledBehindTheBeltLiftsOff) {
  const BeltGeometry g = solve_belt_geometry(lifted_geometry());
  EXPECT_TRUE(g.lift_off[1]);
  EXPECT_FALSE(g.lift_off[0]);
  EXPECT_FALSE(g.lift_off[2]);
  const BeltGeometry s = solve_belt_geometry(standard_geometry());
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(s.lift_off[k]) << "node " << k;
}

// The implicit-function sensitivities against central differences of the Gauss-Seidel fixed
// point (step 1e-6: truncation ~1e-12 relative, the fixed point's 1e-13 m error / 1e-6 ~ 1e-7).
TEST(BeltGeometry, ChordSensitivitiesMatchCentralDifferencesOfTheFixedPoint) {
  for (const BeltGeometryInput& in : {standard_geometry(), lifted_geometry()}) {
    BeltGeometrySensitivity sens;
    solve_belt_geometry(in, &sens);
    const double h = 1e-6;
    auto central = [&](auto perturb) {
      BeltGeometryInput plus = in, minus = in;
      perturb(plus, h);
      perturb(minus, -h);
      const BeltGeometry gp = belt_geometry_fixed_point(plus, 5000);
      const BeltGeometry gm = belt_geometry_fixed_point(minus, 5000);
      Eigen::Matrix<double, 5, 1> d;
      for (int j = 0; j < 5; ++j) d[j] = (gp.chord[j] - gm.chord[j]) / (2 * h);
      return d;
    };
    for (int k = 0; k < 4; ++k) {
      const auto d_off = central([k](BeltGeometryInput& x, double e) { x.offset[k] += e; });
      const auto d_bx = central([k](BeltGeometryInput& x, double e) { x.base[k].x() += e; });
      const auto d_bz = central([k](BeltGeometryInput& x, double e) { x.base[k].y() += e; });
      for (int j = 0; j < 5; ++j) {
        EXPECT_NEAR(sens.dchord_doffset(j, k), d_off[j], 1e-6) << "chord " << j << " offset " << k;
        EXPECT_NEAR(sens.dchord_dbase(j, 2 * k), d_bx[j], 1e-6) << "chord " << j << " base " << k;
        EXPECT_NEAR(sens.dchord_dbase(j, 2 * k + 1), d_bz[j], 1e-6)
            << "chord " << j << " base " << k;
      }
    }
  }
}

// The 2-D lap belt folds by nearly 180 degrees over the pelvis node B5. However far the pelvis
// turns (its reference direction `side` turns with it), the fold keeps its bisector: the node
// does not jump to the chord rule, which at a fold would turn the element by up to 90 degrees.
TEST(BeltGeometry, AFoldedNodeKeepsItsBisectorHoweverItsReferenceTurns) {
  BeltGeometryInput in = standard_geometry();
  const BeltGeometry g0 = solve_belt_geometry(in);
  ASSERT_GT(g0.wrap[3], 2.5);  // rad: the lap belt's fold at B5
  const Vec2 side0 = in.side[3];
  for (int deg = 0; deg <= 170; deg += 10) {
    in.side[3] = rotate(-deg * 3.14159265358979 / 180.0, side0);
    const BeltGeometry g = solve_belt_geometry(in);
    ASSERT_TRUE(g.converged);
    EXPECT_FALSE(g.lift_off[3]) << deg << " deg";
    expect_same_nodes(g, g0, 1e-12);
  }
}

// Started from a nearby solution (the last accepted step's, in a run), Newton reaches the same
// geometry as from its own start, in fewer iterations.
TEST(BeltGeometry, AStartFromANearbySolutionReachesTheSameGeometry) {
  BeltGeometryInput in = standard_geometry();
  const BeltGeometry before = solve_belt_geometry(in);
  for (auto& b : in.base) b += Vec2(0.002, -0.001);  // the torso 2 mm further forward
  const BeltGeometry cold = solve_belt_geometry(in);
  in.start = &before.n;
  const BeltGeometry warm = solve_belt_geometry(in);
  ASSERT_TRUE(cold.converged);
  ASSERT_TRUE(warm.converged);
  expect_same_nodes(warm, cold, 1e-12);
  EXPECT_LT(warm.iterations, cold.iterations);
}

}  // namespace
}  // namespace psos
