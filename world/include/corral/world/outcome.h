// SPDX-License-Identifier: Apache-2.0
/// @file outcome.h
/// Outcome rules and run metrics (docs/MODEL.md §5): the capture condition,
/// the hold, collision events, path length, control effort, clearance, stage time.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/common/topology.h"
#include "corral/world/world.h"

namespace corral::world {

/// True when every hunter in `hunters` is within R_c +- tolerance of the target and the
/// target lies strictly inside their convex hull (largest angular gap below pi). Needs
/// at least three hunters.
bool capture_condition(const Vec2& target, const std::vector<Vec2>& hunters, double radius_m,
                       double tolerance_m);

/// Largest angular gap (rad) between consecutive bearings of `points` around `centre`.
double largest_angular_gap(const Vec2& centre, const std::vector<Vec2>& points);

struct CollisionEvent {
  std::int64_t tick = 0;
  int hunter = 0;  ///< the hunter involved
  int other = 0;   ///< another vehicle id (0: the target) or, with obstacle, its index
  bool obstacle = false;
};

struct Outcome {
  bool captured = false;
  std::optional<std::int64_t> capture_tick;  ///< k_c
  /// The first tick at which a live hunter sensed the target (section 5).
  std::optional<std::int64_t> first_sighting_tick;
  std::int64_t end_tick = 0;  ///< k_end
  std::int64_t collisions = 0;
  std::vector<CollisionEvent> collision_events;
  std::optional<double> min_clearance_m;
  std::map<int, double> path_length_m;
  double control_effort = 0.0;                  ///< sum |u|^2 dt over hunters and ticks
  std::array<double, 3> stage_time_s{0, 0, 0};  ///< search, approach, hunt
  double consensus_disagreement = 0.0;          ///< Eq 13 integrand summed dt
  std::vector<int> lost;                        ///< killed or cut off at the end
  bool interrupted = false;
  std::int64_t ticks() const { return end_tick + 1; }
};

/// Follows a run tick by tick. The world process and the oracle feed it the same
/// values in the same order.
class OutcomeTracker {
 public:
  explicit OutcomeTracker(const Scenario& s);

  /// Section 8 step 1 at the world's current tick: collisions, clearance, path length
  /// and the capture hold. Returns true when the run ends at this tick.
  bool evaluate(const World& w);

  /// Metrics of the commands of tick k (hunters only): control effort, and the stage
  /// that steered the tick (0 search, 1 approach, 2 hunt).
  void add_commands(const std::vector<WheelCommand>& hunter_cmds, int stage);

  /// Eq 13 term of one tick: w_p^2 sum_i |sum_j a_ij (xhat_i - xhat_j)|^2 dt, computed
  /// by the caller from ground truth; just accumulated here.
  void add_disagreement(double value) { out_.consensus_disagreement += value; }

  /// Final bookkeeping: path lengths and the lost hunters.
  void finish(const World& w, const std::vector<int>& lost);

  const Outcome& outcome() const { return out_; }
  Outcome& outcome() { return out_; }
  bool done() const { return done_; }

 private:
  /// capture_condition() on the tracker's squared-distance band.
  bool capture_now(const Vec2& target, const std::vector<Vec2>& hunters) const;

  Scenario s_;
  std::int64_t hold_ticks_;
  std::int64_t last_tick_;
  std::int64_t held_ = 0;
  bool done_ = false;
  Outcome out_;
  std::array<std::int64_t, 3> stage_ticks_{0, 0, 0};
  std::vector<char> contact_;  // pair contact at the previous tick
  std::vector<Vec2> scratch_;
  std::vector<Vec2> centres_;  // obstacle centres at the evaluated tick
  // Squared-length forms of the distance tests (length_bound.h): the same answers
  // without a square root.
  double capture_lo_sq_ = 0.0;      // d < R_c - tolerance  <=>  squared < this
  double capture_hi_sq_ = 0.0;      // d > R_c + tolerance  <=>  squared > this
  std::vector<double> contact_sq_;  // per vehicle pair: d < r_i + r_j  <=>  squared < this
  std::vector<double> path_m_;      // by vehicle index
};

}  // namespace corral::world
