// Aggregation of one metric over the load cases of an evaluation.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace psos::opt {

/// How the values of one metric over the load cases become one number.
enum class Aggregate {
  kMax,          ///< worst case (weights ignored)
  kMin,          ///< best case (weights ignored)
  kMean,         ///< weighted mean: sum w_i v_i / sum w_i (plain mean when all weights are 1)
  kWeightedSum,  ///< sum w_i v_i
};

/// Spec name of an aggregate: "max", "min", "mean", "weighted_sum".
std::string aggregate_name(Aggregate aggregate);
/// Parses a spec name; nullopt for an unknown one.
std::optional<Aggregate> parse_aggregate(const std::string& name);

/// Aggregates `values` (one per load case, same order as `weights`). Summation is sequential in
/// case order, so the result is bit-identical however the cases were computed.
double aggregate(Aggregate aggregate, const std::vector<double>& values,
                 const std::vector<double>& weights);

}  // namespace psos::opt
