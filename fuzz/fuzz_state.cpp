// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the shared-state handlers of a hunter and of the decision. CDR bytes ->
// SharedStateMsg -> the validation -> Hunter::receive and Decision::receive / step. The
// decision's output from an accepted state must pass the hunters' validation.
#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/world.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace corral;
  const Scenario& s = fuzz::scenario();
  static const bus::SampleRules rules(s);
  msg::SharedStateMsg m;
  if (!fuzz::decode<msg::SharedStateMsgPubSubType>(data, size, m)) return 0;
  const SharedState st = bus::from_msg(m);
  if (rules.state(st, st.id) != bus::Drop::ok) return 0;
  decision::Decision dec(s);
  // The decision steps at most at the run's last tick + 1 (the validation's bound): a
  // state accepted near the end is stepped there, not past it.
  if (st.tick + dec.delay_ticks() > ticks(s.duration_s, s.dt_s) + 1) return 0;
  dec.receive(st);
  const decision::DecisionOutput& out = dec.step(st.tick + dec.delay_ticks(), s.hunter_ids());
  fuzz::check(rules.decision(out, static_cast<int>(out.stage)) == bus::Drop::ok);
  // A neighbour's state in a hunter, then one step on its tick-0 observation.
  const int me = st.id == 1 ? 2 : 1;
  agents::Hunter h(s, me);
  h.receive(st);
  world::World w(s);
  Observation o;
  w.observe(me, o);
  Topology topo(s);
  agents::Steering steer;
  steer.stage = static_cast<int>(out.stage);
  if (auto phi = out.slot_of(me)) {
    steer.slot_rad = *phi;
    steer.slot_dir = decision::slot_direction(*phi);
  }
  const agents::HunterStep hs = h.step(o, steer, topo);
  fuzz::check(fuzz::finite(hs.command.v_r_mps) && fuzz::finite(hs.command.v_l_mps));
  return 0;
}
