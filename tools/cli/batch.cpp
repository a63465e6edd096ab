// SPDX-License-Identifier: Apache-2.0
#include "batch.h"

#include <algorithm>
#include <thread>

#include "common.h"
#include "corral/sim/batch.h"
#include "corral/sim/result.h"

namespace corral::cli {

using nlohmann::json;

int default_jobs() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

BatchRun run_trials(const Scenario& base, int n, int jobs,
                    const std::function<void(int, int)>& progress) {
  BatchRun b;
  b.results = sim::run_batch(base, n, jobs, progress, &g_stop);
  for (int k = 0; k < n; ++k) {
    const auto& r = b.results[static_cast<std::size_t>(k)];
    const Scenario sk = randomized_trial(base, k);
    json j = sim::outcome_json(sk, r.outcome);
    j["trial"] = k;
    j["run"] = {{"seed", sk.seed}, {"wall_time_s", r.stats.wall_s}};
    b.interrupted = b.interrupted || r.outcome.interrupted;
    b.lines.push_back(j);
    b.outcomes.push_back(r.outcome);
  }
  b.summary = sim::batch_summary(b.outcomes, base.dt_s);
  b.summary["scenario"] = base.name;
  b.summary["strategy"] = to_string(base.strategy);
  b.summary["interrupted"] = b.interrupted;
  return b;
}

}  // namespace corral::cli
