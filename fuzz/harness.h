// SPDX-License-Identifier: Apache-2.0
/// @file harness.h
/// What every corral fuzz target shares: CDR bytes to a generated sample with the
/// generated PubSubType (as a reader does, and never throwing, as bus::SafeType), the
/// scenario every handler runs against, and a check that traps (a finding) when false.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "corral.h"
#include "corral/scenario/loader.h"
#include "corralPubSubTypes.h"

namespace corral::fuzz {

template <class P, class T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  P type;
  eprosima::fastrtps::rtps::SerializedPayload_t pl(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(pl.data, data, size);
  pl.length = static_cast<std::uint32_t>(size);
  try {
    return type.deserialize(&pl, &out);
  } catch (...) {  // bus::SafeType refuses such a sample the same way
    return false;
  }
}

template <class P, class T>
std::vector<std::uint8_t> encode(T& m) {
  P type;
  eprosima::fastrtps::rtps::SerializedPayload_t pl(type.getSerializedSizeProvider(&m)());
  type.serialize(&m, &pl);
  return std::vector<std::uint8_t>(pl.data, pl.data + pl.length);
}

/// The scenario the handlers run against: the default (paper-5.2), with noise so that
/// the noisy paths are exercised too.
inline const Scenario& scenario() {
  static const Scenario s =
      scenario::load_default({scenario::parse_override("noise.position=0.01"),
                              scenario::parse_override("noise.heading=0.005")});
  return s;
}

/// A property that must hold: a finding (abort, with the sanitizers' report) when not.
inline void check(bool ok) {
  if (!ok) __builtin_trap();
}

inline bool finite(double x) {
  return std::isfinite(x);
}

}  // namespace corral::fuzz
