// SPDX-License-Identifier: Apache-2.0
/// @file heading.h
/// cos and sin of a heading. The world carries the pair of every vehicle's heading with
/// its pose: the arc step turns it by angle sums (plain IEEE operations, no libm call per
/// tick), the observation hands it on, and the hunter's control point, its wheel
/// conversion, the target's and the consensus metric read it there
/// (docs/MODEL-CHOICES.md, "heading direction"). cos_sin() is libm's pair of an angle, for
/// where a heading starts or is sensed with noise.
#pragma once

#include <cmath>

namespace corral {

struct CosSin {
  double c = 1.0;
  double s = 0.0;
};

/// {std::cos(a), std::sin(a)} (one sincos call: both from the same argument).
inline CosSin cos_sin(double a) {
  return CosSin{std::cos(a), std::sin(a)};
}

}  // namespace corral
