// The metrics of summary.json, computed from a run's time series with the same criteria code
// that `psos criteria` applies to test data.
#pragma once

#include <map>
#include <string>

#include "sim/model.hpp"

namespace psos {

struct TimeSeries;

/// Metric name -> value (names and units as in INTERFACE.md).
std::map<std::string, double> compute_metrics(const Model& model, const TimeSeries& series,
                                              double belt_energy_dissipated_J);

}  // namespace psos
