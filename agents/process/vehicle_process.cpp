// SPDX-License-Identifier: Apache-2.0
// `corral vehicle --id N`: one hunter as its own process, and `corral target`.
//
//   obs/<id> reader --> Observation --+
//   state/<j> readers (in-neighbours,  --> agents::Hunter::step --> cmd/<id> writer
//     content-filtered) -> delivery rule /                       \-> state/<id> writer
//   decision reader ------------------/
//
// The delivery rule (hunting-model.md section 2) runs on the receiving side: for every
// tick this hunter computes, with its own copy of the topology, when each in-neighbour's
// sample of that tick becomes usable (or that it is lost); in lockstep it waits for each
// sample due that is not lost, so a run never depends on how fast DDS delivered.
#include <algorithm>
#include <cstdlib>
#include <thread>
#include <nlohmann/json.hpp>

#include "corral.h"
#include "corralPubSubTypes.h"
#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/bus/inject.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/tick_filter.h"
#include "corral/common/topology.h"
#include "corral/world/events.h"
#include "corral/world/target.h"

namespace corral::bus {

using namespace std::chrono;
using nlohmann::json;

namespace {

/// Waits for the world's settings and announces nothing yet.
struct Common {
  Session ses;
  RunSettings rs;
  Common(const ProcessArgs& a, const std::string& role, int vid)
      : ses(a.bus, role, vid), rs(ses.await_settings(a.scenario, a.startup_timeout, *a.stop)) {}
};

/// Decision outputs by tick (the hunter uses the one of tick k-1).
class DecisionInbox {
 public:
  void add(std::vector<msg::DecisionMsg>& v) {
    for (auto& m : v) by_tick_[m.tick_k()] = std::move(m);
    v.clear();
  }
  const msg::DecisionMsg* at(std::int64_t k) const {
    auto it = by_tick_.find(k);
    return it == by_tick_.end() ? nullptr : &it->second;
  }
  const msg::DecisionMsg* newest_up_to(std::int64_t k) const {
    auto it = by_tick_.upper_bound(k);
    if (it == by_tick_.begin()) return nullptr;
    return &std::prev(it)->second;
  }
  void drop_before(std::int64_t k) { by_tick_.erase(by_tick_.begin(), by_tick_.lower_bound(k)); }

 private:
  std::map<std::int64_t, msg::DecisionMsg> by_tick_;
};

}  // namespace

int run_vehicle(const ProcessArgs& a) {
  const std::string who = "vehicle " + std::to_string(a.id);
  Common c(a, "vehicle", a.id);
  const Scenario& s = c.rs.scenario;
  if (s.hunter_index(a.id) < 0) {
    log_line(who, "hunter " + std::to_string(a.id) + " is not in scenario '" + s.name + "'");
    c.ses.status(kFailed, "unknown hunter id");
    return kExitBadInput;
  }
  const bool lockstep = c.rs.clock == ClockMode::lockstep;
  Participant& p = c.ses.participant();
  using namespace msg;
  auto obs_r = p.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(a.id), {true, 64});
  auto dec_r = p.reader<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, {true, 256});
  auto cmd_w = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(a.id), {true, kTickTopicDepth});
  auto state_w = p.writer<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(a.id), {true, kTickTopicDepth});
  // The topology enforced with DDS means: readers only for in-neighbours, each filtered
  // to the ticks its edge exists (an edge added by an event is filtered until then).
  struct InEdge {
    int from;
    std::int64_t since;
    std::unique_ptr<Reader<SharedStateMsg>> reader;
    long foreign = 0;  // samples whose sender field is not the topic's hunter (dropped)
  };
  std::vector<InEdge> in;
  for (const auto& [j, since] : potential_in_edges(s, a.id))
    in.push_back({j, since,
                  p.reader<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(j), {true, 64}, kTickFilterExpression,
                                                                     {std::to_string(since)})});
  const int out_readers = static_cast<int>(potential_out_edges(s, a.id).size()) + 1;  // + the decision
  CloseGuard guard{p};

  // Ready when every entity is matched with its counterpart.
  auto matched = [&] {
    if (obs_r->matched() < 1 || dec_r->matched() < 1 || cmd_w->matched() < 1) return false;
    if (state_w->matched() < out_readers) return false;
    for (const auto& e : in)
      if (e.reader->matched() < 1) return false;
    return true;
  };
  if (!c.ses.signal().wait_until(steady_clock::now() + a.startup_timeout,
                                 [&] { return matched() || a.stop->load(); })) {
    log_line(who, "timed out waiting for the world, the decision and its neighbours to match");
    c.ses.status(kFailed, "startup timeout");
    return kExitFault;
  }
  if (a.stop->load()) return kExitSignal;
  c.ses.status(kReady);

  std::optional<agents::Hunter> hunter;
  hunter.emplace(s, a.id);
  Topology topo(s);
  const world::EventSchedule sched(s);
  std::int64_t applied = -1;            // last tick whose events were applied
  Keyed<std::int64_t> expected;         // (sender, send tick) -> usable from tick
  Keyed<SharedState> buffered;          // received, not yet used
  std::map<int, long> received_from;    // DDS-level: samples taken per sender
  std::map<int, std::map<std::int64_t, long>> age_hist;  // sender -> age in ticks -> count
  long lost = 0, late = 0;
  std::map<int, std::int64_t> forgotten_before;  // sender -> tick of its last kill
  DecisionInbox decisions;
  RuntimeEvents injected;              // corral inject (bus/inject.h)
  std::vector<ControlMsg> ctl_in;
  // Per sender: (send tick, age in ticks at use) each time the age changes.
  std::map<int, std::vector<std::pair<std::int64_t, std::int64_t>>> age_changes;
  std::vector<ObservationMsg> obs_in;
  std::vector<DecisionMsg> dec_in;
  std::vector<SharedStateMsg> st_in;
  std::map<std::int64_t, ObservationMsg> obs_by_tick;
  Observation obs;
  WheelCommandMsg cmd_msg;
  SharedStateMsg st_msg;
  std::int64_t steps = 0;

  auto drain = [&] {
    ctl_in.clear();
    c.ses.take_events(ctl_in);
    for (const auto& m : ctl_in)
      if (m.kind() == kEventInForce) injected.add(m, applied, lockstep);
    obs_r->drain(obs_in);
    for (auto& m : obs_in) obs_by_tick[m.tick_k()] = std::move(m);
    obs_in.clear();
    dec_r->drain(dec_in);
    decisions.add(dec_in);
    for (auto& e : in) {
      st_in.clear();
      e.reader->drain(st_in);
      for (const auto& m : st_in) {
        if (m.vid() != e.from) {
          ++e.foreign;
          continue;
        }
        ++received_from[e.from];
        if (m.tick_k() < topo.revived_at(a.id)) continue;  // sent before this hunter came back
        auto f = forgotten_before.find(e.from);
        if (f != forgotten_before.end() && m.tick_k() < f->second) continue;  // sent before its kill
        buffered[{e.from, m.tick_k()}] = from_msg(m);
      }
    }
  };

  // Applies the events of ticks applied+1..k and computes the deliveries of every
  // in-neighbour's sample of those ticks (section 2), exactly as the oracle does.
  auto advance = [&](std::int64_t k) {
    for (std::int64_t t = applied + 1; t <= k; ++t) {
      for (const EventSpec* e : sched.at(t)) {
        topo.apply(*e, t);
        if (e->kind == EventKind::kill && e->hunter != a.id) {
          if (hunter) hunter->forget(e->hunter);
          forgotten_before[e->hunter] = t;
          // Receivers forget its samples: those it sent before this tick.
          for (auto it = expected.begin(); it != expected.end();)
            it = (it->first.first == e->hunter && it->first.second < t) ? expected.erase(it) : std::next(it);
          for (auto it = buffered.begin(); it != buffered.end();)
            it = (it->first.first == e->hunter && it->first.second < t) ? buffered.erase(it) : std::next(it);
        } else if (e->kind == EventKind::kill) {
          // This hunter dies. Samples already here that were sent after a later revive
          // (it catches up on several ticks at once) stay; the rest go.
          hunter.reset();
          expected.clear();
          for (auto it = buffered.begin(); it != buffered.end();)
            it = it->first.second < t ? buffered.erase(it) : std::next(it);
        } else if (e->kind == EventKind::revive && e->hunter == a.id && !hunter) {
          hunter.emplace(s, a.id);  // empty memory: it sees only samples sent from now on
          expected.clear();
          for (auto it = buffered.begin(); it != buffered.end();)
            it = it->first.second < t ? buffered.erase(it) : std::next(it);
        }
      }
      for (const EventSpec& e : injected.at(t)) {
        topo.apply(e, t);
        // An edge into this hunter that it has no reader for: one, from this tick on.
        if (e.kind == EventKind::edge && e.edge.to == a.id &&
            std::none_of(in.begin(), in.end(), [&](const InEdge& x) { return x.from == e.edge.from; })) {
          in.push_back({e.edge.from, t,
                        p.reader<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(e.edge.from), {true, 64},
                                                                           kTickFilterExpression, {std::to_string(t)})});
        }
      }
      if (!topo.live(a.id)) continue;
      for (const Topology::Edge* e : topo.in_edges(a.id)) {
        if (!topo.live(e->from)) continue;
        if (auto due = topo.arrival(*e, t)) expected[{e->from, t}] = *due;
        else ++lost;
      }
    }
    applied = std::max(applied, k);
  };

  auto deadline = [&] { return steady_clock::now() + a.stall_timeout; };
  for (;;) {
    // The world's observation is the clock. A dead hunter hears nothing until a revive,
    // so it waits without a stall limit.
    const auto until = hunter ? deadline() : steady_clock::now() + hours(24 * 365);
    // Lockstep, alive: also the decision's output of the tick before the next one (read
    // below), so that the last of the two to arrive wakes it, once.
    const std::int64_t next_k = applied + 1;
    const bool want_decision = lockstep && hunter && next_k >= 1;
    const bool have = c.ses.signal().wait_all(until, [&]() -> std::uint64_t {
      drain();
      if (c.ses.finished() || a.stop->load()) return 0;
      std::uint64_t m = obs_by_tick.empty() ? obs_r->bit() : 0;
      if (m == 0 && want_decision && obs_by_tick.begin()->first == next_k && !decisions.at(next_k - 1))
        m |= dec_r->bit();
      return m;
    }, c.ses.control_bit());
    if (a.stop->load()) return kExitSignal;
    if (c.ses.finished() && obs_by_tick.empty()) break;
    if (!have && obs_by_tick.empty()) {
      log_line(who, "no observation from the world after tick " + std::to_string(applied) + " within " +
                        std::to_string(a.stall_timeout.count()) + " s");
      return kExitFault;
    }
    // Lockstep: every tick in order; realtime: act on the newest observation.
    const std::int64_t k = lockstep ? obs_by_tick.begin()->first : obs_by_tick.rbegin()->first;
    ObservationMsg om = std::move(obs_by_tick[k]);
    obs_by_tick.erase(obs_by_tick.begin(), obs_by_tick.upper_bound(k));
    // Lockstep: every run-time event in force by tick k must be here before the tick's
    // topology is computed (the world counts them in the observation).
    if (lockstep && injected.count_up_to(k) < om.events_in_force() &&
        !c.ses.signal().wait_until(deadline(), [&] {
          drain();
          return injected.count_up_to(k) >= om.events_in_force() || c.ses.finished() || a.stop->load();
        }, c.ses.control_bit())) {
      log_line(who, "stalled at tick " + std::to_string(k) + " waiting for the world's run-time events");
      return kExitFault;
    }
    if (a.stop->load()) return kExitSignal;
    advance(k);
    if (!hunter) continue;  // killed: the world sends nothing more until a revive

    // Every neighbour sample due by k that is not lost.
    if (lockstep) {
      // Woken once, by the last of the due samples to arrive (Signal::wait_all).
      const auto missing = [&]() -> std::uint64_t {
        drain();
        if (c.ses.finished() || a.stop->load()) return 0;
        std::uint64_t m = 0;
        for (const auto& [key, at] : expected)
          if (at <= k && !buffered.count(key))
            for (const auto& e : in)
              if (e.from == key.first) m |= e.reader->bit();
        return m;
      };
      if (!c.ses.signal().wait_all(deadline(), missing, c.ses.control_bit())) {
        std::string missing;
        for (const auto& [key, at] : expected)
          if (at <= k && !buffered.count(key))
            missing += " " + std::to_string(key.first) + "@" + std::to_string(key.second);
        log_line(who, "stalled at tick " + std::to_string(k) + " waiting for neighbour samples (id@tick):" + missing);
        return kExitFault;
      }
      if (a.stop->load()) return kExitSignal;
      if (c.ses.finished()) break;
    } else {
      drain();
    }
    for (auto it = expected.begin(); it != expected.end();) {
      if (it->second > k) {
        ++it;
        continue;
      }
      auto b = buffered.find(it->first);
      if (b == buffered.end()) {  // realtime: not here yet, counted late, used when it comes
        ++late;
        ++it;
        continue;
      }
      hunter->receive(b->second);
      ++age_hist[it->first.first][k - it->first.second];
      auto& ch = age_changes[it->first.first];
      if (ch.empty() || ch.back().second != k - it->first.second) ch.emplace_back(it->first.second, k - it->first.second);
      buffered.erase(b);
      it = expected.erase(it);
    }
    // Samples nobody expects (the rule lost them): dropped once their tick is applied.
    for (auto it = buffered.begin(); it != buffered.end();)
      it = (it->first.second <= applied && !expected.count(it->first)) ? buffered.erase(it) : std::next(it);

    // The decision's output of tick k-1.
    agents::Steering steer;
    if (k >= 1) {
      const DecisionMsg* d = nullptr;
      if (lockstep) {
        if (!c.ses.signal().wait_until(deadline(), [&] {
              drain();
              return decisions.at(k - 1) || c.ses.finished() || a.stop->load();
            }, dec_r->bit() | c.ses.control_bit())) {
          log_line(who, "stalled at tick " + std::to_string(k) + " waiting for the decision");
          return kExitFault;
        }
        if (a.stop->load()) return kExitSignal;
        if (c.ses.finished()) break;
        d = decisions.at(k - 1);
      } else {
        d = decisions.newest_up_to(k - 1);
      }
      if (d) {
        steer.stage = d->stage() <= 2 ? d->stage() : 0;
        for (const auto& sl : d->slots())
          if (sl.vid() == a.id) {
            steer.slot_rad = sl.phi();
            steer.slot_dir = decision::slot_direction(sl.phi());
          }
      }
      decisions.drop_before(k - 1);
    }

    from_msg(om, obs);
    agents::HunterStep hs = hunter->step(obs, steer, topo);
    to_msg(hs.command, cmd_msg);
    cmd_msg.obs_sent_wall_ns(om.sent_wall_ns());
    cmd_msg.sent_wall_ns(wall_ns());
    cmd_w->write(cmd_msg);
    to_msg(hs.shared, st_msg);
    st_msg.sent_wall_ns(wall_ns());
    state_w->write(st_msg);
    ++steps;
  }

  json r;
  r["steps"] = steps;
  r["lost_by_rule"] = lost;
  r["late"] = late;
  json from = json::object();
  for (const auto& [j, n] : received_from) from[std::to_string(j)] = n;
  r["received_from"] = from;
  json foreign = json::object();
  for (const auto& e : in)
    if (e.foreign) foreign[std::to_string(e.from)] = e.foreign;
  r["foreign_dropped"] = foreign;
  json ages = json::object();
  for (const auto& [j, h] : age_hist) {
    json hj = json::object();
    for (const auto& [age, n] : h) hj[std::to_string(age)] = n;
    ages[std::to_string(j)] = hj;
  }
  r["sample_age_ticks"] = ages;
  json changes = json::object();
  for (const auto& [j, v] : age_changes) changes[std::to_string(j)] = v;
  r["sample_age_changes"] = changes;  // [send tick, age] where the age changed
  json neighbours = json::array();
  for (const auto& e : in) neighbours.push_back(e.from);
  r["readers"] = neighbours;
  c.ses.report(r.dump());
  c.ses.status(kFinished);
  // Give the report time to reach the world before the participant goes.
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

int run_target(const ProcessArgs& a) {
  const std::string who = "target";
  Common c(a, "target", kTargetId);
  const Scenario& s = c.rs.scenario;
  Participant& p = c.ses.participant();
  using namespace msg;
  auto obs_r = p.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(kTargetId), {true, 64});
  auto cmd_w = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(kTargetId), {true, kTickTopicDepth});
  CloseGuard guard{p};
  if (!c.ses.signal().wait_until(steady_clock::now() + a.startup_timeout, [&] {
        return (obs_r->matched() >= 1 && cmd_w->matched() >= 1) || a.stop->load();
      })) {
    log_line(who, "timed out waiting for the world to match");
    return kExitFault;
  }
  if (a.stop->load()) return kExitSignal;
  c.ses.status(kReady);
  world::TargetBehaviour behaviour(s);
  const bool lockstep = c.rs.clock == ClockMode::lockstep;
  std::vector<ObservationMsg> in;
  Observation obs;
  WheelCommandMsg cm;
  std::int64_t steps = 0;
  for (;;) {
    in.clear();
    const bool have = c.ses.signal().wait_until(steady_clock::now() + a.stall_timeout, [&] {
      return !obs_r->empty() || c.ses.finished() || a.stop->load();
    });
    if (a.stop->load()) return kExitSignal;
    if (c.ses.finished() && obs_r->empty()) break;
    if (!have) {
      log_line(who, "no observation from the world within " + std::to_string(a.stall_timeout.count()) + " s");
      return kExitFault;
    }
    obs_r->drain(in);
    // Lockstep: every tick in order (the waypoint index is state); realtime: the newest.
    for (std::size_t i = lockstep ? 0 : in.size() - 1; i < in.size(); ++i) {
      from_msg(in[i], obs);
      to_msg(behaviour.step(obs), cm);
      cm.obs_sent_wall_ns(in[i].sent_wall_ns());
      cm.sent_wall_ns(wall_ns());
      cmd_w->write(cm);
      ++steps;
    }
  }
  c.ses.report(json{{"steps", steps}}.dump());
  c.ses.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

}  // namespace corral::bus
