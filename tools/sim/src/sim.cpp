// SPDX-License-Identifier: Apache-2.0
// The oracle: every core object of a run in one process, one tick at a time in the order
// of docs/MODEL.md §8, through the same units the processes call (eval::Referee for the
// world's side, agents::Receiver for each hunter's, decision::Link for the decision's),
// so that a lockstep run of the processes equals it byte for byte.
#include "corral/sim/sim.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <vector>

#include "corral/agents/receiver.h"
#include "corral/common/events.h"
#include "corral/decision/link.h"
#include "corral/eval/referee.h"
#include "corral/world/target.h"
#include "corral/world/trajectory.h"

namespace corral::sim {

const char* decision_csv_header() {
  return "tick,t,stage,strength_search,strength_approach,strength_hunt";
}

void write_decision_row(std::ostream& os, const decision::DecisionOutput& o, double dt_s) {
  std::string row = std::to_string(o.tick) + ",";
  world::append_number(row, static_cast<double>(o.tick) * dt_s);
  row += ',';
  row += decision::to_string(o.stage);
  for (double v : o.strength) {
    row += ',';
    world::append_number(row, v);
  }
  row += '\n';
  os << row;
}

namespace {

// Rows of the oracle's ring of hunter steps: every sample the topology in force at the
// start delivers is due within max_age ticks of its sending (a later change of an edge
// only makes the receivers copy what is due after that).
std::size_t ring_depth(const Topology& topo) {
  return static_cast<std::size_t>(std::clamp<std::int64_t>(topo.max_age_ticks() + 2, 2, 64));
}

class Oracle {
 public:
  Oracle(const Scenario& s, const SimOptions& opt);
  SimResult run();

 private:
  void apply_events(std::int64_t k);
  void observe(std::int64_t k);
  void step_hunters(std::int64_t k);
  void send(std::int64_t k);
  void decide(std::int64_t k);

  const Scenario& s_;
  const SimOptions& opt_;
  eval::Referee ref_;
  const world::World& w_;
  const std::vector<world::Vehicle>& vs_;
  const std::size_t nv_;
  EventTimeline events_;
  decision::Link link_;
  world::TargetBehaviour target_;
  // By vehicle index (index 0 is the target, which has none).
  std::vector<std::optional<agents::Receiver>> rx_;
  std::vector<Observation> obs_;
  // Each hunter's output of tick k, read in place: in ring_[k % ring_.size()], kept until
  // its samples are due (the receivers use them from there instead of copying them).
  std::vector<std::vector<agents::HunterStep>> ring_;
  std::vector<agents::HunterStep>* steps_ = nullptr;  // the tick's row of ring_
  std::vector<const WheelCommand*> cmd_;
  std::vector<WheelCommand> missed_;  // a hunter that misses the tick: wheels stopped
  WheelCommand target_cmd_;
  SimResult res_;
};

Oracle::Oracle(const Scenario& s, const SimOptions& opt)
    : s_(s),
      opt_(opt),
      ref_(s, opt.csv),
      w_(ref_.world()),
      vs_(w_.vehicles()),
      nv_(vs_.size()),
      events_(s),
      link_(s),
      target_(s),
      rx_(nv_),
      obs_(nv_),
      ring_(ring_depth(ref_.topology()), std::vector<agents::HunterStep>(nv_)),
      cmd_(nv_, nullptr),
      missed_(nv_) {
  for (std::size_t i = 1; i < nv_; ++i) rx_[i].emplace(s_, vs_[i].id);
}

// Events of tick k, before anything else of it (§2).
void Oracle::apply_events(std::int64_t k) {
  for (const EventSpec* e : events_.at(k)) {
    ref_.apply(*e, k);
    for (std::size_t i = 1; i < nv_; ++i) rx_[i]->apply(*e, k);
    link_.apply(*e, k);
  }
  link_.expect(k);
}

// Step 2's inputs: what is due for each live hunter, and every observation (they read
// only the world at tick k).
void Oracle::observe(std::int64_t k) {
  for (std::size_t i = 1; i < nv_; ++i) {
    agents::Receiver& r = *rx_[i];
    if (!r.alive()) continue;
    r.deliver(k);
    w_.observe(vs_[i].id, obs_[i]);
  }
  // The target: only the part of its observation its behaviour reads.
  if (target_.senses_surroundings())
    w_.observe(kTargetId, obs_[0]);
  else
    w_.observe_self(kTargetId, obs_[0]);
}

// Step 2: every live hunter, then the target, under the decision's output of k-1.
void Oracle::step_hunters(std::int64_t k) {
  const decision::DecisionOutput& steering = link_.last();
  const Topology& topo = ref_.topology();
  steps_ = &ring_[static_cast<std::size_t>(k) % ring_.size()];
  std::vector<agents::HunterStep>& steps = *steps_;
  for (std::size_t i = 1; i < nv_; ++i) {
    cmd_[i] = nullptr;
    agents::Receiver& r = *rx_[i];
    if (!r.alive()) continue;
    if (r.misses(k)) {
      missed_[i] = WheelCommand{k, vs_[i].id, 0.0, 0.0, Vec2(0, 0)};
      cmd_[i] = &missed_[i];
      continue;
    }
    r.hunter().step(obs_[i], agents::Steering::of(steering, vs_[i].id), topo, steps[i]);
    cmd_[i] = &steps[i].command;
    ++res_.stats.hunter_steps;
  }
  target_cmd_ = target_.step(obs_[0]);
  cmd_[0] = &target_cmd_;
}

// Each hunter's samples of tick k: every receiver takes what it expects of them under the
// rule (it alone says when it may use them), and the decision all of them.
void Oracle::send(std::int64_t k) {
  const Topology& topo = ref_.topology();
  const bool contract = s_.strategy == StrategyKind::contract_net;
  const std::vector<agents::HunterStep>& steps = *steps_;
  // The row of tick k is written again at step 2 of tick k + depth, after that tick's
  // deliveries (step 1): valid through k + depth - 1 with a margin of one.
  const std::int64_t valid_through = k + static_cast<std::int64_t>(ring_.size()) - 1;
  const auto sent = [&](int from) {
    const std::size_t j = static_cast<std::size_t>(w_.index_of(from));
    if (!rx_[j]->alive() || rx_[j]->misses(k)) return agents::Receiver::Sent{};
    return agents::Receiver::Sent{&steps[j].shared, contract ? &steps[j].contract : nullptr,
                                  valid_through};
  };
  for (std::size_t i = 1; i < nv_; ++i) rx_[i]->expect(k, topo, sent);
  for (std::size_t i = 1; i < nv_; ++i)
    if (rx_[i]->alive() && !rx_[i]->misses(k)) link_.offer(steps[i].shared);
}

// Step 3: the decision's output of tick k steers tick k+1.
void Oracle::decide(std::int64_t k) {
  const decision::DecisionOutput& o = link_.step(k, ref_.topology().live_ids());
  if (opt_.decision_csv) write_decision_row(*opt_.decision_csv, o, s_.dt_s);
}

SimResult Oracle::run() {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt_.decision_csv) *opt_.decision_csv << decision_csv_header() << '\n';
  for (std::int64_t k = 0;; ++k) {
    apply_events(k);
    // Step 1: the state at tick k, collisions and capture.
    const bool ended = ref_.evaluate();
    const bool stop = opt_.stop && opt_.stop->load(std::memory_order_relaxed);
    if (ended || stop) {
      ref_.end(k, link_.last().stage, stop);
      break;
    }
    observe(k);
    step_hunters(k);
    send(k);
    // Metrics and the trajectory of tick k under output k-1, before step 3 replaces it.
    ref_.commit(k, cmd_, link_.last());
    decide(k);
    if (opt_.on_tick_hash) opt_.on_tick_hash(k, eval::TickHasher::of_tick(k, vs_, cmd_));
    ref_.step(cmd_);  // step 4: integrate to k+1
  }
  res_.outcome = ref_.finish();
  res_.stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res_;
}

}  // namespace

SimResult run_oracle(const Scenario& s, const SimOptions& opt) {
  return Oracle(s, opt).run();
}

}  // namespace corral::sim
