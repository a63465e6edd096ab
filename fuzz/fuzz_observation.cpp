// SPDX-License-Identifier: Apache-2.0
// Fuzz target: a vehicle's observation handler. CDR bytes -> ObservationMsg -> the
// validation (bus/validate.h) -> what the hunter (or the target) does with it. An
// accepted observation must give finite wheel speeds within the wheel limit.
#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/decision/slots.h"
#include "corral/world/target.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace corral;
  const Scenario& s = fuzz::scenario();
  static const bus::SampleRules rules(s);
  msg::ObservationMsg m;
  if (!fuzz::decode<msg::ObservationMsgPubSubType>(data, size, m)) return 0;
  Observation o;
  bus::from_msg(m, o);
  const int topic = o.id == kTargetId ? kTargetId : 1;  // the key of corral/obs/<id>
  if (rules.observation(o, topic) != bus::Drop::ok) return 0;
  const double limit = s.vehicle.max_wheel_speed_mps * (1 + 1e-9);
  if (topic == kTargetId) {
    world::TargetBehaviour t(s);
    const WheelCommand c = t.step(o);
    fuzz::check(fuzz::finite(c.v_r_mps) && fuzz::finite(c.v_l_mps));
    return 0;
  }
  Topology topo(s);
  agents::Hunter h(s, 1);
  agents::Steering steer;
  steer.stage = static_cast<int>(size % 3);
  if (steer.stage == 2) {
    steer.slot_rad = 0.25 * static_cast<double>(size % 25);
    steer.slot_dir = decision::slot_direction(*steer.slot_rad);
  }
  const agents::HunterStep hs = h.step(o, steer, topo);
  fuzz::check(fuzz::finite(hs.command.v_r_mps) && fuzz::finite(hs.command.v_l_mps));
  fuzz::check(std::fabs(hs.command.v_r_mps) <= limit && std::fabs(hs.command.v_l_mps) <= limit);
  // What it shares must pass its receivers' validation.
  fuzz::check(rules.state(hs.shared, 1) == bus::Drop::ok);
  return 0;
}
