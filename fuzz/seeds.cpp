// SPDX-License-Identifier: Apache-2.0
// Writes the fuzz targets' seed corpora: samples as the processes send them, from the
// first ticks of the default scenario run with the cores (as the oracle does).
//   fuzz_seeds OUT_DIR   ->  OUT_DIR/{observation,command,state,decision}/seed-N
#include <filesystem>
#include <fstream>

#include "corral/agents/hunter.h"
#include "corral/bus/convert.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/target.h"
#include "corral/world/world.h"
#include "harness.h"

namespace fs = std::filesystem;
using namespace corral;

static void put(const fs::path& dir, int n, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(dir);
  std::ofstream f(dir / ("seed-" + std::to_string(n)), std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const fs::path out = argv[1];
  const Scenario& s = fuzz::scenario();
  world::World w(s);
  Topology topo(s);
  world::TargetBehaviour target(s);
  decision::Decision dec(s);
  std::vector<agents::Hunter> hunters;
  for (int id : s.hunter_ids()) hunters.emplace_back(s, id);
  decision::DecisionOutput last;
  int n = 0;
  for (std::int64_t k = 0; k < 400; ++k) {
    const auto& vs = w.vehicles();
    std::vector<WheelCommand> cmds(vs.size());
    std::vector<const WheelCommand*> ptr(vs.size(), nullptr);
    agents::Steering steer;
    steer.stage = static_cast<int>(last.stage);
    const bool keep = k % 20 == 0;
    for (std::size_t i = 0; i < vs.size(); ++i) {
      Observation o;
      w.observe(vs[i].id, o);
      msg::ObservationMsg om;
      bus::to_msg(o, om);
      if (keep) put(out / "observation", n++, fuzz::encode<msg::ObservationMsgPubSubType>(om));
      if (i == 0) {
        cmds[i] = target.step(o);
      } else {
        agents::Steering st = steer;
        if (auto phi = last.slot_of(vs[i].id)) {
          st.slot_rad = *phi;
          st.slot_dir = decision::slot_direction(*phi);
        }
        const agents::HunterStep hs = hunters[i - 1].step(o, st, topo);
        cmds[i] = hs.command;
        dec.receive(hs.shared);
        for (auto& other : hunters) other.receive(hs.shared);
        msg::SharedStateMsg sm;
        bus::to_msg(hs.shared, sm);
        if (keep) put(out / "state", n++, fuzz::encode<msg::SharedStateMsgPubSubType>(sm));
      }
      msg::WheelCommandMsg cm;
      bus::to_msg(cmds[i], cm);
      if (keep) put(out / "command", n++, fuzz::encode<msg::WheelCommandMsgPubSubType>(cm));
      ptr[i] = &cmds[i];
    }
    last = dec.step(k, s.hunter_ids());
    msg::DecisionMsg dm;
    bus::to_msg(last, dm);
    if (keep || last.stage == decision::Stage::hunt)
      put(out / "decision", n++, fuzz::encode<msg::DecisionMsgPubSubType>(dm));
    w.step(ptr);
  }
  return 0;
}
