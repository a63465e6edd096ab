// SPDX-License-Identifier: Apache-2.0
/// @file consensus_test.cpp
/// eval::ConsensusMeter (the per-tick metric with its topology part planned once per
/// change) equals the reference consensus_disagreement to the bit, through kills,
/// revives, cuts and edge changes, with slots for some, all or none of the live hunters.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "corral/eval/referee.h"
#include "corral/scenario/loader.h"

namespace corral {
namespace {

decision::DecisionOutput slots_for(const Topology& topo, std::mt19937& rng, bool all) {
  decision::DecisionOutput o;
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int id : topo.live_ids()) {
    if (!all && rng() % 4 == 0) continue;  // one without a slot: the metric is 0
    const double phi = angle(rng);
    o.slots.push_back({id, phi, Vec2(std::cos(phi), std::sin(phi))});
  }
  return o;
}

EventSpec event_of(int kind, int hunter, int other) {
  EventSpec e;
  e.hunter = hunter;
  switch (kind) {
    case 0: e.kind = EventKind::kill; break;
    case 1: e.kind = EventKind::revive; break;
    case 2: e.kind = EventKind::cut; break;
    case 3: e.kind = EventKind::restore; break;
    default:
      e.kind = EventKind::edge;
      e.edge.from = other;
      e.edge.to = hunter;
      e.edge.params.delay_s = 0.1;
  }
  return e;
}

TEST(ConsensusMeter, EqualsTheReferenceThroughTopologyChanges) {
  const Scenario s = scenario::load_default();
  const world::World w(s);  // poses fixed: the slots vary, drawn each tick
  Topology topo(s);
  eval::ConsensusMeter meter;
  std::mt19937 rng(7);
  const std::vector<int> ids = s.hunter_ids();
  int nonzero = 0;
  for (int k = 0; k < 400; ++k) {
    if (k % 7 == 3) {
      const int h = ids[rng() % ids.size()], o = ids[rng() % ids.size()];
      if (h != o) {
        topo.apply(event_of(static_cast<int>(rng() % 5), h, o), k);
        meter.reset();  // as the Referee does after every event
      }
    }
    const decision::DecisionOutput out = slots_for(topo, rng, k % 3 != 0);
    const double ref = eval::consensus_disagreement(w, topo, out, s);
    const double fast = meter(w, topo, out, s);
    ASSERT_EQ(std::signbit(ref), std::signbit(fast)) << "tick " << k;
    ASSERT_EQ(ref, fast) << "tick " << k;
    nonzero += ref != 0.0;
  }
  EXPECT_GT(nonzero, 50);  // the comparison covered the sum, not only the early zeros
}

}  // namespace
}  // namespace corral
