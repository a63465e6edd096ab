// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/process.h"

#include <cstdio>

#include "corral/common/topology.h"
#include "corral/world/events.h"

namespace corral::bus {

namespace {
std::map<int, std::int64_t> potential(const Scenario& s, int id, bool incoming) {
  std::map<int, std::int64_t> out;
  Topology t(s);
  for (const auto& e : t.edges()) {
    if (incoming && e.to == id) out.emplace(e.from, 0);
    if (!incoming && e.from == id) out.emplace(e.to, 0);
  }
  for (const auto& ev : s.events) {
    if (ev.kind != EventKind::edge) continue;
    const std::int64_t k = world::EventSchedule::tick_of(ev, s.dt_s);
    const int other = incoming ? ev.edge.from : ev.edge.to;
    if ((incoming ? ev.edge.to : ev.edge.from) != id) continue;
    auto it = out.find(other);
    if (it == out.end()) out.emplace(other, k);
    else if (k < it->second) it->second = k;
  }
  return out;
}
}  // namespace

std::map<int, std::int64_t> potential_in_edges(const Scenario& s, int id) { return potential(s, id, true); }
std::map<int, std::int64_t> potential_out_edges(const Scenario& s, int id) { return potential(s, id, false); }

void log_line(const std::string& who, const std::string& text) {
  std::fprintf(stderr, "corral %s: %s\n", who.c_str(), text.c_str());
  std::fflush(stderr);
}

}  // namespace corral::bus
