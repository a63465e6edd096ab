// SPDX-License-Identifier: Apache-2.0
// `corral decision`: the fuzzy decision layer as its own process.
//
//   state/<j> readers (every hunter) --> decision::Decision::step(k) --> decision writer
//
// In lockstep, tick k runs once every live hunter's state sent at k - d_dec is here
// (the hunters -> decision link has no loss, hunting-model.md section 2); in realtime
// it runs on the world's clock with the newest states.
#include <nlohmann/json.hpp>
#include <thread>

#include "corral.h"
#include "corral/bus/convert.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/events.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;

int run_decision(const ProcessArgs& a) {
  const std::string who = "decision";
  BusOptions bus = a.bus;
  bus.reserve_readers =
      std::max(bus.reserve_readers, 80);  // a state reader per hunter, known later
  Session ses(bus, "decision", -1);
  const RunSettings rs = ses.await_settings(a.scenario, a.startup_timeout, *a.stop);
  const Scenario& s = rs.scenario;
  const bool lockstep = rs.clock == ClockMode::lockstep;
  Participant& p = ses.participant();
  using namespace msg;
  struct In {
    int id;
    std::unique_ptr<Reader<SharedStateMsg>> reader;
  };
  std::vector<In> in;
  // Per-tick topics: the same QoS on both sides (fleet.h tick_topic_qos).
  for (int id : s.hunter_ids())
    in.push_back({id, p.reader<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(id),
                                                                         tick_topic_qos(rs, 64))});
  auto dec_w = p.writer<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic,
                                                            tick_topic_qos(rs, kTickTopicDepth));
  auto clock_r = p.reader<ClockMsg, ClockMsgPubSubType>(kClockTopic, {false, 8});
  auto fleet_r = p.reader<FleetMsg, FleetMsgPubSubType>(kFleetTopic, {true, 64});
  const int consumers = static_cast<int>(s.hunters.size()) + 1;  // every hunter and the world
  CloseGuard guard{p};
  if (!ses.signal().wait_until(steady_clock::now() + a.startup_timeout, [&] {
        if (a.stop->load()) return true;
        // Realtime, a restart: the world's clock already runs; a lost hunter never matches.
        if (!lockstep && !clock_r->empty() && dec_w->matched() >= 1) return true;
        if (dec_w->matched() < consumers) return false;
        for (const auto& x : in)
          if (x.reader->matched() < 1) return false;
        return true;
      })) {
    log_line(who, "timed out waiting for the hunters and the world to match");
    ses.status(kFailed, "startup timeout");
    return kExitFault;
  }
  if (a.stop->load()) return kExitSignal;
  ses.status(kReady);

  decision::Decision dec(s);
  Topology topo(s);
  const world::EventSchedule sched(s);
  const std::int64_t d_dec = dec.delay_ticks();
  Keyed<SharedState> buffered;
  std::map<std::pair<int, std::int64_t>, char> expected;  // (hunter, tick) a live hunter sends
  std::vector<SharedStateMsg> tmp;
  std::vector<ClockMsg> clk;
  long bad_sender = 0;
  std::map<int, std::int64_t> forgotten_before;  // hunter -> tick of its last kill
  DecisionMsg out;
  std::int64_t clock_tick = -1;
  const SampleRules rules(s);
  DropCounts drops;
  TickGate gate;
  // The world's word on lost / rejoined hunters (fleet.h), applied at its tick.
  std::map<std::int64_t, std::vector<EventSpec>> fleet_events;
  std::vector<FleetMsg> fleet_in;
  std::int64_t applied = -1;  // last tick whose events were applied
  auto apply_one = [&](const EventSpec& e, std::int64_t t) {
    topo.apply(e, t);
    if (e.kind == EventKind::kill) {
      dec.forget(e.hunter);
      forgotten_before[e.hunter] = t;
      for (auto it = buffered.begin(); it != buffered.end();)
        it = (it->first.first == e.hunter && it->first.second < t) ? buffered.erase(it)
                                                                   : std::next(it);
      for (auto it = expected.begin(); it != expected.end();)
        it = (it->first.first == e.hunter && it->first.second < t) ? expected.erase(it)
                                                                   : std::next(it);
    }
  };
  SilenceLog silent;
  auto drain_fleet = [&] {
    for (const auto& e : in) silent.watch(e.id, *e.reader, who, "hunter " + std::to_string(e.id));
    take_fleet(*fleet_r, rules, drops, fleet_in);
    for (const auto& m : fleet_in) {
      log_line(who, std::string("hunter ") + std::to_string(m.vid()) +
                        (m.kind() == kFleetLost ? " lost" : " rejoined") + " at tick " +
                        std::to_string(m.tick_k()) + ": slots re-assigned over the live hunters");
      if (m.tick_k() <= applied)
        apply_one(fleet_event(m), m.tick_k());
      else
        fleet_events[m.tick_k()].push_back(fleet_event(m));
    }
  };

  auto drain = [&] {
    drain_fleet();
    for (auto& x : in) {
      tmp.clear();
      x.reader->drain(tmp);
      for (const auto& m : tmp) {
        Drop why = rules.state(from_msg(m), x.id);
        if (why == Drop::ok && !gate.accept(x.id, m.tick_k())) why = Drop::old_tick;
        if (why != Drop::ok) {
          if (why == Drop::wrong_sender || why == Drop::unknown_id) ++bad_sender;
          drops.add(state_topic(x.id), why);
          continue;
        }
        auto f = forgotten_before.find(x.id);
        if (f != forgotten_before.end() && m.tick_k() < f->second) continue;  // sent before a kill
        buffered[{x.id, m.tick_k()}] = from_msg(m);
      }
    }
    clk.clear();
    clock_r->drain(clk);
    for (const auto& c : clk) clock_tick = std::max(clock_tick, c.tick_k());
  };

  std::int64_t k = 0;
  for (;; ++k) {
    if (!lockstep) {
      // Realtime: tick k when the world's clock reaches it.
      ses.signal().wait_until(steady_clock::now() + a.stall_timeout, [&] {
        drain();
        return clock_tick >= k || ses.finished() || a.stop->load();
      });
      if (a.stop->load()) return kExitSignal;
      if (ses.finished()) break;
      k = std::max(k, clock_tick);
    }
    // Every tick's events up to k (realtime may skip ticks), the world's word included.
    drain_fleet();
    for (std::int64_t t = applied + 1; t <= k; ++t) {
      for (const EventSpec* e : sched.at(t)) apply_one(*e, t);
      if (auto f = fleet_events.find(t); f != fleet_events.end()) {
        for (const EventSpec& e : f->second) apply_one(e, t);
        fleet_events.erase(f);
      }
    }
    applied = std::max(applied, k);
    for (int id : topo.live_ids()) expected[{id, k}] = 1;
    const std::int64_t usable = k - d_dec;
    if (lockstep) {
      // Woken once, by the last of the due states to arrive (Signal::wait_all). Tick 0
      // starts once every process is ready: the start-up limit.
      const bool ok = ses.signal().wait_all(
          steady_clock::now() + (k == 0 ? a.startup_timeout : a.stall_timeout),
          [&]() -> std::uint64_t {
            drain();
            if (ses.finished() || a.stop->load()) return 0;
            std::uint64_t m = 0;
            for (const auto& [key, _] : expected)
              if (key.second <= usable && !buffered.count(key))
                for (const auto& x : in)
                  if (x.id == key.first) m |= x.reader->bit();
            return m;
          },
          ses.control_bit());
      if (a.stop->load()) return kExitSignal;
      if (ses.finished()) break;
      if (!ok) {
        std::string missing;
        for (const auto& [key, _] : expected)
          if (key.second <= usable && !buffered.count(key))
            missing += " " + std::to_string(key.first) + "@" + std::to_string(key.second);
        log_line(who, "stalled at tick " + std::to_string(k) +
                          " waiting for hunter states (id@tick):" + missing);
        return kExitFault;
      }
    } else {
      drain();
    }
    // Hand over, in send order, everything sent at or before k - d_dec.
    std::vector<std::pair<std::int64_t, int>> order;
    for (const auto& [key, st] : buffered)
      if (key.second <= usable) order.emplace_back(key.second, key.first);
    std::sort(order.begin(), order.end());
    for (const auto& [t, id] : order) {
      dec.receive(buffered[{id, t}]);
      buffered.erase({id, t});
      expected.erase({id, t});
    }
    for (auto it = expected.begin(); it != expected.end();)
      it = it->first.second <= usable ? expected.erase(it) : std::next(it);
    const decision::DecisionOutput& o = dec.step(k, topo.live_ids());
    to_msg(o, out);
    out.sent_wall_ns(wall_ns());
    dec_w->write(out);
    if (ses.finished()) break;
  }
  ses.report(nlohmann::json{{"ticks", k},
                            {"bad_sender_dropped", bad_sender},
                            {"bad_samples", nlohmann::json::parse(drops.json())},
                            {"went_silent", nlohmann::json::parse(silent.json())}}
                 .dump());
  ses.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

}  // namespace corral::bus
