// SPDX-License-Identifier: Apache-2.0
/// @file apf.h
/// The equations of the improved artificial potential field (docs/MODEL.md §4.2-4.5,
/// paper Eq 3-7, 15), as pure functions so that each can be tested by hand.
#pragma once

#include "corral/common/types.h"
#include "corral/common/wheels.h"

namespace corral::agents {

/// Repulsion cap F_max (section 4.4).
inline constexpr double kForceMax = 10.0;

/// Eq 3 (gradient of the attractive potential), from the control point `xi` to `goal`:
/// phi (goal - xi) within d_goal, phi d_goal (goal - xi) / d beyond when `threshold`;
/// without the threshold (classic APF) always phi (goal - xi).
Vec2 attraction(const Vec2& xi, const Vec2& goal, double phi, double d_goal_m, bool threshold);

/// Eq 4, variable safety distance. `v_rel` is the hunter's velocity relative to the
/// obstacle, `to_obstacle` the unit vector from hunter to obstacle. With `variable`
/// false (classic APF) the fixed R_o + R_u + delta.
double safety_distance(double R_o, double R_u, double delta, double k_v, double k_eta, double v_max,
                       const Vec2& v_rel, const Vec2& to_obstacle, bool variable);

/// f(d) of section 4.4: the magnitude of the gradient of Eq 5's potential,
/// (mu / c) e^{-d/c} / (1 - e^{-(d - d_min)/c})^2, in a form that cannot overflow.
double repulsion_gradient(double d, double d_min, double mu, double c);

/// |F| of section 4.4: F_max at contact (d <= d_min), min(F_max, max(0, f(d) - f(R_safe)))
/// for d_min < d < R_safe, 0 beyond.
double obstacle_repulsion(double d, double d_min, double R_safe, double mu, double c);

/// Eq 7 (first line) on the gap g between two bodies: F_max at contact,
/// min(F_max, k (1/g - 1/g_safe)^2 / g^2) for 0 < g < g_safe, 0 beyond.
double vehicle_repulsion(double gap_m, double gap_safe_m, double k);

/// Section 4.5, in common (the plant's target uses it too): planar command to wheels.
using corral::planar_to_wheels;
using corral::Wheels;

}  // namespace corral::agents
