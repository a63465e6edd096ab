// SPDX-License-Identifier: Apache-2.0
/// @file kinematics.h
/// Differential-drive kinematics (docs/MODEL.md §1, paper Eq 2).
#pragma once

#include "corral/common/heading.h"
#include "corral/common/types.h"

namespace corral::world {

/// sinc(a) = sin(a) / a with sinc(0) = 1, accurate near 0 (Taylor below 1e-4).
double sinc(double a);

/// Exact arc for wheel speeds held over dt (zero-order hold), in the form that stays
/// accurate as omega -> 0:
///   x += v dt sinc(omega dt / 2) cos(theta + omega dt / 2), y likewise with sin,
///   theta += omega dt, with v = (v_r + v_l) / 2, omega = (v_r - v_l) / l.
/// `h` is cos and sin of p.theta as the world carries them, and is turned to the new
/// heading's (docs/MODEL-CHOICES.md, heading direction).
Pose integrate_arc(const Pose& p, CosSin& h, double v_r_mps, double v_l_mps, double wheel_base_m,
                   double dt_s);
/// The same step from libm's cos and sin of p.theta.
Pose integrate_arc(const Pose& p, double v_r_mps, double v_l_mps, double wheel_base_m, double dt_s);

}  // namespace corral::world
