// The layout of the occupant ODE's state y: positions, velocities, belt unknowns and three
// bookkeeping integrals that no derivative depends on.
#pragma once

#include <Eigen/Core>

#include "sim/belt.hpp"
#include "sim/model.hpp"

namespace psos {

inline constexpr int kIdxQ = 0;                                  // q, 10
inline constexpr int kIdxQd = kNumDof;                           // q', 10
inline constexpr int kIdxBelt = 2 * kNumDof;                     // belt unknowns u, 11
inline constexpr int kIdxDissipated = kIdxBelt + kBeltUnknowns;  // joint + contact dissipation, J
inline constexpr int kIdxImpulse = kIdxDissipated + 1;  // impulse of belt + vehicle contacts, 2
inline constexpr int kIdxBeltWork = kIdxImpulse + 2;    // work of the body on the belt system, J
inline constexpr int kIdxLimiterWork = kIdxBeltWork + 1;  // work of the webbing on the limiter, J
inline constexpr int kIdxPretensionerWork = kIdxLimiterWork + 1;  // of pretensioners on it, J
inline constexpr int kStateSize = kIdxPretensionerWork + 1;
/// The physical components q, q', u: what tolerances are defined over.
inline constexpr int kPhysicalComponents = kIdxDissipated;
using StateVector = Eigen::Matrix<double, kStateSize, 1>;

/// Name of state component i ("x", "phi_neck'", "glide_b12", "belt_work", ...).
const char* state_name(int i);

}  // namespace psos
