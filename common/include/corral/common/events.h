// SPDX-License-Identifier: Apache-2.0
/// @file events.h
/// Every event of a run by tick (docs/MODEL.md §0 and §2). The scenario's `events:` apply
/// at the first tick at or after their time, ticks(at), in file order; the run-time
/// events that the world announces during a run (`corral inject` requests it accepted, a
/// hunter it declared lost or rejoined) apply at the tick the world gave them, after the
/// scenario's own events of that tick, in the order of their sequence numbers. The oracle
/// and every process apply a tick's events from this one list, so that each copy of the
/// topology, each receiver and the decision change at the same tick.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <vector>

#include "corral/common/scenario.h"

namespace corral {

/// The scenario's events by tick.
class EventSchedule {
 public:
  explicit EventSchedule(const Scenario& s);
  /// The events of tick k, in file order (empty for most ticks).
  const std::vector<const EventSpec*>& at(std::int64_t k) const;
  static std::int64_t tick_of(const EventSpec& e, double dt_s);
  bool empty() const { return by_tick_.empty(); }

 private:
  std::vector<std::pair<std::int64_t, std::vector<const EventSpec*>>> by_tick_;  // sorted
  std::vector<EventSpec> events_;
};

/// The scenario's events and the run-time events known so far, by tick.
class EventTimeline {
 public:
  explicit EventTimeline(const Scenario& s);

  /// A run-time event taking effect at tick `tick`, numbered `seq` (> 0) by the world.
  /// Returns false, changing nothing, for a number already known (a sample seen twice), a
  /// negative tick, or an event naming a hunter the scenario does not have.
  bool add(std::int64_t seq, std::int64_t tick, const EventSpec& e);

  /// The events of tick k: the scenario's in file order, then the run-time ones by
  /// sequence number. The reference stays valid until the next add().
  const std::vector<const EventSpec*>& at(std::int64_t k) const;

  /// How many of at(k) are the scenario's own (the first ones).
  std::size_t scenario_count(std::int64_t k) const { return schedule_.at(k).size(); }
  /// How many run-time events take effect at or before tick k (what an observation
  /// announces, so that a lockstep process knows when it holds them all).
  std::int64_t runtime_up_to(std::int64_t k) const;
  /// Run-time events known.
  std::int64_t runtime_count() const { return static_cast<std::int64_t>(runtime_.size()); }

 private:
  struct Runtime {
    std::int64_t seq, tick;
    EventSpec event;
  };
  void rebuild(std::int64_t tick);
  bool names_hunters(const EventSpec& e) const;
  EventSchedule schedule_;
  std::vector<int> hunters_;     // sorted
  std::deque<Runtime> runtime_;  // stable addresses, in arrival order
  /// Ticks with run-time events: the merged list (scenario's first, then by seq).
  std::map<std::int64_t, std::vector<const EventSpec*>> merged_;
};

}  // namespace corral
