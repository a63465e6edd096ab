// SPDX-License-Identifier: Apache-2.0
/// @file inject.h
/// Topology events at run time (`corral inject`): the same EventSpec as a scenario's
/// `events:` entry, carried by ControlMsg. An operator asks on `corral/inject`; the world
/// alone decides the tick the change takes effect and broadcasts it on `corral/control`
/// (kind 3, with a sequence number); every process applies it with Topology::apply at
/// that tick, after the scenario's own events of the tick, in sequence order. Each
/// observation carries how many such events are in force by its tick, so in lockstep a
/// hunter waits until it holds them all: every receiver changes its copy of the topology
/// at the same tick, and the run equals the oracle run of the scenario with the
/// equivalent `events:` entry appended.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/common/scenario.h"

namespace corral::bus {

inline const char* kInjectTopic = "corral/inject";
enum InjectKind : int { kEventInForce = 3, kEventRequest = 4, kEventRejected = 5 };

/// The event of a kind 3 or 4 ControlMsg (at_s is left 0: the tick is the message's).
EventSpec event_from_msg(const msg::ControlMsg& m);
/// Fills the event fields of `m` (kind, tick and reason are the caller's).
void event_to_msg(const EventSpec& e, msg::ControlMsg& m);
/// What is wrong with a run-time event for scenario `s` (empty: nothing): only edge,
/// all_edges, cut and restore; hunters that exist; the ranges of the scenario schema's
/// `events[].all_edges` keys (scenario_schema.h), as a scenario's `events:` entry.
std::string check_event(const EventSpec& e, const Scenario& s);
/// One line, e.g. "edge 1->2 delay=0.5 s", "cut 3".
std::string describe(const EventSpec& e);

/// The run-time events a process knows of, by the tick they take effect.
class RuntimeEvents {
 public:
  /// Adds a kind 3 message (duplicates by seq are ignored). In realtime a process that
  /// has already applied tick `applied` puts a late event at applied + 1 (at once).
  void add(const msg::ControlMsg& m, std::int64_t applied, bool lockstep);
  /// Events of tick k, in sequence order.
  const std::vector<EventSpec>& at(std::int64_t k) const;
  /// How many known events take effect at or before tick k.
  std::int64_t count_up_to(std::int64_t k) const;

 private:
  std::map<std::int64_t, std::vector<EventSpec>> by_tick_;
  std::map<std::int64_t, std::int64_t> seen_;  // seq -> tick
};

}  // namespace corral::bus
