// SPDX-License-Identifier: Apache-2.0
#include "corral/common/events.h"

#include <algorithm>

namespace corral {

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
  if (by_tick_.empty()) return none;  // most scenarios: no search per tick
  auto it = std::lower_bound(by_tick_.begin(), by_tick_.end(), k,
                             [](const auto& a, std::int64_t t) { return a.first < t; });
  return (it != by_tick_.end() && it->first == k) ? it->second : none;
}

EventTimeline::EventTimeline(const Scenario& s) : schedule_(s), hunters_(s.hunter_ids()) {
  std::sort(hunters_.begin(), hunters_.end());
}

bool EventTimeline::names_hunters(const EventSpec& e) const {
  const auto hunter = [&](int id) {
    return std::binary_search(hunters_.begin(), hunters_.end(), id);
  };
  switch (e.kind) {
    case EventKind::edge: return hunter(e.edge.from) && hunter(e.edge.to);
    case EventKind::all_edges: return true;
    default: return hunter(e.hunter);
  }
}

bool EventTimeline::add(std::int64_t seq, std::int64_t tick, const EventSpec& e) {
  if (seq <= 0 || tick < 0 || !names_hunters(e)) return false;
  for (const Runtime& r : runtime_)
    if (r.seq == seq) return false;
  runtime_.push_back({seq, tick, e});
  rebuild(tick);
  return true;
}

void EventTimeline::rebuild(std::int64_t tick) {
  std::vector<const Runtime*> of_tick;
  for (const Runtime& r : runtime_)
    if (r.tick == tick) of_tick.push_back(&r);
  std::sort(of_tick.begin(), of_tick.end(),
            [](const Runtime* a, const Runtime* b) { return a->seq < b->seq; });
  std::vector<const EventSpec*>& list = merged_[tick];
  list = schedule_.at(tick);
  for (const Runtime* r : of_tick) list.push_back(&r->event);
}

const std::vector<const EventSpec*>& EventTimeline::at(std::int64_t k) const {
  if (merged_.empty()) return schedule_.at(k);
  const auto it = merged_.find(k);
  return it != merged_.end() ? it->second : schedule_.at(k);
}

std::int64_t EventTimeline::runtime_up_to(std::int64_t k) const {
  std::int64_t n = 0;
  for (const Runtime& r : runtime_) n += r.tick <= k ? 1 : 0;
  return n;
}

}  // namespace corral
