// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the world's command handler. CDR bytes -> WheelCommandMsg -> the
// validation -> World::step with it. Every pose must stay finite.
#include "corral/bus/convert.h"
#include "corral/bus/validate.h"
#include "corral/world/world.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace corral;
  const Scenario& s = fuzz::scenario();
  static const bus::SampleRules rules(s);
  msg::WheelCommandMsg m;
  if (!fuzz::decode<msg::WheelCommandMsgPubSubType>(data, size, m)) return 0;
  const WheelCommand c = bus::from_msg(m);
  if (rules.command(c, c.id) != bus::Drop::ok) return 0;
  world::World w(s);
  std::vector<const WheelCommand*> cmds(w.vehicles().size(), nullptr);
  const int i = w.index_of(c.id);
  fuzz::check(i >= 0);  // validated: a known id
  cmds[static_cast<std::size_t>(i)] = &c;
  for (int k = 0; k < 3; ++k) w.step(cmds);
  for (const auto& v : w.vehicles())
    fuzz::check(fuzz::finite(v.pose.x) && fuzz::finite(v.pose.y) && fuzz::finite(v.pose.theta));
  return 0;
}
