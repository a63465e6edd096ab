// SPDX-License-Identifier: Apache-2.0
/// @file decision_node.h
/// `corral decision`: the fuzzy decision layer as its own process. A thin shell over
/// decision::Link (the link's delay, kill forgetting, what a tick waits for).
///
///   corral/clock (the world started tick k, events in force) --+
///   corral/control (run-time events) --> EventTimeline --------+--> Link::step(k) --> decision
///   writer state/<j> readers (every hunter) --> Link::offer ----------+
///
/// Tick k runs once the world has started it and every run-time event in force by k is
/// here (so that a hunter lost or rejoined at k counts as the oracle counts it), and, in
/// lockstep, once every live hunter's state sent at k - d_dec is here; in realtime with
/// the newest states.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "corral.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/common/events.h"
#include "corral/common/topology.h"
#include "corral/decision/link.h"

namespace corral::bus {

class DecisionNode {
 public:
  explicit DecisionNode(const ProcessArgs& a);
  int run();

 private:
  struct In {
    int id;
    std::unique_ptr<Reader<msg::SharedStateMsg>> reader;
  };
  bool await_matched();
  void drain();
  void advance(std::int64_t k);
  bool wait_tick(std::int64_t k);
  std::uint64_t missing_bits(std::int64_t k) const;
  std::string missing_text(std::int64_t k) const;
  int report(std::int64_t k);

  const ProcessArgs& a_;
  const std::string who_ = "decision";
  Session ses_;
  const RunSettings rs_;
  const Scenario& s_;
  const bool lockstep_;
  Participant& p_;
  std::vector<In> in_;
  std::unique_ptr<Writer<msg::DecisionMsg>> dec_w_;
  std::unique_ptr<Reader<msg::ClockMsg>> clock_r_;
  CloseGuard guard_;
  decision::Link link_;
  Topology topo_;
  EventTimeline events_;
  std::int64_t applied_ = -1;      // last tick whose events were applied
  std::int64_t clock_tick_ = -1;   // the newest tick the world started
  std::int64_t clock_events_ = 0;  // run-time events in force by it
  const SampleRules rules_;
  DropCounts drops_;
  TickGate gate_;
  SilenceLog silent_;
  long bad_sender_ = 0;
  msg::DecisionMsg out_;
};

}  // namespace corral::bus
