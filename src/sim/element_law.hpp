// Force laws of belt-system elements (webbing segments, anchors, body elements) with their
// hysteresis history.
#pragma once

#include "sim/model.hpp"

namespace psos {

/// Elastic (rate-independent) part of a law at deflection d after a largest deflection d_max.
/// Tabular laws with an unloading table follow the scaled branch: the unloading table, given from
/// the loading table's last point, is scaled in both axes so that it starts at (d_max, L(d_max)).
double elastic_force(const ElementLaw& law, double d, double d_max);

/// Physical rate part: sum c_j |d'|^j sign(d') (without the regularising damping).
double rate_force(const ElementLaw& law, double d_rate);
/// d(rate_force)/d(d').
double rate_force_slope(const ElementLaw& law, double d_rate);

/// Energy recoverable from deflection d after a largest deflection d_max: the integral of the
/// unloading branch from its zero-force point up to d (for belt energy bookkeeping).
double recoverable_energy(const ElementLaw& law, double d, double d_max);

}  // namespace psos
