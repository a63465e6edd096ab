// SPDX-License-Identifier: Apache-2.0
#include "corral/world/events.h"

#include <algorithm>

namespace corral::world {

std::int64_t EventSchedule::tick_of(const EventSpec& e, double dt_s) {
  return ticks(e.at_s, dt_s);
}

EventSchedule::EventSchedule(const Scenario& s) : events_(s.events) {
  for (const EventSpec& e : events_) {
    const std::int64_t k = tick_of(e, s.dt_s);
    auto it = std::lower_bound(by_tick_.begin(), by_tick_.end(), k,
                               [](const auto& a, std::int64_t t) { return a.first < t; });
    if (it == by_tick_.end() || it->first != k) it = by_tick_.insert(it, {k, {}});
    it->second.push_back(&e);  // file order within a tick
  }
}

const std::vector<const EventSpec*>& EventSchedule::at(std::int64_t k) const {
  static const std::vector<const EventSpec*> none;
  auto it = std::lower_bound(by_tick_.begin(), by_tick_.end(), k,
                             [](const auto& a, std::int64_t t) { return a.first < t; });
  return (it != by_tick_.end() && it->first == k) ? it->second : none;
}

}  // namespace corral::world
