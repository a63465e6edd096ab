// SPDX-License-Identifier: Apache-2.0
/// @file fleet.h
/// Graceful degradation (docs/FAULTS.md): the world's word on which hunters are lost or
/// have rejoined (corral/fleet), the deadline every periodic topic carries, whether a
/// process is gone, and the channel through which the world asks `corral launch` to kill
/// or start a process at a scenario event's tick.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/common/scenario.h"

namespace corral::bus {

enum FleetKind : int { kFleetLost = 1, kFleetRejoined = 2 };

/// A FleetMsg as the event every process applies at its tick: lost -> kill, rejoined ->
/// revive (docs/MODEL.md §2: a revived hunter starts with empty memory).
EventSpec fleet_event(const msg::FleetMsg& m);

/// Moves the FleetMsgs that `r` has received into `out` (cleared first), dropping and
/// counting in `drops` those SampleRules::fleet refuses (unknown hunter, unknown kind, a
/// tick that goes back).
void take_fleet(Reader<msg::FleetMsg>& r, const SampleRules& rules, DropCounts& drops,
                std::vector<msg::FleetMsg>& out);

/// The deadline (s) of the periodic topics (observations, commands, states, decisions),
/// the same on every writer and reader: 5 wall-clock ticks, at least 0.25 s; 0 (none) in
/// lockstep, where no tick has a wall-clock length.
double topic_deadline_s(const RunSettings& rs);

/// The QoS of a per-tick topic (observations, commands, states, decisions, contract
/// packets, truth) in a run: durable, `depth` deep, with the deadline above and, in
/// realtime only, liveliness. In lockstep a sample is waited for anyway and a dead
/// process is the world's to declare (its pid gone, or its participant's lease): the
/// liveliness bookkeeping of every sample (a timer restarted on both sides) would only
/// cost (docs/FAULTS.md).
TopicQos tick_topic_qos(const RunSettings& rs, int depth);

/// The QoS of an observer's reader (recorder, viewer) of a per-tick topic: no deadline,
/// no liveliness asked for, so that it matches the writers of either clock mode.
inline TopicQos observer_qos(int depth) {
  return {true, depth, 0.0, false};
}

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

/// The writers of a process's inputs that went silent (DDS liveliness lost, or their
/// participant's lease ended), as its main loop noticed them: per sender, the wall-clock
/// time (ms since the epoch) of each loss as the reader's listener saw it. Reported under
/// `run.processes.ROLE.went_silent`, so that a run across hosts says when each neighbour
/// noticed a cut link (the hosts' clocks are compared under `run.clock_offset_ms`).
class SilenceLog {
 public:
  /// `gone` is the reader's count of losses (Reader::gone()), `gone_at_steady_ns` the
  /// steady-clock time of the last one (Reader::gone_at_ns()). True, and recorded, when
  /// the count rose since the last call for `sender`; `noticed_ms` is then how long ago
  /// the listener saw it.
  bool update(int sender, long gone, std::int64_t gone_at_steady_ns, double* noticed_ms = nullptr);
  /// update() from `reader`'s counters; on a new loss logs "WHO: NAME went silent (...)".
  template <class R>
  void watch(int sender, const R& reader, const std::string& who, const std::string& name) {
    double ms = 0;
    if (update(sender, reader.gone(), reader.gone_at_ns(), &ms)) log_silent(who, name, ms);
  }
  bool empty() const { return at_wall_ms_.empty(); }
  /// {"ID": [wall ms, ...], ...} as JSON text.
  std::string json() const;

 private:
  static void log_silent(const std::string& who, const std::string& name, double noticed_ms);
  std::map<int, long> seen_;
  std::map<int, std::vector<double>> at_wall_ms_;
};

}  // namespace corral::bus
