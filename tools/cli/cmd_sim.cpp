// SPDX-License-Identifier: Apache-2.0
// corral sim: the in-process reference simulator (the oracle), one run or a batch.
// corral bench-sim: hunter-steps per second of the simulation step without I/O.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "batch.h"
#include "common.h"
#include "corral/agents/strategy.h"
#include "corral/scenario/json.h"
#include "corral/sim/batch.h"
#include "corral/sim/result.h"
#include "corral/sim/sim.h"

namespace corral::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct SimArgs {
  std::string scenario;
  int trials = 0;
  int trial = -1;
  int jobs = 0;
  std::string seed;
  std::string strategy;
  std::vector<std::string> sets;
  std::string out;
  bool json = false;
  bool trace_hash = false;
  bool no_csv = false;
};

/// --seed and --strategy are shorthands for --set; validated the same way.
Scenario load(const SimArgs& a) {
  std::vector<std::string> sets = a.sets;
  if (!a.seed.empty()) sets.push_back("seed=" + a.seed);
  if (!a.strategy.empty()) sets.push_back("strategy=" + a.strategy);
  Scenario s = load_scenario(a.scenario, sets);
  try {
    (void)agents::make_strategy(s);  // not yet implemented strategies: bad set-up, before writing
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  return s;
}

json run_json(const Scenario& base, const SimArgs& a, int trial) {
  json j;
  j["corral_version"] = CORRAL_VERSION;
  j["command"] = command_line();
  j["scenario"] = scenario::to_json(base);
  j["scenario_file"] = a.scenario.empty() ? "(compiled-in default: paper-5.2)" : a.scenario;
  std::string rerun = "corral sim " + (a.scenario.empty() ? std::string() : a.scenario + " ");
  for (const auto& s : a.sets) rerun += "--set '" + s + "' ";
  if (!a.seed.empty()) rerun += "--seed " + a.seed + " ";
  if (!a.strategy.empty()) rerun += "--strategy " + a.strategy + " ";
  if (trial >= 0) {
    j["trial"] = trial;
    j["rerun"] = rerun + "--trial " + std::to_string(trial);
  } else {
    j["rerun"] = rerun;
    j["rerun_trial"] = rerun + "--trial K   (trial K of a batch: seed + K, randomized starts)";
  }
  return j;
}

int run_single(const SimArgs& a) {
  const Scenario base = load(a);
  const Scenario s = a.trial >= 0 ? randomized_trial(base, a.trial) : base;
  const std::string dir = make_out_dir(a.out, s.name);
  const fs::path csv_path = fs::path(dir) / "trajectory.csv";
  const fs::path csv_tmp = fs::path(dir) / "trajectory.csv.tmp";
  sim::SimOptions opt;
  opt.stop = &g_stop;
  std::ofstream csv;
  if (!a.no_csv) {
    csv.open(csv_tmp, std::ios::binary | std::ios::trunc);
    if (!csv) throw std::runtime_error("cannot write " + csv_tmp.string());
    opt.csv = &csv;
  }
  // The decision's stage and fuzzy strengths per tick, for `corral plot` / `corral export`.
  const fs::path dec_path = fs::path(dir) / "decision.csv";
  const fs::path dec_tmp = fs::path(dir) / "decision.csv.tmp";
  std::ofstream dec_csv;
  if (!a.no_csv) {
    dec_csv.open(dec_tmp, std::ios::binary | std::ios::trunc);
    if (!dec_csv) throw std::runtime_error("cannot write " + dec_tmp.string());
    opt.decision_csv = &dec_csv;
  }
  if (a.trace_hash)
    opt.on_tick_hash = [](std::int64_t k, std::uint64_t h) {
      std::printf("trace %lld %016llx\n", static_cast<long long>(k),
                  static_cast<unsigned long long>(h));
    };
  const sim::SimResult r = sim::run_oracle(s, opt);
  if (csv.is_open()) {
    csv.close();
    fs::rename(csv_tmp, csv_path);
  }
  if (dec_csv.is_open()) {
    dec_csv.close();
    fs::rename(dec_tmp, dec_path);
  }
  json res = sim::outcome_json(s, r.outcome);
  res["run"] = {{"mode", "oracle"},
                {"corral_version", CORRAL_VERSION},
                {"seed", s.seed},
                {"wall_time_s", r.stats.wall_s},
                {"hunter_steps", r.stats.hunter_steps},
                {"collision_events", json::array()}};
  if (a.trial >= 0) res["run"]["trial"] = a.trial;
  for (const auto& e : r.outcome.collision_events)
    res["run"]["collision_events"].push_back(
        {{"tick", e.tick}, {"hunter", e.hunter}, {e.obstacle ? "obstacle" : "vehicle", e.other}});
  sim::write_atomic(fs::path(dir) / "result.json", res.dump(2) + "\n");
  sim::write_atomic(fs::path(dir) / "run.json", run_json(base, a, a.trial).dump(2) + "\n");

  const auto& o = r.outcome;
  std::printf("%s (%s, seed %llu%s): %s", s.name.c_str(), to_string(s.strategy),
              static_cast<unsigned long long>(s.seed),
              a.trial >= 0 ? (", trial " + std::to_string(a.trial)).c_str() : "",
              o.interrupted ? "INTERRUPTED"
              : o.captured  ? "CAPTURED"
                            : "NOT CAPTURED");
  if (o.captured)
    std::printf(" at t = %.2f s (%lld cycles)", static_cast<double>(*o.capture_tick) * s.dt_s,
                static_cast<long long>(*o.capture_tick));
  std::printf(", %lld collision%s, %lld ticks", static_cast<long long>(o.collisions),
              o.collisions == 1 ? "" : "s", static_cast<long long>(o.ticks()));
  if (o.min_clearance_m) std::printf(", min clearance %.3f m", *o.min_clearance_m);
  std::printf("\n  stage time: search %.2f s, approach %.2f s, hunt %.2f s; control effort %.3f\n",
              o.stage_time_s[0], o.stage_time_s[1], o.stage_time_s[2], o.control_effort);
  if (!o.lost.empty()) {
    std::printf("  lost hunters:");
    for (int id : o.lost) std::printf(" %d", id);
    std::printf("\n");
  }
  std::printf("  output: %s\n", dir.c_str());
  if (a.json) std::printf("%s\n", res.dump().c_str());
  std::fflush(stdout);
  if (o.interrupted) return kInterrupted;
  return sim::succeeded(o) ? kOk : kNotCaptured;
}

int run_batch(const SimArgs& a) {
  const Scenario base = load(a);
  const std::string dir = make_out_dir(a.out, base.name);
  const int jobs = a.jobs > 0 ? a.jobs : default_jobs();
  Progress progress(stderr_is_tty());
  const BatchRun b = run_trials(base, a.trials, jobs, [&](int d, int n) { progress.update(d, n); });
  const json& lines = b.lines;
  const json& summary = b.summary;
  const bool interrupted = b.interrupted;
  const std::vector<world::Outcome>& outcomes = b.outcomes;
  json batch = {{"trials", lines}, {"summary", summary}};
  sim::write_atomic(fs::path(dir) / "batch.json", batch.dump(2) + "\n");
  sim::write_atomic(fs::path(dir) / "run.json", run_json(base, a, -1).dump(2) + "\n");
  std::printf("%s: %d randomized trials on %d thread%s\n\n", base.name.c_str(), a.trials, jobs,
              jobs == 1 ? "" : "s");
  std::printf("%s\n", sim::batch_table(base, outcomes).c_str());
  std::printf("output: %s   (rerun trial K alone: corral sim ... --trial K)\n", dir.c_str());
  if (a.json) {
    for (const auto& l : lines) std::printf("%s\n", l.dump().c_str());
    std::printf("%s\n", summary.dump().c_str());
  }
  std::fflush(stdout);
  return interrupted ? kInterrupted : kOk;
}

}  // namespace

void add_sim(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  auto* cmd = app.add_subcommand(
      "sim",
      "Run the in-process reference simulator (the oracle) on SCENARIO (default: the\n"
      "compiled-in paper-5.2). One run writes result.json, run.json and trajectory.csv into\n"
      "--out (default: a new folder under runs/). --trials N runs N randomized trials (the\n"
      "scenario's `randomize` section; trial k uses seed + k) on -j threads and prints the\n"
      "paper's Table 1-2 form; --trial K reruns trial K alone, identically. Exit: 0 captured\n"
      "without collision (batch: finished), 1 not, 2 bad input, 130 interrupted.");
  cmd->add_option("SCENARIO", a->scenario, "scenario YAML file (default: compiled-in paper-5.2)");
  cmd->add_option("--trials", a->trials, "run a batch of N randomized trials")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--trial", a->trial, "run randomized trial K of the batch alone")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("-j,--jobs", a->jobs, "threads for a batch (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", a->seed, "override the scenario's seed");
  cmd->add_option("--strategy", a->strategy,
                  "improved_apf | classic_apf | parallel_guidance | contract_net");
  cmd->add_option("--set", a->sets,
                  "override any scenario key, KEY=VALUE (repeatable), e.g. controller.kappa=3");
  cmd->add_option("--out", a->out, "output folder");
  cmd->add_flag("--json", a->json, "print the result object(s) as JSON, last");
  cmd->add_flag("--trace-hash", a->trace_hash,
                "print a hash of the state per tick ('trace TICK HASH')");
  cmd->add_flag("--no-csv", a->no_csv, "do not write the trajectory CSV");
  cmd->callback([a, cmd] {
    install_signal_handlers();
    if (a->trials > 0 && a->trial >= 0) throw BadInput("--trials and --trial exclude each other");
    if (a->trials > 0 && a->trace_hash) throw BadInput("--trace-hash needs a single run");
    g_exit = a->trials > 0 ? run_batch(*a) : run_single(*a);
  });
}

void add_bench_sim(CLI::App& app) {
  auto scenario = std::make_shared<std::string>();
  auto seconds = std::make_shared<double>(3.0);
  auto runs_fixed = std::make_shared<long long>(0);
  auto* cmd = app.add_subcommand(
      "bench-sim",
      "Measure the oracle's simulation step without I/O: hunter-steps per second on one\n"
      "core, running SCENARIO (default paper-5.2: 4 hunters, 2 obstacles) repeatedly as\n"
      "given, then its first 64 randomized trials (those of `corral sim --trials`) in turn;\n"
      "--seconds (or --runs) for each.");
  cmd->add_option("SCENARIO", *scenario, "scenario YAML file");
  cmd->add_option("--seconds", *seconds, "how long to measure each of the two (s)")
      ->check(CLI::Range(0.1, 600.0));
  cmd->add_option("--runs", *runs_fixed,
                  "measure exactly N runs instead of a time (a fixed workload, e.g. for\n"
                  "`valgrind --tool=callgrind`, whose instruction counts do not depend on load)")
      ->check(CLI::Range(1LL, 100000000LL));
  cmd->callback([=] {
    const Scenario s = load_scenario(*scenario, {});
    // Two clocks: the wall time of the loop and the CPU time of this thread. On a shared
    // machine the wall time also counts the time other processes held the core; the
    // thread's CPU time is the one-core cost of the runs alone.
    const auto thread_cpu_s = [] {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    // Whole runs (each with its set-up) until the time is spent, cycling through `set`.
    const auto measure = [&](const char* label, const std::vector<Scenario>& set) {
      (void)sim::run_oracle(set.front());  // warm-up
      std::int64_t steps = 0, runs = 0;
      const auto wall0 = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_s();
      double wall = 0;
      while (*runs_fixed > 0 ? runs < *runs_fixed : wall < *seconds) {
        steps +=
            sim::run_oracle(set[static_cast<std::size_t>(runs) % set.size()]).stats.hunter_steps;
        ++runs;
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      }
      const double cpu = thread_cpu_s() - cpu0;
      std::printf(
          "  %-18s %lld runs, %lld hunter-steps\n"
          "    one core, CPU time:  %.3f s  %.2f M hunter-steps/s\n"
          "    wall time:          %.3f s  %.2f M hunter-steps/s (%.0f %% of the core was ours)\n",
          label, static_cast<long long>(runs), static_cast<long long>(steps), cpu,
          1e-6 * static_cast<double>(steps) / cpu, wall, 1e-6 * static_cast<double>(steps) / wall,
          100.0 * cpu / wall);
      std::fflush(stdout);
    };
    // The randomized trials of a batch (`corral sim --trials`): the first 64, made before
    // the clock starts, so that only the simulation is measured.
    constexpr int kTrialSet = 64;
    std::vector<Scenario> trials;
    trials.reserve(kTrialSet);
    for (int k = 0; k < kTrialSet; ++k) trials.push_back(randomized_trial(s, k));
    std::printf(
        "bench-sim %s (%zu hunters, %zu obstacles), whole runs without I/O, set-up included:\n",
        s.name.c_str(), s.hunters.size(), s.obstacles.size());
    measure("as given:", {s});
    measure("randomized trials:", trials);
    g_exit = kOk;
  });
}

}  // namespace corral::cli
