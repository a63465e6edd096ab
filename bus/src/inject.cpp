// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/inject.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "corral/common/scenario_schema.h"

namespace corral::bus {

EventSpec event_from_msg(const msg::ControlMsg& m) {
  EventSpec e;
  e.kind = static_cast<EventKind>(m.event_kind());
  e.hunter = m.hunter_id();
  e.edge.from = m.from_id();
  e.edge.to = m.to_id();
  if (m.has_delay()) e.edge.params.delay_s = m.delay_s();
  if (m.has_loss()) e.edge.params.loss = m.loss_p();
  if (m.has_jitter()) e.edge.params.jitter_s = m.jitter_s();
  return e;
}

void event_to_msg(const EventSpec& e, msg::ControlMsg& m) {
  m.event_kind(static_cast<int32_t>(e.kind));
  m.hunter_id(e.hunter);
  m.from_id(e.edge.from);
  m.to_id(e.edge.to);
  m.has_delay(e.edge.params.delay_s.has_value());
  m.delay_s(e.edge.params.delay_s.value_or(0.0));
  m.has_loss(e.edge.params.loss.has_value());
  m.loss_p(e.edge.params.loss.value_or(0.0));
  m.has_jitter(e.edge.params.jitter_s.has_value());
  m.jitter_s(e.edge.params.jitter_s.value_or(0.0));
}

std::string check_event(const EventSpec& e, const Scenario& s) {
  auto hunter = [&](int id) { return s.hunter_index(id) >= 0; };
  switch (e.kind) {
    case EventKind::edge:
      if (!hunter(e.edge.from))
        return "no hunter " + std::to_string(e.edge.from) + " in scenario '" + s.name + "'";
      if (!hunter(e.edge.to))
        return "no hunter " + std::to_string(e.edge.to) + " in scenario '" + s.name + "'";
      if (e.edge.from == e.edge.to) return "an edge needs two different hunters";
      [[fallthrough]];
    case EventKind::all_edges: {
      const auto& p = e.edge.params;
      if (!p.delay_s && !p.loss && !p.jitter_s)
        return "nothing to change: give --delay, --jitter or --loss";
      // The ranges are the scenario file's (the schema's events[].all_edges keys), so a
      // change at run time is exactly one that an `events:` entry could make.
      const auto& sec = schema::event_all_edges();
      for (const auto& [key, v] : {std::pair{"delay", p.delay_s}, std::pair{"jitter", p.jitter_s},
                                   std::pair{"loss", p.loss}}) {
        if (!v) continue;
        if (!std::isfinite(*v)) return std::string(key) + " must be finite";
        if (std::string why = schema::check_number(sec, key, *v); !why.empty()) return why;
      }
      return {};
    }
    case EventKind::cut:
    case EventKind::restore:
      if (!hunter(e.hunter))
        return "no hunter " + std::to_string(e.hunter) + " in scenario '" + s.name + "'";
      return {};
    default:
      return std::string("a run-time event is edge, all_edges, cut or restore, not ") +
             to_string(e.kind);
  }
}

std::string describe(const EventSpec& e) {
  std::string out = to_string(e.kind);
  char buf[64];
  if (e.kind == EventKind::edge)
    out += " " + std::to_string(e.edge.from) + "->" + std::to_string(e.edge.to);
  if (e.kind != EventKind::edge && e.kind != EventKind::all_edges)
    out += " " + std::to_string(e.hunter);
  const auto& p = e.edge.params;
  if (p.delay_s) std::snprintf(buf, sizeof buf, " delay=%g s", *p.delay_s), out += buf;
  if (p.jitter_s) std::snprintf(buf, sizeof buf, " jitter=%g s", *p.jitter_s), out += buf;
  if (p.loss) std::snprintf(buf, sizeof buf, " loss=%g", *p.loss), out += buf;
  return out;
}

bool add_event_in_force(EventTimeline& events, const msg::ControlMsg& m, std::int64_t applied,
                        bool lockstep) {
  const int kind = m.event_kind();  // an event kind this build does not know: dropped
  if (kind < static_cast<int>(EventKind::kill) || kind > static_cast<int>(EventKind::miss) ||
      m.seq() <= 0 || m.tick_k() < 0)
    return false;
  std::int64_t k = m.tick_k();
  if (!lockstep && k <= applied) k = applied + 1;
  return events.add(m.seq(), k, event_from_msg(m));
}

msg::ControlMsg event_in_force(const EventSpec& e, std::int64_t tick, std::int64_t seq) {
  msg::ControlMsg m;
  m.kind(kEventInForce);
  m.tick_k(tick);
  m.seq(seq);
  event_to_msg(e, m);
  return m;
}

}  // namespace corral::bus
