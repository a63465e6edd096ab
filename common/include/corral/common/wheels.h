// SPDX-License-Identifier: Apache-2.0
/// @file wheels.h
/// A planar command to differential-drive wheel speeds (docs/MODEL.md §4.5): what every
/// vehicle of the model does with its command, the hunters' controllers and the world's
/// target behaviours alike, so it sits below both.
#pragma once

#include "corral/common/types.h"

namespace corral {

/// Section 4.5: planar velocity u of the control point (b ahead of the axle centre) to
/// wheel speeds: v = cos(theta) u_x + sin(theta) u_y, omega = (-sin u_x + cos u_y) / b,
/// v and omega clipped, then v_r = v + omega l / 2, v_l = v - omega l / 2 scaled together
/// into the wheel limit.
struct Wheels {
  double v_r_mps = 0;
  double v_l_mps = 0;
};
Wheels planar_to_wheels(const Vec2& u, double theta, double b_m, double wheel_base_m,
                        double v_max_mps, double omega_max_radps, double wheel_max_mps);
/// The same with cos(theta) and sin(theta) already at hand.
Wheels planar_to_wheels(const Vec2& u, double cos_theta, double sin_theta, double b_m,
                        double wheel_base_m, double v_max_mps, double omega_max_radps,
                        double wheel_max_mps);

}  // namespace corral
