// SPDX-License-Identifier: Apache-2.0
#include "corral/common/rng.h"

#include <cmath>

namespace corral::rng {

double normal(Key k) {
  Key k1 = k;
  Key k2 = k;
  // u1 in (0, 1] so the log is finite.
  const double u1 = 1.0 - uniform(k1.with(0x51));
  const double u2 = uniform(k2.with(0x52));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace corral::rng
