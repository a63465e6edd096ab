// SPDX-License-Identifier: Apache-2.0
/// @file result.h
/// result.json, batch.json and run.json (docs/SCENARIO.md "A run's result"), and the
/// batch statistics.
#pragma once

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/world/outcome.h"

namespace corral::sim {

/// The outcome keys of result.json (everything but `run`).
nlohmann::json outcome_json(const Scenario& s, const world::Outcome& o);

/// True when a run succeeded: captured with no collision event.
inline bool succeeded(const world::Outcome& o) {
  return o.captured && o.collisions == 0;
}

/// 95 % Wilson score interval of a proportion.
std::pair<double, double> wilson_interval(long successes, long n, double z = 1.959963984540054);

/// The batch summary object: trials, successes, collisions, mean_capture_time and
/// mean_cycles over the successful trials (null when none), plus the Wilson interval.
nlohmann::json batch_summary(const std::vector<world::Outcome>& trials, double dt_s);

/// The paper's Table 1-2 form, for a terminal.
std::string batch_table(const Scenario& s, const std::vector<world::Outcome>& trials);

/// Writes `text` to `path` atomically (a temporary name in the same folder, then rename).
void write_atomic(const std::filesystem::path& path, const std::string& text);

/// The short human summary of one run (corral sim and corral world print the same).
void print_summary(std::FILE* f, const Scenario& s, const world::Outcome& o,
                   const std::string& dir);

/// A JSON line in the form of the contract (round-trip numbers, one line).
std::string dump_line(const nlohmann::json& j);

}  // namespace corral::sim
