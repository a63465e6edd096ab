// SPDX-License-Identifier: Apache-2.0
#include "corral/world/kinematics.h"

#include <cmath>

#include "corral/common/heading.h"

namespace corral::world {

double sinc(double a) {
  // Below 1e-4 the Taylor series 1 - a^2/6 + a^4/120 is exact to double precision
  // (the next term, a^6/5040, is below 2e-28).
  if (std::fabs(a) < 1e-4) {
    const double a2 = a * a;
    return 1.0 - a2 / 6.0 + a2 * a2 / 120.0;
  }
  return std::sin(a) / a;
}

Pose integrate_arc(const Pose& p, double v_r_mps, double v_l_mps, double wheel_base_m,
                   double dt_s) {
  const double v = 0.5 * (v_r_mps + v_l_mps);           // Eq 2
  const double omega = (v_r_mps - v_l_mps) / wheel_base_m;  // Eq 2
  const double half = 0.5 * omega * dt_s;
  // From the memo (heading.h): a vehicle that keeps its heading (the target driving
  // straight, half rounding away) asks for the same angle every tick.
  const CosSin heading = cos_sin(p.theta + half);
  const double c = heading.c, s = heading.s;
  const double chord = v * dt_s * sinc(half);
  Pose q;
  q.x = p.x + chord * c;
  q.y = p.y + chord * s;
  q.theta = wrap_angle(p.theta + omega * dt_s);
  return q;
}

}  // namespace corral::world
