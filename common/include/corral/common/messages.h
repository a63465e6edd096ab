// SPDX-License-Identifier: Apache-2.0
/// @file messages.h
/// What crosses between the world, the vehicles and the decision, as core types
/// (docs/MODEL.md §§2 and 8). The DDS processes translate IDL samples to and
/// from these; no generated type ever reaches an algorithm (style.md 6).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "corral/common/heading.h"
#include "corral/common/types.h"

namespace corral {

/// An obstacle as sensed: its centre at the observation's tick (never accumulated).
struct SensedObstacle {
  int index = 0;  ///< position in the scenario's obstacle list
  Vec2 center{0, 0};
  double radius_m = 0;
  Vec2 velocity_mps{0, 0};
};

/// Another vehicle within sensing range, for collision avoidance (the target has id 0).
struct SensedVehicle {
  int id = 0;
  Pose pose;
  double radius_m = 0;
};

/// A sighting of the target: position and its velocity over the last tick.
struct Sighting {
  Vec2 position{0, 0};
  Vec2 velocity_mps{0, 0};
};

/// What the world sends vehicle `id` at tick `tick` (section 2). Lists in id / scenario order.
struct Observation {
  std::int64_t tick = 0;
  int id = 0;
  Pose pose;  ///< own pose (with noise when set)
  /// cos and sin of pose.theta: the pair the world carries (docs/MODEL-CHOICES.md, heading
  /// direction), or libm's of the heading as sensed when heading noise is set. The
  /// control point and the wheel conversion use this pair, never cos(pose.theta) again. NaN
  /// until set, so an observation built without it cannot steer anything.
  CosSin heading{std::numeric_limits<double>::quiet_NaN(),
                 std::numeric_limits<double>::quiet_NaN()};
  Vec2 velocity_mps{0, 0};         ///< own velocity over the last tick, zero at tick 0
  std::optional<Sighting> target;  ///< when within sensing range (and line of sight)
  std::vector<SensedObstacle> obstacles;
  std::vector<SensedVehicle> vehicles;

  /// pose = p, with libm's cos and sin of p.theta as its heading pair (a pose from
  /// elsewhere than the world's carried state: tests, tools).
  void set_pose(const Pose& p) {
    pose = p;
    heading = cos_sin(p.theta);
  }
};

/// A hunter's target estimate: newest source tick wins, ties by lower origin id.
struct TargetEstimate {
  Vec2 position{0, 0};
  Vec2 velocity_mps{0, 0};
  std::int64_t source_tick = -1;
  int origin_id = 0;
};

/// True when `a` is newer than `b` under the rule of section 2.
inline bool newer(const TargetEstimate& a, const TargetEstimate& b) {
  if (a.source_tick != b.source_tick) return a.source_tick > b.source_tick;
  return a.origin_id < b.origin_id;
}

/// The team's search coverage as one hunter knows it (docs/MODEL.md §4.1): bit c of the
/// words is set when some hunter has sensed grid cell c whole during `epoch`. Merged by
/// epoch, then OR: a join, so any delay, loss, duplicate or order gives the same merge.
/// Empty with `controller.search: own_cells`.
struct CoverMap {
  std::int32_t epoch = 0;
  std::vector<std::uint64_t> words;
};

/// The state hunter `id` shares at tick `tick` with its out-neighbours and the decision.
struct SharedState {
  std::int64_t tick = 0;
  int id = 0;
  Pose pose;
  std::optional<TargetEstimate> estimate;
  std::optional<Vec2> xhat;  ///< error state (Eq 9); absent without estimate or slot
  CoverMap cover;            ///< cooperative search: the coverage it knows (section 4.1)
};

/// A vehicle's command for tick `tick`: wheel speeds and the planar command behind them.
struct WheelCommand {
  std::int64_t tick = 0;
  int id = 0;
  double v_r_mps = 0;
  double v_l_mps = 0;
  Vec2 u{0, 0};  ///< planar command after the final clip (m/s)
};

}  // namespace corral
