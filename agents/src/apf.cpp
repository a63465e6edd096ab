// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/apf.h"

#include <algorithm>
#include <cmath>

namespace corral::agents {

Vec2 attraction(const Vec2& xi, const Vec2& goal, double phi, double d_goal_m, bool threshold) {
  const Vec2 e = goal - xi;
  if (!threshold) return phi * e;
  const double d = e.norm();
  if (d <= d_goal_m) return phi * e;
  return (phi * d_goal_m / d) * e;  // Eq 3, linear potential beyond d_G*
}

double safety_distance(double R_o, double R_u, double delta, double k_v, double k_eta, double v_max,
                       const Vec2& v_rel, const Vec2& to_obstacle, bool variable) {
  const double base = R_o + R_u + delta;
  if (!variable) return base;
  const double closing = v_rel.dot(to_obstacle);  // Vrel: closing speed
  if (!(closing > 0.0)) return base;              // eta outside [0, pi/2)
  const double cos_eta = closing / v_rel.norm();  // eta: angle of v_rel to the obstacle
  return base + k_v * closing + k_eta * cos_eta * std::min(1.0, closing / v_max);
}

double repulsion_gradient(double d, double d_min, double mu, double c) {
  // 1 - e^{-x} = -expm1(-x) keeps precision as d -> d_min.
  const double den = -std::expm1(-(d - d_min) / c);
  return (mu / c) * std::exp(-d / c) / (den * den);
}

double obstacle_repulsion(double d, double d_min, double R_safe, double mu, double c) {
  if (d <= d_min) return kForceMax;
  if (d >= R_safe) return 0.0;
  const double f = repulsion_gradient(d, d_min, mu, c) - repulsion_gradient(R_safe, d_min, mu, c);
  return std::min(kForceMax, std::max(0.0, f));
}

double vehicle_repulsion(double gap_m, double gap_safe_m, double k) {
  if (gap_m <= 0.0) return kForceMax;
  if (gap_m >= gap_safe_m) return 0.0;
  const double a = 1.0 / gap_m - 1.0 / gap_safe_m;
  return std::min(kForceMax, k * a * a / (gap_m * gap_m));
}

}  // namespace corral::agents
