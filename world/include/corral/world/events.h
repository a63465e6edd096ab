// SPDX-License-Identifier: Apache-2.0
/// @file events.h
/// The scenario's events by tick: each applies at the first tick at or after its time,
/// ticks(at) (docs/MODEL.md §§0 and 2), in file order.
#pragma once

#include <cstdint>
#include <vector>

#include "corral/common/scenario.h"

namespace corral::world {

class EventSchedule {
 public:
  explicit EventSchedule(const Scenario& s);
  /// The events of tick k, in file order (empty for most ticks).
  const std::vector<const EventSpec*>& at(std::int64_t k) const;
  static std::int64_t tick_of(const EventSpec& e, double dt_s);

 private:
  std::vector<std::pair<std::int64_t, std::vector<const EventSpec*>>> by_tick_;  // sorted
  std::vector<EventSpec> events_;
};

}  // namespace corral::world
