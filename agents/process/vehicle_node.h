// SPDX-License-Identifier: Apache-2.0
/// @file vehicle_node.h
/// `corral vehicle --id N`: one hunter as its own process, and `corral target`. Thin
/// shells: they own the DDS entities and the loop; the hunter's side of the delayed
/// topology is agents::Receiver, the one the oracle uses.
///
///   obs/<id> reader ------------------------------------------+
///   state/<j>, contract/<j> readers (in-neighbours only,       |
///     content-filtered to the ticks each edge exists)          +--> Receiver::deliver,
///     Hunter::step
///     --> Receiver::offer                                      |      --> state/<id>, cmd/<id>
///     writers
///   decision reader (the output of k-1) ----------------------+
///   corral/control (run-time events) --> EventTimeline --> Topology, Receiver::apply
///
/// For every tick the receiver computes, with its own copy of the topology, when each
/// in-neighbour's sample of that tick becomes usable (or that it is lost); in lockstep it
/// waits for each sample due that is not lost, so a run never depends on how fast DDS
/// delivered.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/agents/receiver.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/common/events.h"
#include "corral/common/topology.h"

namespace corral::bus {

/// Decision outputs by tick (a hunter uses the one of tick k-1).
class DecisionInbox {
 public:
  void add(msg::DecisionMsg&& m) { by_tick_[m.tick_k()] = std::move(m); }
  const msg::DecisionMsg* at(std::int64_t k) const;
  const msg::DecisionMsg* newest_up_to(std::int64_t k) const;
  /// Lockstep: drops outputs before k. Realtime: keeps the newest at or before k (a hunter
  /// keeps its last stage while the decision process is away) and everything after.
  void trim(std::int64_t k, bool lockstep);

 private:
  std::map<std::int64_t, msg::DecisionMsg> by_tick_;
};

class VehicleNode {
 public:
  explicit VehicleNode(const ProcessArgs& a);
  int run();

 private:
  struct InEdge {
    int from;
    std::int64_t since;
    std::unique_ptr<Reader<msg::SharedStateMsg>> reader;
    std::unique_ptr<Reader<msg::ContractMsg>> contract;  // contract_net only
    long foreign = 0;  // samples whose sender field is not the topic's hunter (dropped)
  };
  enum class Wait { observation, finished, stop, deaf, idle, stalled };

  void add_in_edge(int from, std::int64_t since);
  bool matched();
  int start();
  // Input.
  void drain();
  void drain_events();
  void drain_observations();
  void drain_decisions();
  void drain_neighbours();
  bool own(std::int64_t k) const;
  // A tick.
  Wait wait_observation();
  bool wait_events(std::int64_t k, std::int64_t in_force);
  void advance(std::int64_t k);
  bool wait_neighbours(std::int64_t k);
  const msg::DecisionMsg* wait_decision(std::int64_t k);
  void step(std::int64_t k, const msg::ObservationMsg& om, const msg::DecisionMsg* d);
  // Realtime: a hunter that stops hearing the world stops its wheels.
  bool deaf_now() const;
  void stop_wheels();
  int report();

  const ProcessArgs& a_;
  const std::string who_;
  Session ses_;
  const RunSettings rs_;
  const Scenario& s_;
  const bool lockstep_;
  const bool contract_;
  Participant& p_;
  TopicQos contract_qos_;
  std::unique_ptr<Reader<msg::ObservationMsg>> obs_r_;
  std::unique_ptr<Reader<msg::DecisionMsg>> dec_r_;
  std::unique_ptr<Writer<msg::WheelCommandMsg>> cmd_w_;
  std::unique_ptr<Writer<msg::SharedStateMsg>> state_w_;
  std::unique_ptr<Writer<msg::ContractMsg>> contract_w_;
  std::vector<InEdge> in_;
  int out_readers_ = 0;
  CloseGuard guard_;

  agents::Receiver rx_;
  Topology topo_;
  EventTimeline events_;
  std::int64_t applied_ = -1;  // last tick whose events were applied
  bool announced_ = false;
  bool joining_;
  // A restart ignores what the world sent its predecessor: observations before its revive.
  std::int64_t killed_self_ = -1, revived_self_ = -1;
  std::map<std::int64_t, msg::ObservationMsg> obs_by_tick_;
  DecisionInbox decisions_;
  const SampleRules rules_;
  DropCounts drops_;
  TickGate gate_;                      // obs: sender 0; decision: -1; states: the neighbour's id
  std::map<int, long> received_from_;  // DDS-level: samples taken per sender
  SilenceLog silent_;                  // neighbours (and the decision, id 0) that went silent
  std::int64_t steps_ = 0;
  long stale_obs_ = 0, ignored_before_rejoin_ = 0;
  // Realtime deafness.
  const double period_s_;
  std::int64_t last_obs_k_ = -1, last_obs_at_ = 0;
  long deaf_seen_ = 0, stop_commands_ = 0;
  std::int64_t first_stop_tick_ = -1;
  double deaf_noticed_ms_ = -1;
  msg::WheelCommandMsg cmd_msg_;
  msg::SharedStateMsg st_msg_;
  msg::ContractMsg c_msg_;
  Observation obs_;
};

}  // namespace corral::bus
