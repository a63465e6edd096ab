// SPDX-License-Identifier: Apache-2.0
/// @file types.h
/// Basic types and the tick arithmetic of docs/MODEL.md §0.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

namespace corral {

using Vec2 = Eigen::Vector2d;

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.141592653589793;

/// Id of the target vehicle (docs/MODEL.md §1).
inline constexpr int kTargetId = 0;

/// Pose of a vehicle's axle centre: x, y in m, theta in rad wrapped to (-pi, pi].
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  Vec2 position() const { return Vec2(x, y); }
};

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  if (a > -kPi && a <= kPi) return a;
  double r = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

/// Whole ticks of a duration (section 0): ceil(D / dt - 1e-9), never negative.
inline std::int64_t ticks(double duration_s, double dt_s) {
  const double q = std::ceil(duration_s / dt_s - 1e-9);
  return q <= 0.0 ? 0 : static_cast<std::int64_t>(q);
}

/// Ticks of a link delay (section 2): max(1, ticks(tau)), so a zero delay is "next tick".
inline std::int64_t delay_ticks(double delay_s, double dt_s) {
  const std::int64_t t = ticks(delay_s, dt_s);
  return t < 1 ? 1 : t;
}

/// Limits the norm of v to at most max_norm (section 4 "clip").
inline Vec2 clip_norm(const Vec2& v, double max_norm) {
  const double n = v.norm();
  if (n > max_norm && n > 0.0) return v * (max_norm / n);
  return v;
}

/// 2-D cross product a x b.
inline double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace corral

namespace corral {

/// Scales both wheel speeds down together so neither exceeds `max_mps`, keeping the
/// curvature (docs/MODEL.md §1). NaN never passes: a non-finite command stops.
inline void limit_wheels(double& v_r, double& v_l, double max_mps) {
  if (!std::isfinite(v_r) || !std::isfinite(v_l)) {
    v_r = 0.0;
    v_l = 0.0;
    return;
  }
  // Both finite here, so the plain comparison is std::fmax without its libm call.
  const double a_r = std::fabs(v_r), a_l = std::fabs(v_l);
  const double m = a_r < a_l ? a_l : a_r;
  if (m > max_mps) {
    const double s = max_mps / m;
    v_r *= s;
    v_l *= s;
  }
}

}  // namespace corral
