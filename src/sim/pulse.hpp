// Crash pulses: tabular (CSV) or parametric (half-sine, trapezoid), scaled to a velocity change.
#pragma once

#include <filesystem>
#include <string>

#include "sim/model.hpp"

namespace psos {

/// How a pulse is brought to the requested velocity change.
enum class PulseScaling { kAmplitude, kTime };

/// Builds a decelerating half-sine a_x(t) = -A sin(pi t / T) on [0, T] with A = pi dv / (2 T).
Pulse make_half_sine_pulse(double delta_v_mps, double duration_s);
/// Trapezoid: linear rise over rise_s, plateau, linear fall over fall_s, total duration_s; the
/// plateau level follows from delta_v.
Pulse make_trapezoid_pulse(double delta_v_mps, double duration_s, double rise_s, double fall_s);
/// A tabular pulse (t_s, a_x in m/s^2, deceleration negative) scaled to delta_v_mps (if > 0).
Pulse make_table_pulse(Table ax_mps2, double delta_v_mps, PulseScaling scaling);

/// Velocity change of a tabular a_x history up to its last point (positive for a deceleration).
double pulse_delta_v(const Table& ax_mps2);

}  // namespace psos
