// SPDX-License-Identifier: Apache-2.0
/// @file command_inbox.h
/// The wheel commands the world holds for each vehicle, by tick, and the command it drives
/// each vehicle with at the end of a tick (docs/ARCHITECTURE.md "Realtime", docs/FAULTS.md):
/// the vehicle's command for the tick; in realtime, when that is missing, its last one
/// (for this tick), with the wheels zeroed once more than `max_missed` ticks in a row went
/// without; a command that comes after its tick is late. Lockstep takes a command only
/// once it is here (the world waits), or a zero command for a hunter that misses the tick.
/// Pure: the world process's shell feeds it what DDS delivered.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "corral/common/messages.h"

namespace corral::world {

/// A streak of ticks a vehicle's command was missing (realtime), for run.links.
struct CommandGap {
  std::int64_t from_tick = 0;
  std::int64_t until_tick = -1;  ///< -1: still missing at the end
};

class CommandInbox {
 public:
  /// `vehicles` by vehicle index (0: the target).
  CommandInbox(std::size_t vehicles, int max_missed);

  /// A command for vehicle index i (a later one for the same tick replaces it).
  void offer(std::size_t i, const WheelCommand& c) { pending_[i][c.tick] = c; }
  bool has(std::size_t i, std::int64_t k) const { return pending_[i].count(k) > 0; }

  /// The end of tick k for vehicle i: the command it is driven with. Its command for k
  /// when here; otherwise its last one for tick k, zeroed after max_missed ticks in a row
  /// (counted missing, and zeroed). Commands held for earlier ticks are dropped, late.
  const WheelCommand& take(std::size_t i, std::int64_t k);
  /// The end of tick k for vehicle i when it misses the tick: zero wheels.
  const WheelCommand& stop(std::size_t i, std::int64_t k);
  /// Vehicle i is gone (declared lost): nothing held, its last command zero.
  void reset(std::size_t i);

  long late() const { return late_; }
  long missing() const { return missing_; }
  long zeroed() const { return zeroed_; }
  /// Realtime: tick -> commands missing at its end.
  const std::map<std::int64_t, long>& missing_by_tick() const { return missing_at_; }
  /// Streaks of more than max_missed ticks without a command, per vehicle index.
  const std::vector<std::vector<CommandGap>>& gaps() const { return gaps_; }
  /// Closes the streaks still open at the run's end (until_tick -1).
  void close();

 private:
  void note_gap(std::size_t i, std::int64_t k, bool has_cmd);
  int max_missed_;
  std::vector<std::map<std::int64_t, WheelCommand>> pending_;
  std::vector<WheelCommand> last_, now_;
  std::vector<int> missed_;
  std::vector<std::int64_t> gap_from_;
  std::vector<std::vector<CommandGap>> gaps_;
  std::map<std::int64_t, long> missing_at_;
  long late_ = 0, missing_ = 0, zeroed_ = 0;
};

}  // namespace corral::world
