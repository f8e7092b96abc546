// Force laws of the belt-system elements (sim/element_law.hpp): the scaled-branch hysteresis of the
// tabular webbing data, polynomial and rate laws, recoverable energy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/element_law.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

// The shipped laws, as the configuration reader builds them.
const BeltParams& standard_belt() {
  static const BeltParams belt = test::load_config("standard_case.json").belt;
  return belt;
}
const ElementLaw& standard_webbing() { return standard_belt().webbing[0]; }
const ElementLaw& chest_law() { return standard_belt().body[0]; }

// Work of F along a deflection path, the history (largest deflection) following the path as the
// belt updates it: trapezoidal rule on `steps` intervals per leg.
double work_along(const ElementLaw& law, const std::vector<double>& turning_points, int steps,
                  double* d_max_out = nullptr) {
  double w = 0, d_max = 0;
  double d_prev = turning_points.front();
  double f_prev = elastic_force(law, d_prev, d_max);
  for (std::size_t leg = 1; leg < turning_points.size(); ++leg) {
    const double a = turning_points[leg - 1], b = turning_points[leg];
    for (int i = 1; i <= steps; ++i) {
      const double d = a + (b - a) * i / steps;
      d_max = std::max(d_max, d);
      const double f = elastic_force(law, d, d_max);
      w += 0.5 * (f + f_prev) * (d - d_prev);
      d_prev = d;
      f_prev = f;
    }
  }
  if (d_max_out) *d_max_out = d_max;
  return w;
}

// Area of a closed polygon (shoelace), counter-clockwise positive.
double polygon_area(const std::vector<std::pair<double, double>>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& [x0, y0] = p[i];
    const auto& [x1, y1] = p[(i + 1) % p.size()];
    a += x0 * y1 - x1 * y0;
  }
  return 0.5 * a;
}

// The hysteresis loop 0 -> d_top -> 0 drawn from the tables alone: loading table up to d_top, then
// the unloading table scaled by d_top / d_last in strain and L(d_top) / F_last in force, down to
// its zero-force point, then back along the axis. Traversed clockwise (load above unload), so its
// area is minus the shoelace value.
double loop_area_from_tables(const ElementLaw& law, double d_top) {
  const Table& L = law.loading;
  const Table& U = law.unloading;
  std::vector<std::pair<double, double>> poly;
  for (std::size_t i = 0; i < L.x.size() && L.x[i] < d_top; ++i) poly.emplace_back(L.x[i], L.y[i]);
  const double f_top = L(d_top);
  poly.emplace_back(d_top, f_top);
  const double sx = d_top / U.x.back(), sy = f_top / U.y.back();
  for (int i = static_cast<int>(U.x.size()) - 2; i >= 0; --i)
    poly.emplace_back(U.x[i] * sx, U.y[i] * sy);
  return -polygon_area(poly);
}

// ---------------------------------------------------------------------------------------------
// Hysteresis loops: the energy a cycle dissipates (the closed integral of F d(strain), per unit
// length of webbing) equals the area between the loading and the scaled unloading branch. Tolerance
// 1 % (the brief); the trapezoidal rule on 12000 steps per leg is exact for these piecewise-linear
// branches except at kinks between grid points, so the agreement measured is ~1e-8.

TEST(ElementLawHysteresis, FullLoopDissipatesItsAreaAboutTwoThirdsOfTheLoadingWork) {
  const ElementLaw& law = standard_webbing();
  ASSERT_FALSE(law.unloading.empty());
  const double d_top = law.loading.x.back();  // 12 % strain, the end of the data
  const double dissipated = work_along(law, {0.0, d_top, 0.0}, 12000);
  const double area = loop_area_from_tables(law, d_top);
  const double loading_work = law.loading.integral(0.0, d_top);
  std::printf(
      "  loop 0-12-0 %%: dissipated %.4f N, table area %.4f N, loading work %.4f N, "
      "fraction %.4f\n",
      dissipated, area, loading_work, dissipated / loading_work);
  EXPECT_NEAR(dissipated / area, 1.0, 1e-2);
  // Reference: the standard webbing's 0 -> 12 % -> 0 cycle dissipates about 66 % of the loading
  // work (the tables give 66.35 %); +-2 points allows for the "about".
  EXPECT_NEAR(dissipated / loading_work, 0.66, 0.02);
}

TEST(ElementLawHysteresis, LoopToALowerTurningPointFollowsTheScaledBranch) {
  const ElementLaw& law = standard_webbing();
  for (const double d_top : {0.08, 0.065, 0.035}) {  // on a table point, between points, low
    SCOPED_TRACE(d_top);
    const double dissipated = work_along(law, {0.0, d_top, 0.0}, 12000);
    const double area = loop_area_from_tables(law, d_top);
    std::printf("  loop 0-%.1f-0 %%: dissipated %.4f N, table area %.4f N, error %.2e\n",
                100 * d_top, dissipated, area, dissipated / area - 1);
    EXPECT_GT(area, 0.0);
    EXPECT_NEAR(dissipated / area, 1.0, 1e-2);
  }
}

// Unloading and reloading inside the loop retraces the same branch: no energy is lost until the
// largest deflection is passed again (rate-independent hysteresis with the maximum as history).
TEST(ElementLawHysteresis, InnerUnloadReloadCycleDissipatesNothing) {
  const ElementLaw& law = standard_webbing();
  double d_max = 0;
  const double w_full = work_along(law, {0.0, 0.10, 0.0}, 10000);
  const double w_inner = work_along(law, {0.0, 0.10, 0.08, 0.10, 0.0}, 10000, &d_max);
  EXPECT_DOUBLE_EQ(d_max, 0.10);
  // 1e-6 relative: the two paths evaluate the same branch points, only summed in another order.
  EXPECT_NEAR(w_inner / w_full, 1.0, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// The scaled unloading branch (sim/element_law.hpp): the unloading table, given from the loading
// table's last point, scaled in both axes so that it starts at (d_max, L(d_max)).

TEST(ElementLaw, ElasticForceIsContinuousAtTheLargestDeflection) {
  for (const ElementLaw* law : {&standard_webbing(), &chest_law()}) {
    const double d_end = law->loading.x.back();
    for (const double s : {0.3, 0.55, 0.8, 1.0}) {
      const double d_max = s * d_end, h = 1e-9 * d_end;
      const double at = elastic_force(*law, d_max, d_max);
      const double below = elastic_force(*law, d_max - h, d_max);
      const double above = elastic_force(*law, d_max + h, d_max);
      // Continuity: the jump over h is what the steepest slope gives (the scaled unloading branch
      // is at most (d_end / d_max) (L(d_max) / F_end) x the steepest unloading slope).
      double k_max = 0;
      for (const Table* t : {&law->loading, &law->unloading})
        for (std::size_t i = 1; i < t->x.size(); ++i)
          k_max = std::max(k_max, (t->y[i] - t->y[i - 1]) / (t->x[i] - t->x[i - 1]));
      const double bound = 2 * k_max / s * h;
      EXPECT_NEAR(below, at, bound) << "d_max " << d_max;
      EXPECT_NEAR(above, at, bound) << "d_max " << d_max;
      EXPECT_DOUBLE_EQ(at, law->loading(d_max));
    }
  }
}

TEST(ElementLaw, ScaledUnloadingBranchStartsAtTheLoadingCurveAndScalesBothAxes) {
  for (const ElementLaw* law : {&standard_webbing(), &chest_law()}) {
    const Table& U = law->unloading;
    const double d_end = U.x.back(), f_end = U.y.back(), d_zero_end = U.x.front();
    for (const double d_max : {0.4 * d_end, 0.7 * d_end, d_end}) {
      SCOPED_TRACE(d_max);
      const double f_max = law->loading(d_max), sx = d_max / d_end, sy = f_max / f_end;
      // Through (d_max, L(d_max)), approached from below.
      EXPECT_NEAR(elastic_force(*law, d_max * (1 - 1e-12), d_max), f_max, 1e-6 * f_max);
      // Every point of the branch is the unloading table scaled in both axes (where that lies
      // below the loading curve; the law takes the lower of the two).
      for (int i = 0; i <= 50; ++i) {
        const double d = d_max * i / 50.0;
        const double scaled = std::max(0.0, sy * U(d / sx));
        EXPECT_NEAR(elastic_force(*law, d, d_max), std::min(law->loading(d), scaled), 1e-9 * f_end)
            << "d " << d;
      }
      // The permanent set scales too: zero force below d_max x (zero point / last point).
      const double set = d_zero_end * sx;
      EXPECT_EQ(elastic_force(*law, set * (1 - 1e-6), d_max), 0.0);
      EXPECT_GT(elastic_force(*law, set + 0.05 * (d_max - set), d_max), 0.0);
    }
  }
}

TEST(ElementLaw, LoadingBeyondTheLargestDeflectionFollowsTheLoadingCurve) {
  const ElementLaw& law = standard_webbing();
  for (const double d : {0.0, 0.015, 0.05, 0.1, 0.12})
    EXPECT_DOUBLE_EQ(elastic_force(law, d, d), law.loading(d)) << d;
  // A law without an unloading table is elastic: the same force whatever the history.
  const ElementLaw& abdomen = standard_belt().body[1];
  ASSERT_TRUE(abdomen.unloading.empty());
  EXPECT_DOUBLE_EQ(elastic_force(abdomen, 0.03, 0.07), abdomen.loading(0.03));
}

// ---------------------------------------------------------------------------------------------
// Polynomial and rate laws: F = sum k_i d^i + sum c_j |d'|^j sign(d') (docs/model.md).

TEST(ElementLaw, PolynomialLawIsTheSumOfItsTermsWithoutHysteresis) {
  ElementLaw law;
  law.elastic = ElementLaw::Elastic::kPolynomial;
  law.poly_k = {80000, -2e5, 3e6};
  for (const double d : {0.0, 0.01, 0.05, 0.12}) {
    const double f = 80000 * d - 2e5 * d * d + 3e6 * d * d * d;
    EXPECT_NEAR(elastic_force(law, d, d), f, 1e-9 * std::max(1.0, std::abs(f))) << d;
    EXPECT_NEAR(elastic_force(law, d, 0.2), f, 1e-9 * std::max(1.0, std::abs(f))) << d;
  }
  // The viscous belt of configs/viscous_belt.json: F = k1 eps + c1 eps'.
  const Model viscous_model = test::load_config("viscous_belt.json");
  const ElementLaw& viscous = viscous_model.belt.webbing[0];
  ASSERT_EQ(viscous.elastic, ElementLaw::Elastic::kPolynomial);
  EXPECT_DOUBLE_EQ(elastic_force(viscous, 0.05, 0.08), 80000 * 0.05);
  EXPECT_DOUBLE_EQ(rate_force(viscous, 2.0), 3000 * 2.0);
  // Its regularising damping: regularization_time_s x k1 (sim/config.cpp).
  EXPECT_DOUBLE_EQ(viscous.regularization_damping, 2e-4 * 80000);
}

TEST(ElementLaw, RateLawIsOddAndItsSlopeIsItsDerivative) {
  ElementLaw law;
  law.poly_c = {400, 30, 2};
  for (const double v : {0.0, 0.1, 1.0, 3.5}) {
    const double f = 400 * v + 30 * v * v + 2 * v * v * v;
    EXPECT_NEAR(rate_force(law, v), f, 1e-12 * std::max(1.0, f)) << v;
    EXPECT_DOUBLE_EQ(rate_force(law, -v), -rate_force(law, v)) << v;  // opposes the rate
    const double slope = 400 + 60 * v + 6 * v * v;
    EXPECT_NEAR(rate_force_slope(law, v), slope, 1e-12 * slope) << v;
    EXPECT_NEAR(rate_force_slope(law, -v), slope, 1e-12 * slope) << v;  // even
    // Central difference: error h^2 f''' / 6 = 2e-12 here, round-off ~1e-16 f / h ~ 1e-9.
    const double h = 1e-6, fd = (rate_force(law, v + h) - rate_force(law, v - h)) / (2 * h);
    if (v > 0) {
      EXPECT_NEAR(fd, slope, 1e-6 * slope) << v;
    }
  }
  EXPECT_EQ(rate_force(ElementLaw{}, 5.0), 0.0);  // no rate terms: no rate force
}

// ---------------------------------------------------------------------------------------------
// Recoverable energy (the belt's energy bookkeeping).

TEST(ElementLaw, RecoverableEnergyOfALinearLawIsHalfKDSquared) {
  const double k = 5e4;
  ElementLaw poly;
  poly.elastic = ElementLaw::Elastic::kPolynomial;
  poly.poly_k = {k};
  ElementLaw table;  // the same line as a table without unloading branch
  table.loading = Table{{0.0, 0.1}, {0.0, k * 0.1}};
  for (const ElementLaw* law : {&poly, &table})
    for (const double d : {0.001, 0.02, 0.07}) {
      // Trapezoidal quadrature is exact for a linear force: round-off only.
      EXPECT_NEAR(recoverable_energy(*law, d, d), 0.5 * k * d * d, 1e-9 * k * d * d) << d;
      EXPECT_NEAR(recoverable_energy(*law, d, 2 * d), 0.5 * k * d * d, 1e-9 * k * d * d) << d;
    }
  EXPECT_EQ(recoverable_energy(poly, 0.0, 0.05), 0.0);
  EXPECT_EQ(recoverable_energy(poly, -0.01, 0.05), 0.0);
}

TEST(ElementLaw, RecoverableEnergyAtTheTopIsTheAreaUnderTheUnloadingBranch) {
  const ElementLaw& law = standard_webbing();
  const double d_top = law.unloading.x.back();
  const double e = recoverable_energy(law, d_top, d_top);
  const double area = law.unloading.integral(law.unloading.x.front(), d_top);
  // 1e-3: the 200-interval quadrature of sim/element_law.cpp does not step on the table's kinks
  // (documented there as ~1e-4 of the stored energy).
  EXPECT_NEAR(e / area, 1.0, 1e-3);
  // Loading work minus recoverable energy is the loop's dissipation.
  const double dissipated = work_along(law, {0.0, d_top, 0.0}, 12000);
  EXPECT_NEAR((law.loading.integral(0.0, d_top) - e) / dissipated, 1.0, 1e-3);
}

}  // namespace
}  // namespace psos
