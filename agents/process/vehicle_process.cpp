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
#include <cmath>
#include <cstdlib>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "contract_bus.h"
#include "corral.h"
#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/bus/fleet.h"
#include "corral/bus/inject.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/tick_filter.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/world/events.h"
#include "corral/world/target.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;
using nlohmann::json;

namespace {

/// Waits for the world's settings and announces nothing yet.
struct Common {
  Session ses;
  RunSettings rs;
  Common(const ProcessArgs& a, const std::string& role, int vid)
      : ses(with_reserve(a.bus, 16), role, vid),
        rs(ses.await_settings(a.scenario, a.startup_timeout, *a.stop)) {}
  // A hunter's readers: one per in-neighbour beyond its own few (bus.h reserve_readers).
  static BusOptions with_reserve(BusOptions o, int n) {
    o.reserve_readers = std::max(o.reserve_readers, n);
    return o;
  }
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
  /// Realtime: keeps the newest output at or before k (a hunter keeps its last stage
  /// while the decision process is away) and everything after.
  void keep_newest_up_to(std::int64_t k) {
    auto it = by_tick_.upper_bound(k);
    if (it == by_tick_.begin()) return;
    by_tick_.erase(by_tick_.begin(), std::prev(it));
  }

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
  const double deadline_s = topic_deadline_s(c.rs);  // the same on both sides (fleet.h)
  TopicQos contract_qos = tick_topic_qos(c.rs, 64);
  contract_qos.deadline_s = 0;  // contract_net only: a packet when there is news, not every tick
  auto obs_r =
      p.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(a.id), tick_topic_qos(c.rs, 64));
  auto dec_r =
      p.reader<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, tick_topic_qos(c.rs, 256));
  auto cmd_w = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(
      cmd_topic(a.id), tick_topic_qos(c.rs, kTickTopicDepth));
  auto state_w = p.writer<SharedStateMsg, SharedStateMsgPubSubType>(
      state_topic(a.id), tick_topic_qos(c.rs, kTickTopicDepth));
  auto fleet_r = p.reader<FleetMsg, FleetMsgPubSubType>(kFleetTopic, {true, 64});
  // The topology enforced with DDS means: readers only for in-neighbours, each filtered
  // to the ticks its edge exists (an edge added by an event is filtered until then).
  struct InEdge {
    int from;
    std::int64_t since;
    std::unique_ptr<Reader<SharedStateMsg>> reader;
    long foreign = 0;  // samples whose sender field is not the topic's hunter (dropped)
    std::unique_ptr<Reader<ContractMsg>> contract;  // contract_net only: same edge, same filter
  };
  std::vector<InEdge> in;
  for (const auto& [j, since] : potential_in_edges(s, a.id))
    in.push_back({j, since,
                  p.reader<SharedStateMsg, SharedStateMsgPubSubType>(
                      state_topic(j), tick_topic_qos(c.rs, 64), kTickFilterExpression,
                      {std::to_string(since)}),
                  0, nullptr});
  // contract_net: its packets travel beside the shared state, over the same edges.
  const bool contract = s.strategy == StrategyKind::contract_net;
  std::unique_ptr<Writer<ContractMsg>> contract_w;
  if (contract) {
    contract_w = p.writer<ContractMsg, ContractMsgPubSubType>(contract_topic(a.id), contract_qos);
    for (auto& e : in)
      e.contract = p.reader<ContractMsg, ContractMsgPubSubType>(
          contract_topic(e.from), contract_qos, kTickFilterExpression, {std::to_string(e.since)});
  }
  const int out_readers =
      static_cast<int>(potential_out_edges(s, a.id).size()) + 1;  // + the decision
  CloseGuard guard{p};

  // Ready when every entity is matched with its counterpart. A process that joins a run
  // already going (a restart: --rejoin-tick, or decisions already published) waits only
  // for the world and the decision: a neighbour may be gone, and durability brings the
  // samples either way.
  std::vector<DecisionMsg> early;
  bool joining = a.rejoin_tick >= 0;
  auto matched = [&] {
    if (obs_r->matched() < 1 || dec_r->matched() < 1 || cmd_w->matched() < 1) return false;
    if (!joining && !lockstep && !dec_r->empty()) joining = true;
    if (joining) return true;

    if (state_w->matched() < out_readers) return false;
    for (const auto& e : in)
      if (e.reader->matched() < 1 || (e.contract && e.contract->matched() < 1)) return false;
    if (contract_w && contract_w->matched() < out_readers - 1)
      return false;  // the decision reads none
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
  bool announced = true;

  std::optional<agents::Hunter> hunter;
  hunter.emplace(s, a.id);
  Topology topo(s);
  const world::EventSchedule sched(s);
  std::int64_t applied = -1;                // last tick whose events were applied
  Keyed<std::int64_t> expected;             // (sender, send tick) -> usable from tick
  Keyed<SharedState> buffered;              // received, not yet used
  Keyed<agents::ContractPacket> cbuffered;  // contract_net: the same, for contract packets
  std::vector<ContractMsg> c_in;
  ContractMsg c_msg;
  std::map<int, long> received_from;                     // DDS-level: samples taken per sender
  std::map<int, std::map<std::int64_t, long>> age_hist;  // sender -> age in ticks -> count
  long lost = 0, late = 0;
  // Realtime: expected samples already counted late (each once, however long it stays
  // missing), and per sender the newest send tick used (an older sample still expected is
  // superseded: the hunter keeps the newest state and estimate of each neighbour).
  Keyed<char> counted_late;
  std::map<int, std::int64_t> newest_used;
  std::map<int, std::int64_t> forgotten_before;  // sender -> tick of its last kill
  DecisionInbox decisions;
  RuntimeEvents injected;  // corral inject (bus/inject.h)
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
  // Bad samples (validate.h): dropped and counted, never used.
  const SampleRules rules(s);
  DropCounts drops;
  TickGate gate;  // obs: sender 0..; decision: -1; states: the neighbour's id
  const std::string obs_name = obs_topic(a.id);
  long stale_obs = 0, ignored_before_rejoin = 0;
  // The world's word on lost / rejoined hunters, applied at its tick (fleet.h).
  std::map<std::int64_t, std::vector<EventSpec>> fleet_events;
  std::vector<FleetMsg> fleet_in;
  std::function<void(const EventSpec&, std::int64_t)> apply_one;
  auto drain_fleet = [&] {
    take_fleet(*fleet_r, rules, drops, fleet_in);
    for (const auto& m : fleet_in) {
      const EventSpec e = fleet_event(m);
      if (m.vid() == a.id && m.kind() == kFleetLost && announced) {
        // Declared lost while running: announce again, to rejoin with empty memory.
        log_line(who, "the world declared this hunter lost at tick " + std::to_string(m.tick_k()) +
                          "; rejoining");
        c.ses.status(kReady, "rejoin");
      } else if (m.vid() != a.id) {
        log_line(who, std::string("the world says hunter ") + std::to_string(m.vid()) +
                          (m.kind() == kFleetLost ? " is lost" : " rejoined") + " at tick " +
                          std::to_string(m.tick_k()));
      }
      if (m.tick_k() <= applied)
        apply_one(e, m.tick_k());
      else
        fleet_events[m.tick_k()].push_back(e);
    }
  };
  SilenceLog silent;  // neighbours (and the decision, id 0) that went silent
  auto watch_neighbours = [&] {
    for (const auto& e : in)  // an injected edge adds a reader (inject.h)
      silent.watch(e.from, *e.reader, who, "neighbour hunter " + std::to_string(e.from));
  };

  auto drain = [&] {
    drain_fleet();
    ctl_in.clear();
    c.ses.take_events(ctl_in);
    for (const auto& m : ctl_in)
      if (m.kind() == kEventInForce) injected.add(m, applied, lockstep);
    obs_r->drain(obs_in);
    const std::int64_t now_ns = wall_ns();
    for (auto& m : obs_in) {
      Observation o;
      from_msg(m, o);
      Drop why = rules.observation(o, a.id);
      if (why == Drop::ok && !gate.accept(0, o.tick)) why = Drop::old_tick;
      if (why != Drop::ok) {
        drops.add(obs_name, why);
        continue;
      }
      if (m.tick_k() < a.rejoin_tick) {  // a restart ignores what the world sent its predecessor
        ++ignored_before_rejoin;
        continue;
      }
      if (!lockstep && now_ns - m.sent_wall_ns() > 1000000000LL) {  // realtime: older than 1 s
        ++stale_obs;
        continue;
      }
      obs_by_tick[m.tick_k()] = std::move(m);
    }
    obs_in.clear();
    dec_r->drain(dec_in);
    for (auto it = dec_in.begin(); it != dec_in.end();) {
      Drop why = rules.decision(from_msg(*it), it->stage());
      if (why == Drop::ok && !gate.accept(-1, it->tick_k())) why = Drop::old_tick;
      if (why != Drop::ok) {
        drops.add(kDecisionTopic, why);
        it = dec_in.erase(it);
      } else {
        ++it;
      }
    }
    decisions.add(dec_in);
    for (auto& e : in) {
      st_in.clear();
      e.reader->drain(st_in);
      for (const auto& m : st_in) {
        Drop why = rules.state(from_msg(m), e.from);
        if (why == Drop::ok && !gate.accept(e.from, m.tick_k())) why = Drop::old_tick;
        if (why != Drop::ok) {
          if (why == Drop::wrong_sender || why == Drop::unknown_id) ++e.foreign;
          drops.add(state_topic(e.from), why);
          continue;
        }
        ++received_from[e.from];
        if (m.tick_k() < topo.revived_at(a.id)) continue;  // sent before this hunter came back
        auto f = forgotten_before.find(e.from);
        if (f != forgotten_before.end() && m.tick_k() < f->second)
          continue;  // sent before its kill
        buffered[{e.from, m.tick_k()}] = from_msg(m);
      }
      if (!e.contract) continue;
      c_in.clear();
      e.contract->drain(c_in);
      for (const auto& m : c_in) {
        if (m.vid() != e.from) {
          ++e.foreign;
          continue;
        }
        if (m.tick_k() < topo.revived_at(a.id)) continue;
        auto f = forgotten_before.find(e.from);
        if (f != forgotten_before.end() && m.tick_k() < f->second) continue;
        cbuffered[{e.from, m.tick_k()}] = from_msg(m);
      }
    }
  };
  // Drops buffered samples and packets matching `gone(key)`.
  auto drop_buffered = [&](auto gone) {
    for (auto it = buffered.begin(); it != buffered.end();)
      it = gone(it->first) ? buffered.erase(it) : std::next(it);
    for (auto it = cbuffered.begin(); it != cbuffered.end();)
      it = gone(it->first) ? cbuffered.erase(it) : std::next(it);
  };

  // Applies the events of ticks applied+1..k and computes the deliveries of every
  // in-neighbour's sample of those ticks (section 2), exactly as the oracle does.
  apply_one = [&](const EventSpec& ev, std::int64_t t) {
    const EventSpec* e = &ev;
    {
      {
        topo.apply(*e, t);
        if (e->kind == EventKind::kill && e->hunter != a.id) {
          if (hunter) hunter->forget(e->hunter);
          forgotten_before[e->hunter] = t;
          // Receivers forget its samples: those it sent before this tick.
          for (auto it = expected.begin(); it != expected.end();)
            it = (it->first.first == e->hunter && it->first.second < t) ? expected.erase(it)
                                                                        : std::next(it);
          drop_buffered([&](const auto& key) { return key.first == e->hunter && key.second < t; });
        } else if (e->kind == EventKind::kill) {
          // This hunter dies. Samples already here that were sent after a later revive
          // (it catches up on several ticks at once) stay; the rest go.
          hunter.reset();
          expected.clear();
          drop_buffered([&](const auto& key) { return key.second < t; });
        } else if (e->kind == EventKind::revive && e->hunter == a.id && !hunter) {
          hunter.emplace(s, a.id);  // empty memory: it sees only samples sent from now on
          expected.clear();
          drop_buffered([&](const auto& key) { return key.second < t; });
        }
      }
    }
  };
  auto advance = [&](std::int64_t k) {
    for (std::int64_t t = applied + 1; t <= k; ++t) {
      for (const EventSpec* e : sched.at(t)) apply_one(*e, t);
      if (auto f = fleet_events.find(t); f != fleet_events.end()) {
        for (const EventSpec& e : f->second) apply_one(e, t);
        fleet_events.erase(f);
      }
      for (const EventSpec& e : injected.at(t)) {
        topo.apply(e, t);
        // An edge into this hunter that it has no reader for: one, from this tick on.
        if (e.kind == EventKind::edge && e.edge.to == a.id &&
            std::none_of(in.begin(), in.end(),
                         [&](const InEdge& x) { return x.from == e.edge.from; })) {
          in.push_back({e.edge.from, t,
                        p.reader<SharedStateMsg, SharedStateMsgPubSubType>(
                            state_topic(e.edge.from), tick_topic_qos(c.rs, 64),
                            kTickFilterExpression, {std::to_string(t)}),
                        0, nullptr});
          if (contract)  // its contract packets travel the new edge too
            in.back().contract = p.reader<ContractMsg, ContractMsgPubSubType>(
                contract_topic(e.edge.from), contract_qos, kTickFilterExpression,
                {std::to_string(t)});
        }
      }
      if (!topo.live(a.id)) continue;
      for (const Topology::Edge* e : topo.in_edges(a.id)) {
        if (!topo.live(e->from)) continue;
        if (auto due = topo.arrival(*e, t))
          expected[{e->from, t}] = *due;
        else
          ++lost;
      }
    }
    applied = std::max(applied, k);
  };

  // Realtime: a hunter that stops hearing the world (its observation deadline passes)
  // stops its wheels: zero commands for the ticks the world is at by now.
  const double period_s = s.dt_s / (c.rs.rate > 0 ? c.rs.rate : 1.0);
  std::int64_t last_obs_k = -1;
  std::int64_t last_obs_at = 0;  // steady ns
  long deaf_seen = 0, stop_commands = 0;
  std::int64_t first_stop_tick = -1;
  double deaf_noticed_ms = -1;
  auto deaf_now = [&] {
    return !lockstep && hunter && last_obs_k >= 0 && obs_r->deadline_missed() > deaf_seen;
  };
  auto stop_wheels = [&] {
    deaf_seen = obs_r->deadline_missed();
    const double silent_s = static_cast<double>(steady_ns() - last_obs_at) * 1e-9;
    WheelCommand stop;
    stop.id = a.id;
    stop.tick = last_obs_k + static_cast<std::int64_t>(std::ceil(silent_s / period_s)) + 2;
    if (stop.tick > rules.max_tick()) return;
    to_msg(stop, cmd_msg);
    cmd_msg.obs_sent_wall_ns(0);
    cmd_msg.sent_wall_ns(wall_ns());
    cmd_w->write(cmd_msg);
    if (stop_commands++ == 0) {
      first_stop_tick = stop.tick;
      deaf_noticed_ms = silent_s * 1e3;
      log_line(who, "no observation for " + std::to_string(static_cast<int>(silent_s * 1e3)) +
                        " ms (deadline " + std::to_string(static_cast<int>(deadline_s * 1e3)) +
                        " ms): wheels stopped from tick " + std::to_string(stop.tick));
    }
  };
  auto watch_decision = [&] {
    if (!silent.update(0, dec_r->gone(), dec_r->gone_at_ns())) return;
    log_line(who,
             "the decision went silent (liveliness lost or lease expired); keeping its last stage "
             "and slot");
  };

  auto deadline = [&] { return steady_clock::now() + a.stall_timeout; };
  for (;;) {
    // The world's observation is the clock. A dead hunter hears nothing until a revive,
    // so it waits without a stall limit.
    // The first observation comes once every process is ready: the start-up limit.
    const auto until = !hunter       ? steady_clock::now() + hours(24 * 365)
                       : applied < 0 ? steady_clock::now() + a.startup_timeout
                                     : deadline();
    // Lockstep, alive: also the decision's output of the tick before the next one (read
    // below), so that the last of the two to arrive wakes it, once.
    const std::int64_t next_k = applied + 1;
    const bool want_decision = lockstep && hunter && next_k >= 1;
    const bool have = c.ses.signal().wait_all(
        until,
        [&]() -> std::uint64_t {
          drain();
          watch_neighbours();
          watch_decision();
          if (c.ses.finished() || a.stop->load() || (obs_by_tick.empty() && deaf_now())) return 0;
          std::uint64_t m = obs_by_tick.empty() ? obs_r->bit() : 0;
          if (m == 0 && want_decision && obs_by_tick.begin()->first == next_k &&
              !decisions.at(next_k - 1))
            m |= dec_r->bit();
          return m;
        },
        c.ses.control_bit());
    if (a.stop->load()) return kExitSignal;
    if (c.ses.finished() && obs_by_tick.empty()) break;
    if (obs_by_tick.empty() && deaf_now()) {
      stop_wheels();
      continue;
    }
    // Realtime: a hunter the world still knows waits (its wheels stopped) rather than fail.
    if (!have && obs_by_tick.empty() && !lockstep && obs_r->matched() >= 1) continue;
    if (!have && obs_by_tick.empty()) {
      log_line(who, "no observation from the world after tick " + std::to_string(applied) +
                        " within " + std::to_string(a.stall_timeout.count()) + " s");
      return kExitFault;
    }
    // Lockstep: every tick in order; realtime: act on the newest observation.
    const std::int64_t k = lockstep ? obs_by_tick.begin()->first : obs_by_tick.rbegin()->first;
    ObservationMsg om = std::move(obs_by_tick[k]);
    obs_by_tick.erase(obs_by_tick.begin(), obs_by_tick.upper_bound(k));
    last_obs_k = k;
    last_obs_at = steady_ns();
    deaf_seen = obs_r->deadline_missed();
    // Lockstep: every run-time event in force by tick k must be here before the tick's
    // topology is computed (the world counts them in the observation).
    if (lockstep && injected.count_up_to(k) < om.events_in_force() &&
        !c.ses.signal().wait_until(
            deadline(),
            [&] {
              drain();
              return injected.count_up_to(k) >= om.events_in_force() || c.ses.finished() ||
                     a.stop->load();
            },
            c.ses.control_bit())) {
      log_line(who,
               "stalled at tick " + std::to_string(k) + " waiting for the world's run-time events");
      return kExitFault;
    }
    if (a.stop->load()) return kExitSignal;
    advance(k);
    if (!hunter) continue;  // killed: the world sends nothing more until a revive

    // Every neighbour sample due by k that is not lost.
    // Here: the sample, and with contract_net its packet too.
    auto here = [&](const std::pair<int, std::int64_t>& key) {
      return buffered.count(key) && (!contract || cbuffered.count(key));
    };
    if (lockstep) {
      // Woken once, by the last of the due samples to arrive (Signal::wait_all).
      const auto missing = [&]() -> std::uint64_t {
        drain();
        if (c.ses.finished() || a.stop->load()) return 0;
        std::uint64_t m = 0;
        for (const auto& [key, at] : expected) {
          if (at > k) continue;
          const bool state_here = buffered.count(key) > 0;
          const bool packet_here = !contract || cbuffered.count(key) > 0;
          if (state_here && packet_here) continue;
          for (const auto& e : in)
            if (e.from == key.first)
              m |= (state_here ? 0 : e.reader->bit()) | (packet_here ? 0 : e.contract->bit());
        }
        return m;
      };
      if (!c.ses.signal().wait_all(deadline(), missing, c.ses.control_bit())) {
        std::string missing;
        for (const auto& [key, at] : expected)
          if (at <= k && !here(key))
            missing += " " + std::to_string(key.first) + "@" + std::to_string(key.second);
        log_line(who, "stalled at tick " + std::to_string(k) +
                          " waiting for neighbour samples (id@tick):" + missing);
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
      if (b == buffered.end() ||
          !here(it->first)) {  // realtime: not here yet, counted late, used when it comes
        const auto used = newest_used.find(it->first.first);
        if (used != newest_used.end() && used->second > it->first.second) {
          // Superseded (it may never come: a tick its sender skipped): no longer expected.
          counted_late.erase(it->first);
          it = expected.erase(it);
          continue;
        }
        if (counted_late.emplace(it->first, 1).second) ++late;
        ++it;
        continue;
      }
      counted_late.erase(it->first);
      if (!lockstep) {
        std::int64_t& n = newest_used.try_emplace(it->first.first, it->first.second).first->second;
        n = std::max(n, it->first.second);
      }
      hunter->receive(b->second);
      if (contract) {
        auto cb = cbuffered.find(it->first);
        hunter->receive_contract(cb->second);
        cbuffered.erase(cb);
      }
      ++age_hist[it->first.first][k - it->first.second];
      auto& ch = age_changes[it->first.first];
      if (ch.empty() || ch.back().second != k - it->first.second)
        ch.emplace_back(it->first.second, k - it->first.second);
      buffered.erase(b);
      it = expected.erase(it);
    }
    // Samples nobody expects (the rule lost them): dropped once their tick is applied.
    drop_buffered([&](const auto& key) { return key.second <= applied && !expected.count(key); });

    // The decision's output of tick k-1.
    agents::Steering steer;
    if (k >= 1) {
      const DecisionMsg* d = nullptr;
      if (lockstep) {
        if (!c.ses.signal().wait_until(
                deadline(),
                [&] {
                  drain();
                  return decisions.at(k - 1) || c.ses.finished() || a.stop->load();
                },
                dec_r->bit() | c.ses.control_bit())) {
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
      if (lockstep)
        decisions.drop_before(k - 1);
      else
        decisions.keep_newest_up_to(k - 1);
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
    if (contract_w) {
      to_msg(hs.contract, c_msg);
      c_msg.sent_wall_ns(wall_ns());
      contract_w->write(c_msg);
    }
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
  r["bad_samples"] = json::parse(drops.json());
  r["went_silent"] =
      json::parse(silent.json());  // sender id (0: the decision) -> wall ms of each loss
  r["stale_observations"] = stale_obs;
  if (a.rejoin_tick >= 0)
    r["rejoin_tick"] = a.rejoin_tick, r["ignored_before_rejoin"] = ignored_before_rejoin;
  if (stop_commands)
    r["deaf"] = {{"first_stop_tick", first_stop_tick},
                 {"noticed_after_ms", deaf_noticed_ms},
                 {"stop_commands", stop_commands}};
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
  auto obs_r = p.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(kTargetId),
                                                                  tick_topic_qos(c.rs, 64));
  auto cmd_w = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(
      cmd_topic(kTargetId), tick_topic_qos(c.rs, kTickTopicDepth));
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
  const SampleRules rules(s);
  DropCounts drops;
  TickGate gate;
  for (;;) {
    in.clear();
    // The first observation comes once every process is ready: the start-up limit.
    const bool have = c.ses.signal().wait_until(
        steady_clock::now() + (steps == 0 ? a.startup_timeout : a.stall_timeout),
        [&] { return !obs_r->empty() || c.ses.finished() || a.stop->load(); });
    if (a.stop->load()) return kExitSignal;
    if (c.ses.finished() && obs_r->empty()) break;
    if (!have) {
      log_line(who, "no observation from the world within " +
                        std::to_string(a.stall_timeout.count()) + " s");
      return kExitFault;
    }
    obs_r->drain(in);
    for (auto it = in.begin(); it != in.end();) {  // bad samples: dropped, counted
      from_msg(*it, obs);
      Drop why = rules.observation(obs, kTargetId);
      if (why == Drop::ok && !gate.accept(0, obs.tick)) why = Drop::old_tick;
      if (why != Drop::ok) {
        drops.add(obs_topic(kTargetId), why);
        it = in.erase(it);
      } else {
        ++it;
      }
    }
    if (in.empty()) continue;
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
  c.ses.report(json{{"steps", steps}, {"bad_samples", json::parse(drops.json())}}.dump());
  c.ses.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

}  // namespace corral::bus
