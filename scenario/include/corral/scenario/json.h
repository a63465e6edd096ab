// SPDX-License-Identifier: Apache-2.0
/// @file json.h
/// The resolved scenario as JSON, for `run.json` (docs/SCENARIO.md: "the resolved
/// scenario, every default filled in"). Kept apart from loader.h so that only the users
/// of JSON see nlohmann/json.
#pragma once

#include <nlohmann/json.hpp>

#include "corral/common/scenario.h"

namespace corral::scenario {

/// The scenario as a JSON object with the YAML's key names (the schema's), every
/// default filled in: the arena explicit, `topology.links` the resolved list (the ring
/// when the file omits it), each `topology.edges` entry with all three parameters, and
/// the rule table's text under `decision.rules_text`. An infinite number (only the
/// decision sets' c and d can be) is the string "inf", since JSON has none; the loader
/// reads it back there (load_string of the dump equals the scenario).
nlohmann::json to_json(const Scenario& s);

}  // namespace corral::scenario
