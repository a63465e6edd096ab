// SPDX-License-Identifier: Apache-2.0
#include "corral/sim/batch.h"

#include <mutex>
#include <thread>

namespace corral::sim {

std::vector<SimResult> run_batch(const Scenario& base, int n, int jobs,
                                 const std::function<void(int, int)>& progress,
                                 const std::atomic<bool>* stop) {
  std::vector<SimResult> out(static_cast<std::size_t>(n));
  // A trial never started is as interrupted as one cut short: neither counts.
  for (auto& r : out) r.outcome.interrupted = true;
  std::atomic<int> next{0};
  std::mutex mu;
  int done = 0;
  auto worker = [&] {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= n || (stop && stop->load())) return;
      SimOptions opt;
      opt.stop = stop;
      out[static_cast<std::size_t>(k)] = run_oracle(randomized_trial(base, k), opt);
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (progress) progress(done, n);
    }
  };
  if (jobs < 1) jobs = 1;
  std::vector<std::thread> pool;
  for (int t = 1; t < jobs && t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return out;
}

}  // namespace corral::sim
