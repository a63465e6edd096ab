// SPDX-License-Identifier: Apache-2.0
/// @file fleet_monitor.h
/// Graceful degradation (docs/FAULTS.md): when the world declares a hunter lost, and when
/// a hunter declared lost rejoins. Pure policy over what the world's shell reads off DDS
/// and the operating system; the shell turns each verdict into run-time events.
///
/// Lost: a hunter that has sent a command since it (re)joined and whose command topic is
/// unmatched (its participant's lease ended), whose writer is no longer alive (realtime:
/// DDS liveliness), or (lockstep) whose command is overdue while its process is gone. In
/// lockstep a slow machine never loses a hunter: only a gone process or an ended lease.
/// Rejoined: a hunter declared lost that announced itself ready again since, with its
/// observation and command topics matched; looked at only between ticks.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace corral::world {

/// What the world's shell knows of one hunter's link when the monitor asks.
struct HunterLink {
  bool matched = true;      ///< its observation and command topics are matched
  bool cmd_matched = true;  ///< its command topic is matched (false: its lease ended)
  bool alive = true;        ///< its command writer is alive (liveliness; realtime only)
  bool overdue = false;     ///< lockstep: its command for the tick is overdue
};

struct FleetChange {
  int id = 0;
  bool lost = true;  ///< false: rejoined
  std::string reason;
};

class FleetMonitor {
 public:
  FleetMonitor(const std::vector<int>& hunter_ids, bool lockstep);

  /// A command of hunter `id` came (it takes part: a loss can be declared from now on).
  void seen(int id);
  /// A ready status of hunter `id` came (after a loss: it wants to rejoin).
  void ready(int id);
  bool lost(int id) const;

  /// Verdicts now. `live(id)`: the hunter is live in the run's topology; `link(id)`: its
  /// link as the shell reads it; `gone(id)`: its process no longer runs (asked only in
  /// lockstep, only for a hunter that looks dead). `between_ticks`: a rejoin is possible.
  std::vector<FleetChange> check(bool between_ticks, const std::function<bool(int)>& live,
                                 const std::function<HunterLink(int)>& link,
                                 const std::function<bool(int)>& gone);

 private:
  struct State {
    int id;
    bool seen = false, lost = false, ready_since_loss = false;
  };
  State* find(int id);
  const State* find(int id) const;
  std::vector<State> hunters_;
  bool lockstep_;
};

}  // namespace corral::world
