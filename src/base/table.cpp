#include "base/table.hpp"

#include <algorithm>

#include "base/error.hpp"

namespace psos {

namespace {
// Index i of the interval [x[i], x[i+1]] used for xq (clamped to the end intervals).
std::size_t interval(const std::vector<double>& x, double xq) {
  const auto it = std::upper_bound(x.begin(), x.end(), xq);
  std::size_t i = it == x.begin() ? 0 : static_cast<std::size_t>(it - x.begin()) - 1;
  return std::min(i, x.size() - 2);
}
}  // namespace

double Table::operator()(double xq) const {
  PSOS_CHECK(x.size() >= 1 && x.size() == y.size(), "table sizes {} and {}", x.size(), y.size());
  if (x.size() == 1) return y[0];
  if (!extrapolate_linear) {
    if (xq <= x.front()) return y.front();
    if (xq >= x.back()) return y.back();
  }
  const std::size_t i = interval(x, xq);
  const double s = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
  return y[i] + s * (xq - x[i]);
}

double Table::slope(double xq) const {
  PSOS_CHECK(x.size() == y.size(), "table sizes {} and {}", x.size(), y.size());
  if (x.size() < 2) return 0.0;
  if (!extrapolate_linear && (xq < x.front() || xq > x.back())) return 0.0;
  const std::size_t i = interval(x, xq);
  return (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
}

double Table::integral(double x0, double x1) const {
  PSOS_CHECK(x.size() == y.size(), "table sizes {} and {}", x.size(), y.size());
  if (x1 < x0) return -integral(x1, x0);
  if (x.size() < 2) return (x.empty() ? 0.0 : y[0]) * (x1 - x0);
  // Breakpoints inside (x0, x1) split the integral into exact trapezoids.
  double sum = 0.0, a = x0;
  for (double xb : x) {
    if (xb <= a) continue;
    if (xb >= x1) break;
    sum += 0.5 * ((*this)(a) + (*this)(xb)) * (xb - a);
    a = xb;
  }
  sum += 0.5 * ((*this)(a) + (*this)(x1)) * (x1 - a);
  return sum;
}

}  // namespace psos
