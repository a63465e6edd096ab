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

std::string interrupted_note(int finished, int requested) {
  if (finished >= requested) return {};
  return "interrupted after " + std::to_string(finished) + " of " + std::to_string(requested) +
         " trials (only those are counted: the numbers are those of --trials " +
         std::to_string(finished) + ")";
}

BatchRun run_trials(const Scenario& base, int n, int jobs,
                    const std::function<void(int, int)>& progress) {
  BatchRun b;
  b.results = sim::run_batch(base, n, jobs, progress, &g_stop);
  b.requested = n;
  b.finished = sim::finished_prefix(b.results);
  b.interrupted = b.finished < n;
  b.results.resize(static_cast<std::size_t>(b.finished));
  for (int k = 0; k < b.finished; ++k) {
    const auto& r = b.results[static_cast<std::size_t>(k)];
    const Scenario sk = randomized_trial(base, k);
    json j = sim::outcome_json(sk, r.outcome);
    j["trial"] = k;
    j["run"] = {{"seed", sk.seed}, {"wall_time_s", r.stats.wall_s}};
    b.lines.push_back(j);
    b.outcomes.push_back(r.outcome);
  }
  b.summary = sim::batch_summary(b.outcomes, base.dt_s);
  b.summary["scenario"] = base.name;
  b.summary["strategy"] = to_string(base.strategy);
  b.summary["interrupted"] = b.interrupted;
  b.summary["trials_requested"] = n;
  return b;
}

}  // namespace corral::cli
