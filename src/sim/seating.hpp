// Seating an occupant the way a test lab does (docs/model.md, Seating): the seat track by
// occupant size, the H-point placed against seat pan and seat back, then settling under gravity
// to a state at rest in equilibrium.
#pragma once

#include "sim/model.hpp"
#include "sim/state.hpp"

namespace psos {

/// Forward offset of the seat track from mid-track for an occupant of this stature: the 5th
/// female (1.501 m) full forward, the 50th male (1.753 m) mid-track, the 95th male (1.88 m)
/// rearmost, linear in stature between them and clamped outside.
double seat_track_for_stature(double stature_m, double travel_m);

/// Height adjuster setting of the upper anchor for an occupant of this stature: mid travel (0)
/// up to the 50th male (1.753 m), rising linearly to the top (+travel/2) at the 95th (1.88 m),
/// clamped beyond: the tall occupant's D-ring above the shoulder (docs/parameters.md 7).
double d_ring_adjust_for_stature(double stature_m, double travel_m);

/// Sets the seat track and the D-ring height (each by occupant unless set), raises A1 by its
/// height adjuster, moves the seat's surfaces by the track position and, with a seated
/// H-point, places the occupant's initial posture so that its pelvis and thighs touch the
/// cushion and its pelvis and back the seat back.
void seat_occupant(Model& model);

/// Settles the occupant on the seat under gravity (no pulse, no belt): initial overlaps ramped
/// in with added damping, then without it, so that the state holds by the model's own forces.
/// Returns the settled state: belt unknowns and bookkeeping integrals zero, velocities the
/// creep (mm/s) by which regularised friction holds. Reads neither the belt nor the pulse nor
/// the outputs, which the studies' cache of settled states relies on (src/opt/simulation_case.cpp).
StateVector settle(const Model& model, long* steps = nullptr);

}  // namespace psos
