// SPDX-License-Identifier: Apache-2.0
/// @file rng.h
/// Counter-based randomness (docs/MODEL.md §7): every value is a pure function
/// of (scenario seed, stream, ids, tick), so the oracle and every separate process draw
/// the same numbers whatever the order of computation. SplitMix64 over a hash of the key.
#pragma once

#include <cstdint>
#include <string_view>

namespace corral::rng {

/// Stream names (section 7).
inline constexpr std::string_view kSearch = "search";
inline constexpr std::string_view kLoss = "loss";
inline constexpr std::string_view kJitter = "jitter";
inline constexpr std::string_view kNoise = "noise";
inline constexpr std::string_view kBatchJitter = "batch jitter";

/// SplitMix64 finaliser.
constexpr std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// A key: seed, stream and up to four integers (ids, tick, component).
struct Key {
  std::uint64_t h;
  Key(std::uint64_t seed, std::string_view stream) {
    std::uint64_t f = 0xcbf29ce484222325ULL;  // FNV-1a of the stream name
    for (unsigned char c : stream) f = (f ^ c) * 0x100000001b3ULL;
    h = mix(seed ^ mix(f));
  }
  Key& with(std::int64_t v) {
    h = mix(h ^ mix(static_cast<std::uint64_t>(v) + 0x632BE59BD9B4E019ULL));
    return *this;
  }
};

/// 64 random bits of a key.
inline std::uint64_t bits(Key k) {
  return mix(k.h);
}

/// Uniform in [0, 1) with 53 bits.
inline double uniform(Key k) {
  return static_cast<double>(bits(k) >> 11) * 0x1.0p-53;
}

/// Standard normal by Box-Muller from two uniforms of the key (components 0 and 1).
double normal(Key k);

}  // namespace corral::rng
