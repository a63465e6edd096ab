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

namespace {

/// sin(a) / a and cos(a) for |a| <= kSmallHalf by their Taylor series to the a^12 term,
/// in Horner form (fixed order, no contraction: the same bits on every machine). At the
/// bound the first term left out is below 3e-22 relative, far under half an ulp, so both
/// are as accurate as libm's (within an ulp, see kinematics_test).
constexpr double kSmallHalf = 0.125;

inline void small_sinc_cos(double a, double& sinc_a, double& cos_a) {
  const double a2 = a * a;
  sinc_a =
      1.0 +
      a2 * (-1.0 / 6.0 +
            a2 * (1.0 / 120.0 +
                  a2 * (-1.0 / 5040.0 + a2 * (1.0 / 362880.0 + a2 * (-1.0 / 39916800.0 +
                                                                     a2 * (1.0 / 6227020800.0))))));
  cos_a = 1.0 + a2 * (-0.5 + a2 * (1.0 / 24.0 +
                                   a2 * (-1.0 / 720.0 +
                                         a2 * (1.0 / 40320.0 + a2 * (-1.0 / 3628800.0 +
                                                                     a2 * (1.0 / 479001600.0))))));
}

}  // namespace

Pose integrate_arc(const Pose& p, double v_r_mps, double v_l_mps, double wheel_base_m,
                   double dt_s) {
  CosSin h = cos_sin(p.theta);
  return integrate_arc(p, h, v_r_mps, v_l_mps, wheel_base_m, dt_s);
}

Pose integrate_arc(const Pose& p, CosSin& h, double v_r_mps, double v_l_mps, double wheel_base_m,
                   double dt_s) {
  const double v = 0.5 * (v_r_mps + v_l_mps);               // Eq 2
  const double omega = (v_r_mps - v_l_mps) / wheel_base_m;  // Eq 2
  const double half = 0.5 * omega * dt_s;
  Pose q;
  q.theta = wrap_angle(p.theta + omega * dt_s);
  double c, s, sinc_half;
  if (std::fabs(half) <= kSmallHalf) {
    // The usual step (|omega dt / 2| is at most omega_max dt / 2): cos and sin of
    // theta + half by the angle sum from the carried pair of theta and a short series for
    // the half angle, and the new heading's pair by the same turn once more. No
    // trigonometric call. (docs/MODEL-CHOICES.md: arc step, heading direction.)
    double cos_half;
    small_sinc_cos(half, sinc_half, cos_half);
    const double sin_half = half * sinc_half;
    c = h.c * cos_half - h.s * sin_half;
    s = h.s * cos_half + h.c * sin_half;
    h = CosSin{c * cos_half - s * sin_half, s * cos_half + c * sin_half};
  } else {
    // A turn beyond 0.125 rad in one tick (not with the shipped limits): libm's cos and
    // sin of theta + half, and the new heading's pair from libm too.
    const CosSin mid = cos_sin(p.theta + half);
    c = mid.c;
    s = mid.s;
    sinc_half = sinc(half);
    h = cos_sin(q.theta);
  }
  const double chord = v * dt_s * sinc_half;
  q.x = p.x + chord * c;
  q.y = p.y + chord * s;
  return q;
}

}  // namespace corral::world
