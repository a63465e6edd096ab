// SPDX-License-Identifier: Apache-2.0
/// @file heading.h
/// cos and sin of a heading, memoised. Within one tick the same heading is asked for more
/// than once (a hunter's control point from its observed pose, the consensus metric from
/// the true pose, which are the same bits without heading noise), and a sincos costs as
/// much as the rest of a control point. The memo is keyed by the angle's bits and holds
/// what std::cos and std::sin returned for them, so it changes no result.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace corral {

struct CosSin {
  double c = 1.0;
  double s = 0.0;
};

/// {std::cos(a), std::sin(a)}, from a small per-thread memo when `a` was seen recently.
inline CosSin cos_sin(double a) {
  // c and s apart: stored next to each other, the compiler would copy the pair that
  // sincos has just written with one 16-byte load, which waits for both stores to land.
  struct Entry {
    double c = 1.0;
    std::uint64_t bits = 0;
    double s = 0.0;
    bool used = false;
  };
  // Direct-mapped: 256 entries (8 KB per thread), so that the few headings of a tick
  // seldom share an entry. With 64, lookups of headings already computed that tick missed
  // 0.7 times per tick of the default scenario's randomized trials (callgrind), each
  // paying a sincos again; with 256, 0.17 times.
  constexpr int kLog2Entries = 8;
  thread_local Entry memo[1 << kLog2Entries];
  std::uint64_t bits;
  std::memcpy(&bits, &a, sizeof bits);
  Entry& e = memo[(bits * 0x9E3779B97F4A7C15ULL) >> (64 - kLog2Entries)];
  if (!e.used || e.bits != bits) {
    // Both from one argument, as at every call site this replaces: the compiler makes
    // them one sincos call.
    e.c = std::cos(a);
    e.s = std::sin(a);
    e.bits = bits;
    e.used = true;
  }
  return CosSin{e.c, e.s};
}

}  // namespace corral
