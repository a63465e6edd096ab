// SPDX-License-Identifier: Apache-2.0
/// @file length_bound.h
/// Comparing a length with a bound without taking the square root, exactly.
///
/// A length is computed as fl(sqrt(q)) from its squared length q (Eigen's norm() is
/// std::sqrt(squaredNorm())). Correctly rounded sqrt is monotone, and so is any chain of
/// correctly rounded subtractions of constants applied to it, so a predicate such as
/// fl(sqrt(q)) > m holds exactly for the q from one threshold double on. The thresholds
/// below are found by bisection over the doubles themselves, and then
///   fl(sqrt(q)) >  m   <=>   q >  sq_at_most(m)
///   fl(sqrt(q)) <  m   <=>   q <  sq_at_least(m)
/// for every q a squaredNorm() can give (+0 to +inf, or NaN: then both sides are false),
/// which is not true of q > m * m. The hot comparisons of the simulation (sensing range,
/// contact, keep-out, clipping) then skip a square root whose latency stalls the branch
/// that depends on it.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace corral {

namespace length_bound_detail {

inline double from_bits(std::uint64_t bits) {
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

inline std::uint64_t to_bits(double d) {
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  return bits;
}

}  // namespace length_bound_detail

/// The smallest q in [+0, +inf] for which `holds(q)` is true, given that `holds` is
/// monotone there (false, then true); NaN when it never holds. `guess` (near the answer,
/// or anything) only shortens the search: a bracket around it is used when it is one.
template <class Holds>
double first_holding(Holds holds, double guess) {
  using namespace length_bound_detail;
  constexpr std::uint64_t kInfBits = 0x7FF0000000000000ULL;  // the bits of +inf
  // Non-negative doubles are ordered as their bit patterns: bisect on those, keeping
  // !holds below lo and holds(hi).
  std::uint64_t lo = 0, hi = kInfBits;
  if (std::isfinite(guess) && guess > 0.0) {
    const std::uint64_t a = to_bits(guess * (1.0 - 1e-9)), b = to_bits(guess * (1.0 + 1e-9));
    if (!holds(from_bits(a)) && holds(from_bits(b))) {
      lo = a + 1;
      hi = b;
    }
  }
  if (hi == kInfBits && !holds(from_bits(kInfBits)))
    return std::numeric_limits<double>::quiet_NaN();
  while (lo < hi) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (holds(from_bits(mid)))
      hi = mid;
    else
      lo = mid + 1;
  }
  return from_bits(lo);
}

namespace length_bound_detail {

inline double sq_at_least_uncached(double m) {
  if (std::isnan(m)) return m;  // sqrt(q) < NaN is never true, nor is q < NaN
  return first_holding([m](double q) { return std::sqrt(q) >= m; }, m * m);
}

inline double sq_at_most_uncached(double m) {
  if (std::isnan(m)) return m;  // sqrt(q) > NaN is never true, nor is q > NaN
  const double first_above = first_holding([m](double q) { return std::sqrt(q) > m; }, m * m);
  if (std::isnan(first_above)) return std::numeric_limits<double>::infinity();  // never above
  if (first_above == 0.0) return -std::numeric_limits<double>::infinity();      // always above
  return from_bits(to_bits(first_above) - 1);
}

/// The thresholds of the few bounds a run uses (radii, ranges, speed limits), remembered
/// per thread: every run of a batch asks for the same ones.
template <double (*Compute)(double)>
double memoised(double m) {
  struct Entry {
    std::uint64_t bits = 0;
    bool used = false;
    double value = 0.0;
  };
  thread_local Entry memo[16];
  const std::uint64_t bits = to_bits(m);
  Entry& e = memo[(bits * 0x9E3779B97F4A7C15ULL) >> 60];
  if (!e.used || e.bits != bits) e = {bits, true, Compute(m)};
  return e.value;
}

}  // namespace length_bound_detail

/// The smallest q with fl(sqrt(q)) >= m: sqrt(q) < m exactly when q < it.
inline double sq_at_least(double m) {
  return length_bound_detail::memoised<length_bound_detail::sq_at_least_uncached>(m);
}

/// The largest q with fl(sqrt(q)) <= m: sqrt(q) > m exactly when q > it.
inline double sq_at_most(double m) {
  return length_bound_detail::memoised<length_bound_detail::sq_at_most_uncached>(m);
}

}  // namespace corral
