// SPDX-License-Identifier: Apache-2.0
/// @file batch.h
/// A batch of randomized oracle trials as the CLI runs it (corral sim --trials, corral
/// bench): the runs, one result object per trial and the summary of docs/SCENARIO.md.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/sim/sim.h"

namespace corral::cli {

struct BatchRun {
  std::vector<sim::SimResult> results;             ///< trial order
  std::vector<world::Outcome> outcomes;            ///< trial order
  nlohmann::json lines = nlohmann::json::array();  ///< one result object per trial (`trial` key)
  nlohmann::json summary;  ///< sim::batch_summary + scenario, strategy, interrupted
  bool interrupted = false;
};

/// Runs trials 0..n-1 of `base` (randomized_trial) on `jobs` threads (results do not
/// depend on it); `progress(done, total)` as sim::run_batch; stops on g_stop.
BatchRun run_trials(const Scenario& base, int n, int jobs,
                    const std::function<void(int, int)>& progress = {});

/// The default number of threads: every core.
int default_jobs();

}  // namespace corral::cli
