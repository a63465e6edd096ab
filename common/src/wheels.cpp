// SPDX-License-Identifier: Apache-2.0
#include "corral/common/wheels.h"

#include <algorithm>
#include <cmath>

namespace corral {

Wheels planar_to_wheels(const Vec2& u, double theta, double b_m, double wheel_base_m,
                        double v_max_mps, double omega_max_radps, double wheel_max_mps) {
  return planar_to_wheels(u, std::cos(theta), std::sin(theta), b_m, wheel_base_m, v_max_mps,
                          omega_max_radps, wheel_max_mps);
}

Wheels planar_to_wheels(const Vec2& u, double c, double s, double b_m, double wheel_base_m,
                        double v_max_mps, double omega_max_radps, double wheel_max_mps) {
  double v = c * u.x() + s * u.y();
  double omega = (-s * u.x() + c * u.y()) / b_m;
  v = std::clamp(v, -v_max_mps, v_max_mps);
  omega = std::clamp(omega, -omega_max_radps, omega_max_radps);
  Wheels w{v + 0.5 * omega * wheel_base_m, v - 0.5 * omega * wheel_base_m};
  limit_wheels(w.v_r_mps, w.v_l_mps, wheel_max_mps);
  return w;
}

}  // namespace corral
