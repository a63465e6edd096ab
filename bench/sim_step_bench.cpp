// SPDX-License-Identifier: Apache-2.0
// The in-process simulator's speed: whole runs of run_oracle on the compiled-in default
// scenario (paper-5.2: 4 hunters, 2 obstacles), reported as hunter-steps per second on
// one core. Like `corral bench-sim`, each run includes its set-up (the objects are built
// per run), so this measures what a batch of trials costs.
//
//   sim_step_bench                          Google Benchmark, time based
//   sim_step_bench --fixed-runs N           exactly N runs (trials 0..N-1), then the
//                                           hunter-step count: a fixed workload for
//                                           valgrind --tool=callgrind (instructions per
//                                           hunter-step = instructions / hunter-steps)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "corral/scenario/loader.h"
#include "corral/sim/sim.h"

namespace {

// Randomized trials cycled through, so every iteration count sees the same mix of runs
// (captures early and late) and the rate does not depend on which trial came first.
constexpr int kTrials = 64;

const std::vector<corral::Scenario>& trials() {
  static const std::vector<corral::Scenario> t = [] {
    const corral::Scenario base = corral::scenario::load_default();
    std::vector<corral::Scenario> v;
    v.reserve(kTrials);
    for (int k = 0; k < kTrials; ++k) v.push_back(corral::randomized_trial(base, k));
    return v;
  }();
  return t;
}

/// Randomized trials of the default scenario, one whole run per iteration.
void BM_RunOracleTrials(benchmark::State& state) {
  const auto& t = trials();
  std::int64_t steps = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const corral::sim::SimResult r = corral::sim::run_oracle(t[k]);
    benchmark::DoNotOptimize(r.outcome.control_effort);
    steps += r.stats.hunter_steps;
    k = (k + 1) % t.size();
  }
  state.counters["hunter_steps"] = benchmark::Counter(static_cast<double>(steps));
  state.counters["hunter_steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["ns/hunter_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RunOracleTrials)->Unit(benchmark::kMicrosecond);

/// The default scenario itself (no randomization), the same run every iteration.
void BM_RunOracleDefault(benchmark::State& state) {
  const corral::Scenario s = corral::scenario::load_default();
  std::int64_t steps = 0;
  for (auto _ : state) {
    const corral::sim::SimResult r = corral::sim::run_oracle(s);
    benchmark::DoNotOptimize(r.outcome.control_effort);
    steps += r.stats.hunter_steps;
  }
  state.counters["hunter_steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunOracleDefault)->Unit(benchmark::kMicrosecond);

/// --fixed-runs N: a deterministic workload (trials 0..N-1, cycling) for instruction counts.
int fixed_runs(int n) {
  const auto& t = trials();
  std::int64_t steps = 0;
  for (int k = 0; k < n; ++k)
    steps += corral::sim::run_oracle(t[static_cast<std::size_t>(k) % t.size()]).stats.hunter_steps;
  std::printf("fixed-runs %d: %lld hunter-steps\n", n, static_cast<long long>(steps));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--fixed-runs") == 0) return fixed_runs(std::atoi(argv[i + 1]));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
