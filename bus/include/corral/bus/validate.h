// SPDX-License-Identifier: Apache-2.0
/// @file validate.h
/// What every handler checks before it uses a sample taken from DDS (issue 7, part 2):
/// finite numbers, known ids, sane ranges, a sender field that matches the topic's key,
/// ticks within the run and increasing per sender. A bad sample is dropped and counted,
/// never used. Pure: these functions see the converted core structs (bus/convert.h),
/// no DDS type, so that unit tests and the fuzz targets (fuzz/) call them directly.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/decision/decision.h"

namespace corral::bus {

/// Why a sample was dropped.
enum class Drop : int {
  ok = 0,
  non_finite,    ///< a NaN or an infinity where a number must be finite
  unknown_id,    ///< an id that is not in the scenario
  wrong_sender,  ///< the sender field is not the hunter of the topic's key
  bad_tick,      ///< a tick outside [0, ticks(duration) + 1]
  old_tick,      ///< not newer than the last sample accepted from that sender
  out_of_range,  ///< a number beyond what any run of this scenario can produce
  malformed,     ///< inconsistent lengths, duplicate ids, an unknown stage
};
inline constexpr int kDropKinds = 8;
const char* to_string(Drop d);

/// What a receiver knows of the run: the scenario's ids and its physical bounds.
class SampleRules {
 public:
  explicit SampleRules(const Scenario& s);

  bool is_hunter(int id) const;
  bool is_vehicle(int id) const { return id == kTargetId || is_hunter(id); }
  std::int64_t max_tick() const { return max_tick_; }
  /// Largest |x| or |y| any body or obstacle centre can reach during the run (m).
  double max_coord() const { return max_coord_; }

  /// The world's observation for vehicle `topic_id` (the key of corral/obs/<id>).
  Drop observation(const Observation& o, int topic_id) const;
  /// A wheel command on corral/cmd/<topic_id>.
  Drop command(const WheelCommand& c, int topic_id) const;
  /// A shared state on corral/state/<topic_id>.
  Drop state(const SharedState& st, int topic_id) const;
  /// A decision output (raw_stage: the stage octet as sent, before conversion).
  Drop decision(const decision::DecisionOutput& d, int raw_stage) const;

 private:
  bool pose_ok(const Pose& p) const;
  bool vec_ok(const Vec2& v, double bound) const;
  /// An observation's heading pair is cos and sin of its theta, to within rounding drift.
  static bool heading_matches(double theta, const CosSin& h);
  Drop tick_ok(std::int64_t k) const;
  std::vector<int> hunters_;  // sorted
  std::int64_t max_tick_ = 0;
  double max_coord_ = 0;
  double max_speed_ = 0;  // any speed a sample may carry (m/s), generous
  double max_radius_ = 0;
  int obstacles_ = 0;
};

/// The newest tick accepted per sender: a sample not newer is a replay or a duplicate.
class TickGate {
 public:
  /// True (and remembered) when `tick` is newer than the last accepted from `sender`.
  bool accept(int sender, std::int64_t tick);
  /// Forgets a sender (a restarted process may start again at any later tick).
  void reset(int sender) { last_.erase(sender); }

 private:
  std::map<int, std::int64_t> last_;
};

/// Drops counted by source (a topic name) and reason.
class DropCounts {
 public:
  void add(const std::string& source, Drop why);
  long total() const { return total_; }
  /// {"total": N, "by_reason": {...}, "by_source": {source: {reason: n}}}, as JSON text.
  std::string json() const;

 private:
  std::map<std::string, std::array<long, kDropKinds>> by_source_;
  long total_ = 0;
};

}  // namespace corral::bus
