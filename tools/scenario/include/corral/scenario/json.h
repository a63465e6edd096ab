// SPDX-License-Identifier: Apache-2.0
/// @file json.h
/// The resolved scenario as JSON, for `run.json` (scenario-format.md: "the resolved
/// scenario, every default filled in"). Kept apart from loader.h so that only the users
/// of JSON see nlohmann/json.
#pragma once

#include <nlohmann/json.hpp>

#include "corral/common/scenario.h"

namespace corral::scenario {

/// The scenario as a JSON object with the YAML's key names (scenario-format.md), every
/// default filled in: the arena explicit, `topology.links` the resolved list (the ring
/// when the file omits it), each `topology.edges` entry with all three parameters, and
/// the rule table's text under `decision.rules_text`. An infinite number (only the
/// decision sets' c and d can be) is the string "inf" ("-inf"), since JSON has none.
nlohmann::json to_json(const Scenario& s);

}  // namespace corral::scenario
