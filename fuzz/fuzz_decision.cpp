// SPDX-License-Identifier: Apache-2.0
// Fuzz target: a hunter's decision handler. CDR bytes -> DecisionMsg -> the validation
// -> the steering a hunter takes from it (stage, its slot) -> one step.
#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/world/world.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace corral;
  const Scenario& s = fuzz::scenario();
  static const bus::SampleRules rules(s);
  msg::DecisionMsg m;
  if (!fuzz::decode<msg::DecisionMsgPubSubType>(data, size, m)) return 0;
  const decision::DecisionOutput d = bus::from_msg(m);
  if (rules.decision(d, m.stage()) != bus::Drop::ok) return 0;
  agents::Steering steer;  // as agents/process/vehicle_process.cpp takes it
  steer.stage = m.stage() <= 2 ? m.stage() : 0;
  for (const auto& sl : m.slots())
    if (sl.vid() == 1) {
      steer.slot_rad = sl.phi();
      steer.slot_dir = decision::slot_direction(sl.phi());
    }
  world::World w(s);
  Observation o;
  w.observe(1, o);
  Topology topo(s);
  agents::Hunter h(s, 1);
  const agents::HunterStep hs = h.step(o, steer, topo);
  fuzz::check(fuzz::finite(hs.command.v_r_mps) && fuzz::finite(hs.command.v_l_mps));
  return 0;
}
