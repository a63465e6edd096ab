// SPDX-License-Identifier: Apache-2.0
/// @file sim.h
/// The in-process reference simulator, the oracle: every vehicle, the decision and the
/// world in one loop, following the tick order of docs/MODEL.md §8 with the
/// same units the distributed processes call (docs/ARCHITECTURE.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <ostream>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/decision/decision.h"
#include "corral/eval/referee.h"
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

/// `corral sim --trace-hash` prints the same per-tick hash as `corral world`.
using TickHasher = eval::TickHasher;

/// One row of decision.csv (decision_csv_header()) for output `o`.
void write_decision_row(std::ostream& os, const decision::DecisionOutput& o, double dt_s);

}  // namespace corral::sim
