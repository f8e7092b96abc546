// The map between design values (user units) and the unit cube the optimizer searches.
#pragma once

#include <vector>

#include "opt/spec.hpp"

namespace psos::opt {

/// Each variable maps linearly (or, if log-scaled, linearly in log x) from [lower, upper] to
/// [0, 1]. The optimizer sees only the unit cube, so variables of very different magnitude
/// (a stiffness of 1e5 N and a friction coefficient of 0.05) are equally well conditioned.
class DesignSpace {
 public:
  explicit DesignSpace(std::vector<DesignVariable> variables);

  std::size_t size() const { return variables_.size(); }
  const std::vector<DesignVariable>& variables() const { return variables_; }

  /// Unit-cube coordinates of design values `x`.
  std::vector<double> to_unit(const std::vector<double>& x) const;
  /// Design values of unit-cube coordinates `u` (clamped to [0, 1]). Exact at 0, at 1 and at
  /// the start point, so the first evaluation of a local method is the spec's start design.
  std::vector<double> to_design(const std::vector<double>& u) const;
  /// The start design in unit-cube coordinates.
  const std::vector<double>& start_unit() const { return start_unit_; }

 private:
  double unit(std::size_t i, double x) const;
  std::vector<DesignVariable> variables_;
  std::vector<double> start_unit_;
};

}  // namespace psos::opt
