// NLopt wrapper: runs an algorithm (by name, with multi-start and automatic AUGLAG wrapping for
// constraints) on a problem posed in the unit cube.
#pragma once

#include <nlopt.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "opt/spec.hpp"

namespace psos::opt {

/// A minimization problem in the unit cube [0, 1]^n with m inequality constraints g_i <= 0.
struct OptimizerProblem {
  std::size_t dimension = 0;
  std::vector<double> start;                 ///< in the unit cube
  std::vector<double> constraint_tolerance;  ///< one per constraint (m = its size)
};

/// Computes f(u) and g(u) (g has m entries). Returns false to stop the optimizer at once
/// (interrupt); f and g are then ignored. May throw: the exception stops NLopt and is rethrown
/// from run_optimizer.
using ProblemFunction =
    std::function<bool(const std::vector<double>& u, double& f, std::vector<double>& g)>;

/// How an optimizer run ended.
struct OptimizerResult {
  nlopt_result result = NLOPT_SUCCESS;
  std::string stop_reason;  ///< NLopt's result name (XTOL_REACHED ...), or ALL_STARTS_DONE
  std::string algorithm;    ///< what ran, e.g. "AUGLAG(LN_BOBYQA)" or "MS:LN_COBYLA x 5"
  int calls = 0;            ///< calls of the problem function
  int starts_run = 0;       ///< local runs started (1 unless multi-start)
};

/// True if NLopt's `algorithm` handles inequality constraints itself.
bool supports_inequality_constraints(nlopt_algorithm algorithm);

/// The algorithm that actually runs for `spec`, e.g. "AUGLAG(LN_BOBYQA)" when constraints are
/// present and LN_BOBYQA cannot take them.
std::string describe_algorithm(const AlgorithmSpec& spec, bool constrained);

/// Runs the optimizer. Each call of `fn` is one evaluation; at most stop.max_evaluations calls
/// are made in total (over all starts of a multi-start). Deterministic for a given seed: the
/// same problem values produce the same sequence of points. Throws InputError if NLopt rejects
/// the settings.
OptimizerResult run_optimizer(const AlgorithmSpec& algorithm, const StopSpec& stop,
                              std::uint64_t seed, const OptimizerProblem& problem,
                              const ProblemFunction& fn);

/// Start point k of a multi-start (k = 0 is `first`, later ones are uniform random in the unit
/// cube from a SplitMix64 stream of `seed`: portable and reproducible).
std::vector<double> multistart_point(std::uint64_t seed, int k, const std::vector<double>& first);

}  // namespace psos::opt
