// SPDX-License-Identifier: Apache-2.0
#include "corral/world/fleet_monitor.h"

namespace corral::world {

FleetMonitor::FleetMonitor(const std::vector<int>& hunter_ids, bool lockstep)
    : lockstep_(lockstep) {
  for (int id : hunter_ids) hunters_.push_back({id});
}

FleetMonitor::State* FleetMonitor::find(int id) {
  for (State& s : hunters_)
    if (s.id == id) return &s;
  return nullptr;
}

const FleetMonitor::State* FleetMonitor::find(int id) const {
  for (const State& s : hunters_)
    if (s.id == id) return &s;
  return nullptr;
}

void FleetMonitor::seen(int id) {
  if (State* s = find(id)) s->seen = true;
}

void FleetMonitor::ready(int id) {
  if (State* s = find(id); s && s->lost) s->ready_since_loss = true;
}

bool FleetMonitor::lost(int id) const {
  const State* s = find(id);
  return s && s->lost;
}

std::vector<FleetChange> FleetMonitor::check(bool between_ticks,
                                             const std::function<bool(int)>& live,
                                             const std::function<HunterLink(int)>& link,
                                             const std::function<bool(int)>& gone) {
  std::vector<FleetChange> out;
  for (State& s : hunters_) {
    if (s.lost) {
      if (!between_ticks || !s.ready_since_loss || !link(s.id).matched) continue;
      s.lost = s.ready_since_loss = s.seen = false;
      if (!live(s.id)) out.push_back({s.id, false, "ready again"});
      continue;  // live already: a scenario revive came first
    }
    if (!s.seen || !live(s.id)) continue;
    const HunterLink l = link(s.id);
    const bool dead = !l.cmd_matched || l.overdue || (!lockstep_ && !l.alive);
    if (!dead) continue;
    if (lockstep_ && !gone(s.id)) continue;  // slow, not dead
    s.lost = true;
    s.ready_since_loss = false;
    out.push_back({s.id, true,
                   !l.cmd_matched ? "participant lease expired"
                   : l.overdue    ? "its process is gone (command overdue)"
                                  : "liveliness lost"});
  }
  return out;
}

}  // namespace corral::world
