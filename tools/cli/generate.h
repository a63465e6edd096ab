// SPDX-License-Identifier: Apache-2.0
/// @file generate.h
/// `corral scenario generate`, pure: the options in, the scenario text out (the rules:
/// docs/MODEL-CHOICES.md "Generated scenarios"). Two layouts:
/// - the ring layout (no study option given): hunters spread around the target at the
///   origin, a few obstacles clear of the capture ring; the file of earlier versions;
/// - the study layout (any of --arena, --density, --target, --target-placement, --spread):
///   a square arena, hunters at its corners, at random or in a cluster, the target near a
///   hunter or out of every hunter's sensing range, static, wandering or evasive, and
///   round obstacles covering a given fraction of the arena, every free point reachable.
/// The same options give the same text (the counter-based rng, keyed by --seed).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace corral::cli {

/// Options that cannot give a scenario: the message names the option.
struct GenerateError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct GenArgs {
  int hunters = 4;
  std::optional<int> obstacles;  ///< ring layout default 2; study layout: --density instead
  std::uint64_t seed = 1;
  double dt = 0.05;
  std::optional<double> target_speed;  ///< default 0.05 m/s (ring), 0.3 m/s (study, moving)
  std::string clock = "realtime";
  std::optional<double> duration_s;  ///< default by the layout's rule
  // The study layout.
  std::optional<double> density_pct;  ///< obstacle area, % of the arena (0..10)
  std::string placement;              ///< near | far ("" : near)
  std::string target;                 ///< static | random | evasive ("" : static)
  std::string spread;                 ///< corners | random | cluster ("" : corners)
  std::optional<double> arena_m;      ///< side of the square arena ("" : 24 m)

  bool study() const {
    return density_pct || !placement.empty() || !target.empty() || !spread.empty() || arena_m;
  }
};

/// The scenario text of `g` (YAML, with a header naming the command that makes it).
/// @throws GenerateError naming the option when no scenario fits the options.
std::string generate(const GenArgs& g);

/// The options of `corral scenario generate` that give exactly this text, every one
/// spelled out (e.g. {"--hunters", "4", "--arena", "24", ...}).
std::vector<std::string> generate_args(const GenArgs& g);

/// The study layout's defaults and limits.
inline constexpr double kStudyArena_m = 24.0;
inline constexpr double kStudyTargetSpeed_mps = 0.3;
inline constexpr double kObstacleRadiusMin_m = 0.3;
inline constexpr double kObstacleRadiusMax_m = 0.8;
/// Smallest gap between two obstacles' surfaces, and between an obstacle and a wall:
/// a vehicle's diameter and 0.5 m, so that every free point is reachable.
double study_passage_m();

}  // namespace corral::cli
