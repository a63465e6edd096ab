// SPDX-License-Identifier: Apache-2.0
/// @file loader.h
/// The strict scenario loader (yaml-cpp), the one place YAML is read: every key, default
/// and range comes from the schema (corral/common/scenario_schema.h); the rules of the
/// file are docs/SCENARIO.md's. Every error names FILE:LINE:COLUMN.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "corral/common/scenario.h"

namespace corral::scenario {

/// A bad scenario: `what()` is the full "FILE:LINE:COLUMN: message" line.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One `--set KEY=VALUE` override: a dotted key path (e.g. `controller.kappa`,
/// `topology.delay`, `hunters.2.pose`) and a YAML value text (e.g. `3`, `[1, 2, 0]`).
struct Override {
  std::string key;
  std::string value;
};
/// Parses "KEY=VALUE". @throws ScenarioError on a malformed argument.
Override parse_override(const std::string& arg);

/// Loads and validates a scenario file, applying overrides (validated like the file;
/// an error in an override names it as `--set KEY=VALUE`). Relative `decision.rules`
/// paths resolve against the file's folder. Only a regular file of at most 16 MiB is
/// read (never a FIFO or a device: docs/SCENARIO.md "Limits"). When `warnings` is given,
/// the lines "FILE:LINE:COLUMN: warning: ..." of things a user may mean (an event after
/// the end) are appended to it; `corral check --strict` makes them errors.
/// @throws ScenarioError.
Scenario load_file(const std::string& path, const std::vector<Override>& overrides = {},
                   std::vector<std::string>* warnings = nullptr);

/// Same from text; `origin` names it in messages; `base_dir` resolves a rules path.
/// JSON is YAML: the resolved scenario of run.json (to_json) loads back too.
Scenario load_string(const std::string& text, const std::string& origin,
                     const std::vector<Override>& overrides = {}, const std::string& base_dir = ".",
                     std::vector<std::string>* warnings = nullptr);

/// The compiled-in default scenario (deploy/scenarios/paper-5.2.yaml).
const std::string& default_scenario_text();
Scenario load_default(const std::vector<Override>& overrides = {},
                      std::vector<std::string>* warnings = nullptr);

/// The resolved scenario as YAML (every default filled in, numbers in their shortest
/// round-trip form, the rule table inline), such that load_string(to_yaml(s)) == s.
std::string to_yaml(const Scenario& s);

/// docs/SCENARIO.md: the scenario reference, its key tables generated from the schema
/// (`corral scenario keys --markdown`).
std::string reference_markdown();

}  // namespace corral::scenario
