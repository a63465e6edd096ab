// SPDX-License-Identifier: Apache-2.0
/// @file referee.h
/// The world's side of a tick as the oracle and `corral world` both run it (docs/MODEL.md
/// §8 steps 1 and 4, §5): ground truth, the topology in force, the outcome rules, the
/// metrics that need the decision's output, and the trajectory. One implementation of the
/// tick's bookkeeping, so that a lockstep run writes the oracle's trajectory byte for byte.
/// Pure: no DDS, no clock. Above the cores (it joins the plant and the decision's output).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <vector>

#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/outcome.h"
#include "corral/world/trajectory.h"
#include "corral/world/world.h"

namespace corral::eval {

/// The Eq 13 integrand of one tick from ground truth, times dt:
/// w_p^2 sum_i |sum_j a_ij (xhat_i - xhat_j)|^2 dt over live hunters, with xhat_i the true
/// control point minus (true target + r_i). Zero unless every live hunter has a slot.
double consensus_disagreement(const world::World& w, const Topology& topo,
                              const decision::DecisionOutput& steering, const Scenario& s);

/// consensus_disagreement(w, topo, steering, s), equal to it to the bit, with the part
/// that depends only on the topology (which hunters are live, their in-edges from live
/// senders, as vehicle indexes) worked out once per change of it: the Referee says when
/// (reset() after each event). The reference above says what it computes; a unit test
/// compares the two (the metric runs every tick: callgrind, docs/BENCHMARKS.md).
class ConsensusMeter {
 public:
  void reset() { planned_ = false; }
  double operator()(const world::World& w, const Topology& topo,
                    const decision::DecisionOutput& steering, const Scenario& s);

 private:
  void plan(const world::World& w, const Topology& topo);
  struct Row {
    int self = 0;                      // vehicle index of a live hunter
    std::size_t first = 0, count = 0;  // its live senders in from_
  };
  std::vector<Row> rows_;  // live hunters in topo.live_ids() order
  std::vector<int> from_;  // vehicle indexes of senders, in in_edges order
  std::vector<Vec2> xhat_;
  std::vector<char> has_;
  bool planned_ = false;
};

/// Hash of the state of one tick: every vehicle's pose bits and every command's bits,
/// FNV-1a; what --trace-hash prints so that a divergence names its first tick.
class TickHasher {
 public:
  void add(double v);
  void add(std::int64_t v);
  std::uint64_t value() const { return h_; }
  void reset() { h_ = 0xcbf29ce484222325ULL; }
  /// The hash of one tick: k, every vehicle's pose, and each command there is. The one
  /// definition `corral sim --trace-hash` and `corral world --trace-hash` both print.
  static std::uint64_t of_tick(std::int64_t k, const std::vector<world::Vehicle>& vs,
                               const std::vector<const WheelCommand*>& cmds);

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

class Referee {
 public:
  /// `csv`, when given, receives the trajectory (TrajectoryWriter's rows).
  Referee(const Scenario& s, std::ostream* csv);

  const Scenario& scenario() const { return s_; }
  const world::World& world() const { return world_; }
  world::World& world() { return world_; }
  const Topology& topology() const { return topo_; }
  const world::Outcome& outcome() const { return tracker_.outcome(); }

  /// One event of tick k, before anything else of the tick (§2).
  void apply(const EventSpec& e, std::int64_t k);
  /// Step 1 of tick k: collisions, clearance, capture. True when the run ends at k.
  bool evaluate() { return tracker_.evaluate(world_); }
  /// The run ends at tick k: the last rows (poses, no commands) under `stage`, the stage
  /// in force (the decision's output of k-1). `interrupted`: it ended before the rules
  /// ended it (Ctrl-C, a fault).
  void end(std::int64_t k, decision::Stage stage, bool interrupted);
  /// Tick k's commands, `cmd[i]` by vehicle index (every live vehicle has one), under
  /// `steering`, the decision's output that steered k: metrics and the tick's rows.
  void commit(std::int64_t k, const std::vector<const WheelCommand*>& cmd,
              const decision::DecisionOutput& steering);
  /// Step 4: integrate to k+1.
  void step(const std::vector<const WheelCommand*>& cmd) { world_.step(cmd); }
  /// Path lengths and the hunters lost (killed or cut off at the end); flushes the
  /// trajectory. Call once, at the end.
  const world::Outcome& finish();

 private:
  void rows(std::int64_t k, const std::vector<const WheelCommand*>* cmd, decision::Stage stage);

  Scenario s_;
  world::World world_;
  Topology topo_;
  world::OutcomeTracker tracker_;
  std::optional<world::TrajectoryWriter> csv_;
  std::vector<WheelCommand> hunter_cmds_;
  ConsensusMeter consensus_;
};

}  // namespace corral::eval
