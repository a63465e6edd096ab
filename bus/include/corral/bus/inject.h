// SPDX-License-Identifier: Apache-2.0
/// @file inject.h
/// Run-time events: the same EventSpec as a scenario's `events:` entry, carried by
/// ControlMsg. An operator asks on `corral/inject` (edge, all_edges, cut, restore); the
/// world declares hunters lost or rejoined (miss, kill, revive: docs/FAULTS.md). The world
/// alone decides the tick an event takes effect and broadcasts it on `corral/control`
/// (kind 3, with a sequence number); every process adds it to its EventTimeline and applies
/// it at that tick, after the scenario's own events of the tick, in sequence order. Each
/// observation and each tick of the world's clock carries how many such events are in
/// force by its tick, so in lockstep a process waits until it holds them all: every copy
/// of the topology changes at the same tick, and the run equals the oracle run of the
/// scenario with the equivalent `events:` entries appended.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/common/events.h"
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

/// Adds the event of a kind 3 ControlMsg to `events` at its tick. In realtime a process
/// that has already applied tick `applied` takes a late event at applied + 1 (at once).
/// False for a sequence number already known.
bool add_event_in_force(EventTimeline& events, const msg::ControlMsg& m, std::int64_t applied,
                        bool lockstep);
/// The kind 3 ControlMsg the world sends for event `e`, in force from `tick`, number `seq`.
msg::ControlMsg event_in_force(const EventSpec& e, std::int64_t tick, std::int64_t seq);

}  // namespace corral::bus
