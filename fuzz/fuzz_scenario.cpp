// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the strict scenario loader (scenario/), which also reads the
// resolved scenario every process takes from corral/scenario. Bad text must give a
// ScenarioError, never a crash; a scenario it accepts must survive to_yaml and load again.
#include "corral/bus/validate.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace corral;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = scenario::load_string(text, "fuzz.yaml");
  } catch (const scenario::ScenarioError&) {
    return 0;  // refused with a message: what bad input must get
  }
  const bus::SampleRules rules(s);  // a receiver's bounds from any accepted scenario
  fuzz::check(rules.max_tick() >= 0 && std::isfinite(rules.max_coord()));
  std::string again;
  try {
    again = scenario::to_yaml(s);
    const Scenario t = scenario::load_string(again, "fuzz-resolved.yaml");
    fuzz::check(scenario::to_yaml(t) == again);  // load_string(to_yaml(s)) == s
  } catch (const scenario::ScenarioError&) {
    fuzz::check(false);  // the world's resolved scenario must load in every process
  }
  return 0;
}
