// SPDX-License-Identifier: Apache-2.0
/// @file link_test.cpp
/// decision::Link, the decision's end of the hunters -> decision link (docs/MODEL.md §2,
/// §8 step 3): the states tick k waits for (sent at or before k - d_dec by the hunters
/// live then), kill forgetting, a revived hunter waited for from its revive, repeats and
/// strangers dropped. Ticks are integers: every check is exact.
#include "corral/decision/link.h"

#include <gtest/gtest.h>

#include <vector>

namespace corral::decision {
namespace {

/// Hunters 1-3, dt 0.05 s, decision delay 0.1 s: d_dec = 2 ticks.
Scenario three() {
  Scenario s;
  s.name = "link-test";
  s.dt_s = 0.05;
  s.topology.decision_delay_s = 0.1;
  s.hunters = {{1, Pose{1, 1, 0}}, {2, Pose{2, 1, 0}}, {3, Pose{3, 1, 0}}};
  s.target.pose = Pose{5, 5, 0};
  return s;
}

SharedState state(int id, std::int64_t tick) {
  SharedState st;
  st.id = id;
  st.tick = tick;
  st.pose = Pose{static_cast<double>(id), 1, 0};
  return st;
}

EventSpec event(EventKind k, int id) {
  EventSpec e;
  e.kind = k;
  e.hunter = id;
  return e;
}
EventSpec kill(int id) {
  return event(EventKind::kill, id);
}

std::vector<std::pair<int, std::int64_t>> missing(const Link& l, std::int64_t k) {
  std::vector<std::pair<int, std::int64_t>> out;
  l.for_each_missing(k, [&](int id, std::int64_t t) { out.emplace_back(id, t); });
  return out;
}

const std::vector<int> kAll{1, 2, 3};

TEST(Link, TickKWaitsForTheStatesSentAtKMinusTheDelay) {
  Link l(three());
  ASSERT_EQ(l.delay_ticks(), 2);
  l.expect(0);
  EXPECT_TRUE(l.complete(0));
  EXPECT_TRUE(l.complete(1));
  EXPECT_EQ(missing(l, 2), (std::vector<std::pair<int, std::int64_t>>{{1, 0}, {2, 0}, {3, 0}}));
  l.offer(state(1, 0));
  l.offer(state(3, 0));
  EXPECT_EQ(missing(l, 2), (std::vector<std::pair<int, std::int64_t>>{{2, 0}}));
  l.offer(state(2, 0));
  EXPECT_TRUE(l.complete(2));
  l.expect(1);
  EXPECT_FALSE(l.complete(3));
}

TEST(Link, AKilledHunterIsNoLongerWaitedForAndItsOlderStatesAreDropped) {
  Link l(three());
  l.expect(0);
  l.expect(1);
  l.apply(kill(2), 2);
  l.expect(2);
  for (int id : {1, 3})
    for (std::int64_t t = 0; t <= 2; ++t) EXPECT_TRUE(l.offer(state(id, t)));
  EXPECT_TRUE(l.complete(4));
  EXPECT_FALSE(l.offer(state(2, 1)));  // sent before its kill, arriving after it
  EXPECT_EQ(l.dropped(), 1);
}

TEST(Link, ARevivedHunterIsWaitedForFromItsReviveTick) {
  Link l(three());
  l.apply(kill(2), 0);
  for (std::int64_t t = 0; t < 5; ++t) l.expect(t);
  l.apply(event(EventKind::revive, 2), 5);
  l.expect(5);
  for (int id : {1, 3})
    for (std::int64_t t = 0; t <= 5; ++t) l.offer(state(id, t));
  EXPECT_TRUE(l.complete(6));  // needs states sent at <= 4: hunter 2 was dead
  EXPECT_EQ(missing(l, 7), (std::vector<std::pair<int, std::int64_t>>{{2, 5}}));
  EXPECT_TRUE(l.offer(state(2, 5)));
  EXPECT_TRUE(l.complete(7));
}

TEST(Link, RepeatsAndStrangersAreDropped) {
  Link l(three());
  l.expect(0);
  EXPECT_TRUE(l.offer(state(1, 0)));
  EXPECT_FALSE(l.offer(state(1, 0)));
  EXPECT_FALSE(l.offer(state(9, 0)));
  EXPECT_EQ(l.dropped(), 2);
}

TEST(Link, StatesReachTheDecisionWithTheDelayApplied) {
  // Given hunter 1 with a state of tick 0 that names the target 3 m away
  Link l(three());
  l.expect(0);
  SharedState st = state(1, 0);
  TargetEstimate e;
  e.position = Vec2(4, 1);
  e.source_tick = 0;
  st.estimate = e;
  l.offer(st);
  // Then the decision's tick 1 does not use it yet (d_dec = 2) and its tick 2 does
  EXPECT_EQ(l.step(1, kAll).distance_m[0], kInf);
  EXPECT_DOUBLE_EQ(l.step(2, kAll).distance_m[0], 3.0);
}

}  // namespace
}  // namespace corral::decision
