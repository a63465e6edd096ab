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
#include "corralPubSubTypes.h"
#include "corral/bus/convert.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/events.h"

namespace corral::bus {

using namespace std::chrono;

int run_decision(const ProcessArgs& a) {
  const std::string who = "decision";
  Session ses(a.bus, "decision", -1);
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
  for (int id : s.hunter_ids())
    in.push_back({id, p.reader<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(id), {true, 64})});
  auto dec_w = p.writer<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, {true, kTickTopicDepth});
  auto clock_r = p.reader<ClockMsg, ClockMsgPubSubType>(kClockTopic, {false, 8});
  const int consumers = static_cast<int>(s.hunters.size()) + 1;  // every hunter and the world
  CloseGuard guard{p};
  if (!ses.signal().wait_until(steady_clock::now() + a.startup_timeout, [&] {
        if (a.stop->load()) return true;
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

  auto drain = [&] {
    for (auto& x : in) {
      tmp.clear();
      x.reader->drain(tmp);
      for (const auto& m : tmp) {
        if (m.vid() != x.id) {
          ++bad_sender;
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
    for (const EventSpec* e : sched.at(k)) {
      topo.apply(*e, k);
      if (e->kind == EventKind::kill) {
        dec.forget(e->hunter);
        forgotten_before[e->hunter] = k;
        for (auto it = buffered.begin(); it != buffered.end();)
          it = (it->first.first == e->hunter && it->first.second < k) ? buffered.erase(it) : std::next(it);
        for (auto it = expected.begin(); it != expected.end();)
          it = (it->first.first == e->hunter && it->first.second < k) ? expected.erase(it) : std::next(it);
      }
    }
    for (int id : topo.live_ids()) expected[{id, k}] = 1;
    const std::int64_t usable = k - d_dec;
    if (lockstep) {
      // Woken once, by the last of the due states to arrive (Signal::wait_all).
      const bool ok = ses.signal().wait_all(steady_clock::now() + a.stall_timeout, [&]() -> std::uint64_t {
        drain();
        if (ses.finished() || a.stop->load()) return 0;
        std::uint64_t m = 0;
        for (const auto& [key, _] : expected)
          if (key.second <= usable && !buffered.count(key))
            for (const auto& x : in)
              if (x.id == key.first) m |= x.reader->bit();
        return m;
      }, ses.control_bit());
      if (a.stop->load()) return kExitSignal;
      if (ses.finished()) break;
      if (!ok) {
        std::string missing;
        for (const auto& [key, _] : expected)
          if (key.second <= usable && !buffered.count(key))
            missing += " " + std::to_string(key.first) + "@" + std::to_string(key.second);
        log_line(who, "stalled at tick " + std::to_string(k) + " waiting for hunter states (id@tick):" + missing);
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
  ses.report(nlohmann::json{{"ticks", k}, {"bad_sender_dropped", bad_sender}}.dump());
  ses.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

}  // namespace corral::bus
