// SPDX-License-Identifier: Apache-2.0
#include "vehicle_node.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "contract_bus.h"
#include "corral/bus/convert.h"
#include "corral/bus/inject.h"
#include "corral/bus/tick_filter.h"
#include "corral/world/target.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;
using nlohmann::json;
using namespace msg;

const DecisionMsg* DecisionInbox::at(std::int64_t k) const {
  const auto it = by_tick_.find(k);
  return it == by_tick_.end() ? nullptr : &it->second;
}

const DecisionMsg* DecisionInbox::newest_up_to(std::int64_t k) const {
  const auto it = by_tick_.upper_bound(k);
  return it == by_tick_.begin() ? nullptr : &std::prev(it)->second;
}

void DecisionInbox::trim(std::int64_t k, bool lockstep) {
  auto keep = by_tick_.lower_bound(k);
  if (!lockstep) {
    keep = by_tick_.upper_bound(k);
    if (keep == by_tick_.begin()) return;
    keep = std::prev(keep);
  }
  by_tick_.erase(by_tick_.begin(), keep);
}

namespace {

/// A hunter's readers: one per in-neighbour beyond its own few (bus.h reserve_readers).
BusOptions vehicle_bus(const ProcessArgs& a) {
  BusOptions o = a.bus;
  o.reserve_readers = std::max(o.reserve_readers, 16);
  return o;
}

int known_hunter(const Scenario& s, int id) {
  if (s.hunter_index(id) < 0)
    throw BusError("hunter " + std::to_string(id) + " is not in scenario '" + s.name + "'", true);
  return id;
}

}  // namespace

VehicleNode::VehicleNode(const ProcessArgs& a)
    : a_(a),
      who_("vehicle " + std::to_string(a.id)),
      ses_(vehicle_bus(a), "vehicle", a.id),
      rs_(ses_.await_settings(a.scenario, a.startup_timeout, *a.stop)),
      s_(rs_.scenario),
      lockstep_(rs_.clock == ClockMode::lockstep),
      contract_(s_.strategy == StrategyKind::contract_net),
      p_(ses_.participant()),
      contract_qos_(tick_topic_qos(rs_, 64)),
      guard_{p_},
      rx_(s_, known_hunter(s_, a.id)),
      topo_(s_),
      events_(s_),
      joining_(a.rejoin_tick != -1),
      rules_(s_),
      period_s_(s_.dt_s / (rs_.rate > 0 ? rs_.rate : 1.0)) {
  contract_qos_.deadline_s = 0;  // contract_net: a packet when there is news, not every tick
  obs_r_ =
      p_.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(a.id), tick_topic_qos(rs_, 64));
  dec_r_ = p_.reader<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, tick_topic_qos(rs_, 256));
  cmd_w_ = p_.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(
      cmd_topic(a.id), tick_topic_qos(rs_, kTickTopicDepth));
  state_w_ = p_.writer<SharedStateMsg, SharedStateMsgPubSubType>(
      state_topic(a.id), tick_topic_qos(rs_, kTickTopicDepth));
  if (contract_)
    contract_w_ =
        p_.writer<ContractMsg, ContractMsgPubSubType>(contract_topic(a.id), contract_qos_);
  // The topology enforced with DDS means: readers only for in-neighbours, each filtered to
  // the ticks its edge exists (an edge added by an event is filtered until then).
  for (const auto& [j, since] : potential_in_edges(s_, a.id)) add_in_edge(j, since);
  out_readers_ = static_cast<int>(potential_out_edges(s_, a.id).size()) + 1;  // + the decision
  rx_.track_ages(true);
}

void VehicleNode::add_in_edge(int from, std::int64_t since) {
  InEdge e{from, since, nullptr, nullptr, 0};
  e.reader = p_.reader<SharedStateMsg, SharedStateMsgPubSubType>(
      state_topic(from), tick_topic_qos(rs_, 64), kTickFilterExpression, {std::to_string(since)});
  if (contract_)  // its contract packets travel the same edge, with the same filter
    e.contract = p_.reader<ContractMsg, ContractMsgPubSubType>(
        contract_topic(from), contract_qos_, kTickFilterExpression, {std::to_string(since)});
  in_.push_back(std::move(e));
}

// Ready when every entity is matched with its counterpart. A process that joins a run
// already going (a restart, or decisions already published) waits only for the world and
// the decision: a neighbour may be gone, and durability brings the samples either way.
bool VehicleNode::matched() {
  if (obs_r_->matched() < 1 || dec_r_->matched() < 1 || cmd_w_->matched() < 1) return false;
  if (!joining_ && !lockstep_ && !dec_r_->empty()) joining_ = true;
  if (joining_) return true;
  if (state_w_->matched() < out_readers_) return false;
  for (const auto& e : in_)
    if (e.reader->matched() < 1 || (e.contract && e.contract->matched() < 1)) return false;
  return !contract_w_ || contract_w_->matched() >= out_readers_ - 1;  // the decision reads none
}

int VehicleNode::start() {
  if (!ses_.signal().wait_until(steady_clock::now() + a_.startup_timeout,
                                [&] { return matched() || a_.stop->load(); })) {
    log_line(who_, "timed out waiting for the world, the decision and its neighbours to match");
    ses_.status(kFailed, "startup timeout");
    return kExitFault;
  }
  if (a_.stop->load()) return kExitSignal;
  ses_.status(kReady);
  announced_ = true;
  return -1;
}

// ---------------------------------------------------------------------------------------
// Input: everything that arrived, validated (validate.h: bad samples dropped, counted).

void VehicleNode::drain_events() {
  std::vector<ControlMsg> ctl;
  ses_.take_events(ctl);
  for (const auto& m : ctl) {
    if (m.kind() != kEventInForce || !add_event_in_force(events_, m, applied_, lockstep_)) continue;
    if (m.hunter_id() != a_.id) continue;
    if (m.event_kind() == static_cast<int>(EventKind::revive))
      revived_self_ = std::max(revived_self_, m.tick_k());
    if (m.event_kind() != static_cast<int>(EventKind::kill)) continue;
    killed_self_ = std::max(killed_self_, m.tick_k());
    if (announced_ && a_.rejoin_tick == -1) {
      // Declared lost while running: announce again, to rejoin with empty memory.
      log_line(who_, "the world declared this hunter lost at tick " + std::to_string(m.tick_k()) +
                         "; rejoining");
      ses_.status(kReady, "rejoin");
    }
  }
}

void VehicleNode::drain_observations() {
  std::vector<ObservationMsg> in;
  obs_r_->drain(in);
  const std::int64_t now_ns = wall_ns();
  for (auto& m : in) {
    Observation o;
    from_msg(m, o);
    Drop why = rules_.observation(o, a_.id);
    if (why == Drop::ok && !gate_.accept(0, o.tick)) why = Drop::old_tick;
    if (why != Drop::ok) {
      drops_.add(obs_topic(a_.id), why);
      continue;
    }
    if (!lockstep_ && now_ns - m.sent_wall_ns() > 1000000000LL) {  // realtime: older than 1 s
      ++stale_obs_;
      continue;
    }
    obs_by_tick_[m.tick_k()] = std::move(m);
  }
}

void VehicleNode::drain_decisions() {
  std::vector<DecisionMsg> in;
  dec_r_->drain(in);
  for (auto& m : in) {
    Drop why = rules_.decision(from_msg(m), m.stage());
    if (why == Drop::ok && !gate_.accept(-1, m.tick_k())) why = Drop::old_tick;
    if (why != Drop::ok)
      drops_.add(kDecisionTopic, why);
    else
      decisions_.add(std::move(m));
  }
}

void VehicleNode::drain_neighbours() {
  std::vector<SharedStateMsg> st;
  std::vector<ContractMsg> cp;
  for (auto& e : in_) {
    silent_.watch(e.from, *e.reader, who_, "neighbour hunter " + std::to_string(e.from));
    st.clear();
    e.reader->drain(st);
    for (const auto& m : st) {
      const SharedState x = from_msg(m);
      Drop why = rules_.state(x, e.from);
      if (why == Drop::ok && !gate_.accept(e.from, m.tick_k())) why = Drop::old_tick;
      if (why != Drop::ok) {
        if (why == Drop::wrong_sender || why == Drop::unknown_id) ++e.foreign;
        drops_.add(state_topic(e.from), why);
        continue;
      }
      ++received_from_[e.from];
      rx_.offer(x);
    }
    if (!e.contract) continue;
    cp.clear();
    e.contract->drain(cp);
    for (const auto& m : cp) {
      if (m.vid() != e.from) {
        ++e.foreign;
        continue;
      }
      rx_.offer(from_msg(m));
    }
  }
}

void VehicleNode::drain() {
  drain_events();
  drain_observations();
  drain_decisions();
  drain_neighbours();
  if (silent_.update(0, dec_r_->gone(), dec_r_->gone_at_ns()))
    log_line(who_,
             "the decision went silent (liveliness lost or lease expired); keeping its last stage "
             "and slot");
}

// Observation k is this process's: a restart ignores what the world sent its predecessor
// (before --rejoin-tick, or before the revive the world declared for it).
bool VehicleNode::own(std::int64_t k) const {
  if (a_.rejoin_tick >= 0) return k >= a_.rejoin_tick;
  if (a_.rejoin_tick == kRejoinAfterLoss) return revived_self_ > killed_self_ && k >= revived_self_;
  return true;
}

// ---------------------------------------------------------------------------------------
// A tick.

// The world's observation is the clock. A dead hunter hears nothing until a revive, so it
// waits without a stall limit; the first observation comes once every process is ready.
VehicleNode::Wait VehicleNode::wait_observation() {
  const auto until = !rx_.alive()   ? steady_clock::now() + hours(24 * 365)
                     : applied_ < 0 ? steady_clock::now() + a_.startup_timeout
                                    : steady_clock::now() + a_.stall_timeout;
  // Lockstep, alive: also the decision's output of the tick before the next one (read
  // below), so that the last of the two to arrive wakes it, once.
  const std::int64_t next_k = applied_ + 1;
  const bool want_decision = lockstep_ && rx_.alive() && next_k >= 1;
  const bool have = ses_.signal().wait_all(
      until,
      [&]() -> std::uint64_t {
        drain();
        if (ses_.finished() || a_.stop->load() || (obs_by_tick_.empty() && deaf_now())) return 0;
        std::uint64_t m = obs_by_tick_.empty() ? obs_r_->bit() : 0;
        if (m == 0 && want_decision && obs_by_tick_.begin()->first == next_k &&
            !decisions_.at(next_k - 1))
          m |= dec_r_->bit();
        return m;
      },
      ses_.control_bit());
  if (a_.stop->load()) return Wait::stop;
  if (ses_.finished() && obs_by_tick_.empty()) return Wait::finished;
  if (obs_by_tick_.empty() && deaf_now()) return Wait::deaf;
  if (!obs_by_tick_.empty()) return Wait::observation;
  // Realtime: a hunter the world still knows waits (its wheels stopped) rather than fail.
  if (!have && !lockstep_ && obs_r_->matched() >= 1) return Wait::idle;
  return have ? Wait::idle : Wait::stalled;
}

// Lockstep: every run-time event in force by tick k must be here before the tick's topology
// is computed (the world counts them in the observation).
bool VehicleNode::wait_events(std::int64_t k, std::int64_t in_force) {
  if (!lockstep_ || events_.runtime_up_to(k) >= in_force) return true;
  return ses_.signal().wait_until(
      steady_clock::now() + a_.stall_timeout,
      [&] {
        drain();
        return events_.runtime_up_to(k) >= in_force || ses_.finished() || a_.stop->load();
      },
      ses_.control_bit());
}

// Every tick's events up to k (realtime may skip ticks), then what each tick expects.
void VehicleNode::advance(std::int64_t k) {
  for (std::int64_t t = applied_ + 1; t <= k; ++t) {
    for (const EventSpec* e : events_.at(t)) {
      topo_.apply(*e, t);
      rx_.apply(*e, t);
      // An edge into this hunter that it has no reader for: one, from this tick on.
      if (e->kind == EventKind::edge && e->edge.to == a_.id &&
          std::none_of(in_.begin(), in_.end(),
                       [&](const InEdge& x) { return x.from == e->edge.from; }))
        add_in_edge(e->edge.from, t);
    }
    rx_.expect(t, topo_);
  }
  applied_ = std::max(applied_, k);
}

// Lockstep: woken once, by the last of the due samples to arrive (Signal::wait_all).
bool VehicleNode::wait_neighbours(std::int64_t k) {
  const auto bits = [&]() -> std::uint64_t {
    drain();
    if (ses_.finished() || a_.stop->load()) return 0;
    std::uint64_t m = 0;
    rx_.for_each_missing(k, [&](int from, std::int64_t, bool state, bool packet) {
      for (const auto& e : in_)
        if (e.from == from)
          m |= (state ? e.reader->bit() : 0) | (packet && e.contract ? e.contract->bit() : 0);
    });
    return m;
  };
  if (ses_.signal().wait_all(steady_clock::now() + a_.stall_timeout, bits, ses_.control_bit()))
    return true;
  std::string missing;
  rx_.for_each_missing(k, [&](int from, std::int64_t t, bool, bool) {
    missing += " " + std::to_string(from) + "@" + std::to_string(t);
  });
  log_line(who_, "stalled at tick " + std::to_string(k) +
                     " waiting for neighbour samples (id@tick):" + missing);
  return false;
}

// The decision's output of tick k-1: lockstep waits for exactly it; realtime takes the
// newest at or before it. Null: none (tick 0, or nothing yet), or the run stops.
const DecisionMsg* VehicleNode::wait_decision(std::int64_t k) {
  if (k < 1) return nullptr;
  if (lockstep_ && !ses_.signal().wait_until(
                       steady_clock::now() + a_.stall_timeout,
                       [&] {
                         drain();
                         return decisions_.at(k - 1) || ses_.finished() || a_.stop->load();
                       },
                       dec_r_->bit() | ses_.control_bit())) {
    log_line(who_, "stalled at tick " + std::to_string(k) + " waiting for the decision");
  }
  return lockstep_ ? decisions_.at(k - 1) : decisions_.newest_up_to(k - 1);
}

void VehicleNode::step(std::int64_t k, const ObservationMsg& om, const DecisionMsg* d) {
  const agents::Steering steer = d ? to_steering(*d, a_.id) : agents::Steering{};
  from_msg(om, obs_);
  const agents::HunterStep hs = rx_.hunter().step(obs_, steer, topo_);
  decisions_.trim(k - 1, lockstep_);
  // The state first: a command at the world means its state of the tick was written too.
  to_msg(hs.shared, st_msg_);
  st_msg_.sent_wall_ns(wall_ns());
  state_w_->write(st_msg_);
  if (contract_w_) {
    to_msg(hs.contract, c_msg_);
    c_msg_.sent_wall_ns(wall_ns());
    contract_w_->write(c_msg_);
  }
  to_msg(hs.command, cmd_msg_);
  cmd_msg_.obs_sent_wall_ns(om.sent_wall_ns());
  cmd_msg_.sent_wall_ns(wall_ns());
  cmd_w_->write(cmd_msg_);
  ++steps_;
}

// ---------------------------------------------------------------------------------------
// Realtime: a hunter that stops hearing the world (its observation deadline passes) stops
// its wheels: zero commands for the ticks the world is at by now.

bool VehicleNode::deaf_now() const {
  return !lockstep_ && rx_.alive() && last_obs_k_ >= 0 && obs_r_->deadline_missed() > deaf_seen_;
}

void VehicleNode::stop_wheels() {
  deaf_seen_ = obs_r_->deadline_missed();
  const double silent_s = static_cast<double>(steady_ns() - last_obs_at_) * 1e-9;
  WheelCommand stop;
  stop.id = a_.id;
  stop.tick = last_obs_k_ + static_cast<std::int64_t>(std::ceil(silent_s / period_s_)) + 2;
  if (stop.tick > rules_.max_tick()) return;
  to_msg(stop, cmd_msg_);
  cmd_msg_.obs_sent_wall_ns(0);
  cmd_msg_.sent_wall_ns(wall_ns());
  cmd_w_->write(cmd_msg_);
  if (stop_commands_++ > 0) return;
  first_stop_tick_ = stop.tick;
  deaf_noticed_ms_ = silent_s * 1e3;
  log_line(who_, "no observation for " + std::to_string(static_cast<int>(silent_s * 1e3)) +
                     " ms (deadline " +
                     std::to_string(static_cast<int>(topic_deadline_s(rs_) * 1e3)) +
                     " ms): wheels stopped from tick " + std::to_string(stop.tick));
}

// ---------------------------------------------------------------------------------------

int VehicleNode::run() {
  if (const int rc = start(); rc >= 0) return rc;
  for (;;) {
    const Wait w = wait_observation();
    if (w == Wait::stop) return kExitSignal;
    if (w == Wait::finished) break;
    if (w == Wait::deaf) stop_wheels();
    if (w == Wait::stalled) {
      log_line(who_, "no observation from the world after tick " + std::to_string(applied_) +
                         " within " + std::to_string(a_.stall_timeout.count()) + " s");
      return kExitFault;
    }
    if (w != Wait::observation) continue;
    // Lockstep: every tick in order; realtime: act on the newest observation.
    const std::int64_t k = lockstep_ ? obs_by_tick_.begin()->first : obs_by_tick_.rbegin()->first;
    const ObservationMsg om = std::move(obs_by_tick_[k]);
    obs_by_tick_.erase(obs_by_tick_.begin(), obs_by_tick_.upper_bound(k));
    last_obs_k_ = k;
    last_obs_at_ = steady_ns();
    deaf_seen_ = obs_r_->deadline_missed();
    if (!wait_events(k, om.events_in_force())) {
      if (a_.stop->load()) return kExitSignal;
      if (ses_.finished()) break;
      log_line(who_,
               "stalled at tick " + std::to_string(k) + " waiting for the world's run-time events");
      return kExitFault;
    }
    if (!own(k)) {
      ++ignored_before_rejoin_;
      continue;
    }
    advance(k);
    if (!rx_.alive()) continue;  // killed: the world sends nothing more until a revive
    if (lockstep_ && !wait_neighbours(k)) {
      if (a_.stop->load()) return kExitSignal;
      if (ses_.finished()) break;
      return kExitFault;
    }
    if (!lockstep_) drain();
    if (a_.stop->load()) return kExitSignal;
    if (ses_.finished() && lockstep_) break;
    rx_.deliver(k, !lockstep_);
    const DecisionMsg* d = wait_decision(k);
    if (a_.stop->load()) return kExitSignal;
    if (lockstep_ && k >= 1 && !d) {
      if (ses_.finished()) break;
      return kExitFault;
    }
    step(k, om, d);
  }
  return report();
}

int VehicleNode::report() {
  json r;
  r["steps"] = steps_;
  r["lost_by_rule"] = rx_.stats().lost_by_rule;
  r["late"] = rx_.stats().late;
  json from = json::object(), foreign = json::object(), ages = json::object(),
       changes = json::object(), readers = json::array();
  for (const auto& [j, n] : received_from_) from[std::to_string(j)] = n;
  for (const auto& e : in_) {
    if (e.foreign) foreign[std::to_string(e.from)] = e.foreign;
    readers.push_back(e.from);
  }
  for (const auto& [j, h] : rx_.ages().histogram) {
    json hj = json::object();
    for (const auto& [age, n] : h) hj[std::to_string(age)] = n;
    ages[std::to_string(j)] = hj;
  }
  for (const auto& [j, v] : rx_.ages().changes) changes[std::to_string(j)] = v;
  r["received_from"] = from;
  r["foreign_dropped"] = foreign;
  r["sample_age_ticks"] = ages;
  r["sample_age_changes"] = changes;  // [send tick, age] where the age changed
  r["readers"] = readers;
  r["bad_samples"] = json::parse(drops_.json());
  r["went_silent"] = json::parse(silent_.json());  // sender (0: the decision) -> wall ms
  r["stale_observations"] = stale_obs_;
  if (a_.rejoin_tick != -1)
    r["rejoin_tick"] = a_.rejoin_tick, r["ignored_before_rejoin"] = ignored_before_rejoin_;
  if (stop_commands_)
    r["deaf"] = {{"first_stop_tick", first_stop_tick_},
                 {"noticed_after_ms", deaf_noticed_ms_},
                 {"stop_commands", stop_commands_}};
  ses_.report(r.dump());
  ses_.status(kFinished);
  std::this_thread::sleep_for(milliseconds(100));  // the report reaches the world first
  return kExitOk;
}

int run_vehicle(const ProcessArgs& a) {
  return VehicleNode(a).run();
}

}  // namespace corral::bus
