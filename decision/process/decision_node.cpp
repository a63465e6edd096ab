// SPDX-License-Identifier: Apache-2.0
#include "decision_node.h"

#include <nlohmann/json.hpp>
#include <thread>

#include "corral/bus/convert.h"
#include "corral/bus/fleet.h"
#include "corral/bus/inject.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;
using namespace msg;

namespace {

BusOptions decision_bus(const ProcessArgs& a) {
  BusOptions bus = a.bus;
  bus.reserve_readers = std::max(bus.reserve_readers, 80);  // a state reader per hunter
  return bus;
}

}  // namespace

DecisionNode::DecisionNode(const ProcessArgs& a)
    : a_(a),
      ses_(decision_bus(a), "decision", -1),
      rs_(ses_.await_settings(a.scenario, a.startup_timeout, *a.stop)),
      s_(rs_.scenario),
      lockstep_(rs_.clock == ClockMode::lockstep),
      p_(ses_.participant()),
      guard_{p_},
      link_(s_),
      topo_(s_),
      events_(s_),
      rules_(s_) {
  for (int id : s_.hunter_ids())  // per-tick topics: the same QoS on both sides
    in_.push_back({id, p_.reader<SharedStateMsg, SharedStateMsgPubSubType>(
                           state_topic(id), tick_topic_qos(rs_, 64))});
  dec_w_ = p_.writer<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic,
                                                         tick_topic_qos(rs_, kTickTopicDepth));
  clock_r_ = p_.reader<ClockMsg, ClockMsgPubSubType>(kClockTopic, tick_topic_qos(rs_, 64));
}

bool DecisionNode::await_matched() {
  const int consumers = static_cast<int>(s_.hunters.size()) + 1;  // every hunter and the world
  return ses_.signal().wait_until(steady_clock::now() + a_.startup_timeout, [&] {
    if (a_.stop->load()) return true;
    // Realtime, a restart: the world's clock already runs; a lost hunter never matches.
    if (!lockstep_ && !clock_r_->empty() && dec_w_->matched() >= 1) return true;
    if (dec_w_->matched() < consumers) return false;
    for (const auto& x : in_)
      if (x.reader->matched() < 1) return false;
    return true;
  });
}

void DecisionNode::drain() {
  std::vector<ControlMsg> ctl;
  ses_.take_events(ctl);
  for (const auto& m : ctl)
    if (m.kind() == kEventInForce) add_event_in_force(events_, m, applied_, lockstep_);
  std::vector<SharedStateMsg> tmp;
  for (auto& x : in_) {
    silent_.watch(x.id, *x.reader, who_, "hunter " + std::to_string(x.id));
    tmp.clear();
    x.reader->drain(tmp);
    for (const auto& m : tmp) {
      const SharedState st = from_msg(m);
      Drop why = rules_.state(st, x.id);
      if (why == Drop::ok && !gate_.accept(x.id, m.tick_k())) why = Drop::old_tick;
      if (why != Drop::ok) {
        if (why == Drop::wrong_sender || why == Drop::unknown_id) ++bad_sender_;
        drops_.add(state_topic(x.id), why);
        continue;
      }
      link_.offer(st);
    }
  }
  std::vector<ClockMsg> clk;
  clock_r_->drain(clk);
  for (const auto& c : clk)
    if (c.tick_k() >= clock_tick_) {
      clock_tick_ = c.tick_k();
      clock_events_ = c.events_in_force();
    }
}

// Every tick's events up to k (realtime may skip ticks), and what each tick expects.
void DecisionNode::advance(std::int64_t k) {
  for (std::int64_t t = applied_ + 1; t <= k; ++t) {
    for (const EventSpec* e : events_.at(t)) {
      topo_.apply(*e, t);
      link_.apply(*e, t);
      if (e->kind == EventKind::kill || e->kind == EventKind::revive)
        log_line(who_, "tick " + std::to_string(t) + ": hunter " + std::to_string(e->hunter) +
                           (e->kind == EventKind::kill ? " gone" : " back") +
                           ": slots re-assigned over the live hunters");
    }
    link_.expect(t);
  }
  applied_ = std::max(applied_, k);
}

// Tick k may run once the world started it and every run-time event in force by k is
// here (lockstep; realtime: the newest tick the world started). False: stop or finish.
bool DecisionNode::wait_tick(std::int64_t k) {
  ses_.signal().wait_until(
      steady_clock::now() + (k == 0 ? a_.startup_timeout : a_.stall_timeout), [&] {
        drain();
        return (clock_tick_ >= k && events_.runtime_up_to(clock_tick_) >= clock_events_) ||
               ses_.finished() || a_.stop->load();
      });
  return !a_.stop->load() && !ses_.finished() && clock_tick_ >= k;
}

std::uint64_t DecisionNode::missing_bits(std::int64_t k) const {
  std::uint64_t m = 0;
  link_.for_each_missing(k, [&](int id, std::int64_t) {
    for (const auto& x : in_)
      if (x.id == id) m |= x.reader->bit();
  });
  return m;
}

std::string DecisionNode::missing_text(std::int64_t k) const {
  std::string out;
  link_.for_each_missing(k, [&](int id, std::int64_t t) {
    out += " " + std::to_string(id) + "@" + std::to_string(t);
  });
  return out;
}

int DecisionNode::run() {
  if (!await_matched()) {
    log_line(who_, "timed out waiting for the hunters and the world to match");
    ses_.status(kFailed, "startup timeout");
    return kExitFault;
  }
  if (a_.stop->load()) return kExitSignal;
  ses_.status(kReady);
  std::int64_t k = 0;
  for (;; ++k) {
    if (!wait_tick(k)) break;
    if (!lockstep_) k = std::max(k, clock_tick_);
    advance(k);
    // Lockstep: woken once, by the last of the due states to arrive (Signal::wait_all).
    const bool ok = !lockstep_ || ses_.signal().wait_all(
                                      steady_clock::now() + a_.stall_timeout,
                                      [&]() -> std::uint64_t {
                                        drain();
                                        if (ses_.finished() || a_.stop->load()) return 0;
                                        return missing_bits(k);
                                      },
                                      ses_.control_bit());
    if (a_.stop->load() || ses_.finished()) break;
    if (!ok) {
      log_line(who_, "stalled at tick " + std::to_string(k) +
                         " waiting for hunter states (id@tick):" + missing_text(k));
      return kExitFault;
    }
    to_msg(link_.step(k, topo_.live_ids()), out_);
    out_.sent_wall_ns(wall_ns());
    dec_w_->write(out_);
  }
  if (a_.stop->load()) return kExitSignal;
  if (!ses_.finished()) {
    log_line(who_, "no tick from the world after tick " + std::to_string(k - 1) + " within " +
                       std::to_string(a_.stall_timeout.count()) + " s");
    return kExitFault;
  }
  return report(k);
}

int DecisionNode::report(std::int64_t k) {
  ses_.report(nlohmann::json{{"ticks", k},
                             {"bad_sender_dropped", bad_sender_},
                             {"bad_samples", nlohmann::json::parse(drops_.json())},
                             {"went_silent", nlohmann::json::parse(silent_.json())}}
                  .dump());
  ses_.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));
  return kExitOk;
}

int run_decision(const ProcessArgs& a) {
  return DecisionNode(a).run();
}

}  // namespace corral::bus
