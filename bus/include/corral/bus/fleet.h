// SPDX-License-Identifier: Apache-2.0
/// @file fleet.h
/// Graceful degradation (docs/FAULTS.md): the world's word on which hunters are lost or
/// have rejoined (corral/fleet), the deadline every periodic topic carries, whether a
/// process is gone, and the channel through which the world asks `corral launch` to kill
/// or start a process at a scenario event's tick.
#pragma once

#include <cstdint>
#include <string>

#include "corral.h"
#include "corral/bus/session.h"
#include "corral/common/scenario.h"

namespace corral::bus {

enum FleetKind : int { kFleetLost = 1, kFleetRejoined = 2 };

/// A FleetMsg as the event every process applies at its tick: lost -> kill, rejoined ->
/// revive (hunting-model.md section 2: a revived hunter starts with empty memory).
EventSpec fleet_event(const msg::FleetMsg& m);

/// The deadline (s) of the periodic topics (observations, commands, states, decisions),
/// the same on every writer and reader: 5 wall-clock ticks, at least 0.25 s; 0 (none) in
/// lockstep, where no tick has a wall-clock length.
double topic_deadline_s(const RunSettings& rs);

/// True when process `pid` no longer runs (gone or a zombie). On another host than this
/// one it cannot be told: false.
bool process_gone(int pid, const std::string& host);

/// The world's requests to `corral launch` (one line each on a pipe the launcher gave it,
/// `--supervisor-fd`): "kill vehicle ID" and "start vehicle ID TICK" (a fresh
/// `corral vehicle --id ID --rejoin-tick TICK`).
class SupervisorLink {
 public:
  explicit SupervisorLink(int fd) : fd_(fd) {}
  bool active() const { return fd_ >= 0; }
  bool kill_vehicle(int id);
  bool start_vehicle(int id, std::int64_t rejoin_tick);

 private:
  bool send(const std::string& line);
  int fd_;
};

}  // namespace corral::bus
