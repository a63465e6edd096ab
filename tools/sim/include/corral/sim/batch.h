// SPDX-License-Identifier: Apache-2.0
/// @file batch.h
/// A batch of randomized trials on N threads; results independent of N.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/sim/sim.h"

namespace corral::sim {

/// Runs trials 0..n-1 of `base` (randomized_trial) on `jobs` threads; results in trial
/// order. `progress(done, total)` is called from worker threads under a lock.
std::vector<SimResult> run_batch(const Scenario& base, int n, int jobs,
                                 const std::function<void(int, int)>& progress = {},
                                 const std::atomic<bool>* stop = nullptr);

}  // namespace corral::sim
