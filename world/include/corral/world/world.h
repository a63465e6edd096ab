// SPDX-License-Identifier: Apache-2.0
/// @file world.h
/// Ground truth: every vehicle's pose, the obstacles, integration and the observation
/// function (docs/MODEL.md §§1, 2, 8). Pure: the oracle and the world process
/// call the same functions.
#pragma once

#include <cstdint>
#include <vector>

#include "corral/common/heading.h"
#include "corral/common/id_index.h"
#include "corral/common/messages.h"
#include "corral/common/scenario.h"

namespace corral::world {

struct Vehicle {
  int id = 0;  ///< 0: the target
  Pose pose;   ///< at the current tick
  Pose prev;   ///< at the tick before (== pose at tick 0)
  /// cos and sin of pose.theta, carried: libm's at the start, then turned by each arc
  /// step's angle sums (docs/MODEL-CHOICES.md, heading direction). Hunters and the target
  /// get it in their observation; it is part of the state a run reproduces.
  CosSin heading;
  bool live = true;
  double radius_m = 0.18;
};

class World {
 public:
  /// Vehicles in id order: the target (id 0) first, then the hunters by id.
  explicit World(const Scenario& s);

  const Scenario& scenario() const { return s_; }
  std::int64_t tick() const { return tick_; }
  const std::vector<Vehicle>& vehicles() const { return vehicles_; }
  /// Index into vehicles() of a vehicle id, or -1.
  int index_of(int id) const { return index_of_.find(id); }

  /// Centre of obstacle `i` at tick k: centre + k dt velocity (never accumulated).
  Vec2 obstacle_center(std::size_t i, std::int64_t k) const;

  /// kill: the hunter stops where it is (its body stays); revive: it moves again.
  void apply_event(const EventSpec& e);

  /// The observation of vehicle `id` at the current tick (section 2), into `out` (its
  /// vectors are reused, so a steady run allocates nothing).
  void observe(int id, Observation& out) const;
  /// Only the vehicle's own part of its observation (tick, id, pose and velocity, noise
  /// included, drawn as in observe); no target, vehicles or obstacles. For a vehicle that
  /// reads nothing else (TargetBehaviour::senses_surroundings() false): the same numbers.
  void observe_self(int id, Observation& out) const;

  /// Integrates every vehicle from tick k to k+1 with the wheel speeds held over the
  /// tick (section 8 step 4). `cmds` is indexed like vehicles(); dead vehicles and
  /// missing commands (nullptr) do not move. Commands are limited to the wheel limit,
  /// then executed with wheel noise when set.
  void step(const std::vector<const WheelCommand*>& cmds);

  /// True when some live hunter senses the target now, by the rule its observation uses
  /// (range, and line of sight when on; noise does not hide a sighting).
  bool target_sighted() const;

 private:
  bool line_of_sight(const Vec2& a, const Vec2& b) const;
  double noise(int observer, int subject, int component, double sigma) const;

  void update_centres();
  void observe_own(const Vehicle& me, Observation& out) const;
  void observe_vehicles_noisy(const Vehicle& me, Observation& out) const;
  void observe_obstacles(const Vehicle& me, Observation& out) const;

  Scenario s_;
  std::int64_t tick_ = 0;
  std::vector<Vehicle> vehicles_;
  IdIndex index_of_;           // id -> index
  double inv_dt_ = 0.0;        // 1 / dt, for the velocities over the last tick
  std::vector<Vec2> centres_;  // obstacle_center(i, tick_), once per tick for every observer
  // Squared-length forms of the observation's range tests (length_bound.h): the same
  // answers without a square root.
  double range_sq_ = 0.0;          // |q - p| > sensing_range  <=>  squared > range_sq_
  std::vector<double> detect_sq_;  // per obstacle, likewise for detection_radius
};

/// True when every number of the world's state is finite: each vehicle's pose, pose of
/// the tick before and carried heading, and the obstacles' centres of the current tick.
/// A scenario within the schema's ranges should never make one non-finite; a run that
/// does anyway must stop as a named run-time fault (exit 3) rather than go on with NaN
/// (issue 16: the oracle once ran to the end on NaN while a distributed run stalled).
/// Meant for the oracle's and the world process's loops, once per tick after step():
/// O(vehicles + obstacles), no allocation.
bool all_finite(const World& w);

}  // namespace corral::world
