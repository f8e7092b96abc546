#include "sim/element_law.hpp"

#include <algorithm>
#include <cmath>

namespace psos {

namespace {
double loading_force(const ElementLaw& law, double d) {
  if (law.elastic == ElementLaw::Elastic::kPolynomial) {
    double f = 0, p = 1;
    for (double k : law.poly_k) {
      p *= d;
      f += k * p;
    }
    return f;
  }
  return law.loading(d);
}

// Scaled unloading branch through (d_max, L(d_max)).
double unloading_force(const ElementLaw& law, double d, double d_max) {
  const double d_top = law.unloading.x.back();
  const double f_top = law.unloading.y.back();
  if (d_max <= 0 || f_top <= 0) return 0.0;
  const double f_max = loading_force(law, d_max);
  return std::max(0.0, f_max / f_top * law.unloading(d * d_top / d_max));
}
}  // namespace

double elastic_force(const ElementLaw& law, double d, double d_max) {
  const double fl = loading_force(law, d);
  if (law.elastic == ElementLaw::Elastic::kPolynomial || law.unloading.empty() || d >= d_max)
    return fl;
  return std::min(fl, unloading_force(law, d, d_max));
}

double rate_force(const ElementLaw& law, double v) {
  double f = 0;
  const double a = std::abs(v), s = v < 0 ? -1.0 : 1.0;
  double p = 1;
  for (double c : law.poly_c) {
    p *= a;
    f += s * c * p;
  }
  return f;
}

double rate_force_slope(const ElementLaw& law, double v) {
  double g = 0;
  const double a = std::abs(v);
  double p = 1;
  int j = 1;
  for (double c : law.poly_c) {
    g += c * j * p;  // d/dv of |v|^j sign(v) = j |v|^(j-1)
    p *= a;
    ++j;
  }
  return g;
}

double recoverable_energy(const ElementLaw& law, double d, double d_max) {
  if (d <= 0) return 0.0;
  // Integrate the current branch downwards until the force vanishes (simple quadrature: 200
  // intervals, accurate to ~1e-4 of the stored energy for piecewise-linear tables).
  const int n = 200;
  double e = 0, prev = elastic_force(law, d, std::max(d, d_max));
  for (int i = 1; i <= n; ++i) {
    const double x = d * (1.0 - static_cast<double>(i) / n);
    const double f = elastic_force(law, x, std::max(d, d_max));
    e += 0.5 * (std::max(0.0, f) + std::max(0.0, prev)) * d / n;
    prev = f;
  }
  return e;
}

}  // namespace psos
