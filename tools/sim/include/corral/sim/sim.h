// SPDX-License-Identifier: Apache-2.0
/// @file sim.h
/// The in-process reference simulator, the oracle: every vehicle, the decision and the
/// world in one loop, following the tick order of docs/MODEL.md §8 with the
/// same core functions the distributed processes call.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <ostream>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/world/outcome.h"
#include "corral/world/world.h"

namespace corral::sim {

struct SimOptions {
  std::ostream* csv = nullptr;  ///< trajectory CSV, when wanted
  /// decision.csv, when wanted: a row per decision output, header decision_csv_header()
  /// (the decision's stage and fuzzy strengths, as a recording's decision table has them).
  std::ostream* decision_csv = nullptr;
  std::function<void(std::int64_t, std::uint64_t)> on_tick_hash;  ///< --trace-hash
  const std::atomic<bool>* stop = nullptr;  ///< set by a signal: stop, interrupted
};

struct SimStats {
  double wall_s = 0.0;
  std::int64_t hunter_steps = 0;
};

struct SimResult {
  world::Outcome outcome;
  SimStats stats;
};

/// "tick,t,stage,strength_search,strength_approach,strength_hunt".
const char* decision_csv_header();

SimResult run_oracle(const Scenario& s, const SimOptions& opt = {});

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

}  // namespace corral::sim
