// SPDX-License-Identifier: Apache-2.0
/// @file receiver_test.cpp
/// agents::Receiver, the one implementation of the delivery rule (docs/MODEL.md §2) and of
/// kill / revive forgetting: what a receiver expects and when, that it waits for exactly
/// those samples, delivers them when due, drops what the rule loses, forgets a killed
/// sender, starts empty after its own revive, and (realtime) counts late and superseded
/// samples. Ticks are integers: every check is exact.
#include "corral/agents/receiver.h"

#include <gtest/gtest.h>

#include <vector>

#include "corral/common/topology.h"

namespace corral::agents {
namespace {

/// Hunters 1-3 in a ring (edges both ways 1-2, 2-3, 3-1), dt 0.05 s, link delay 0.1 s:
/// a sample sent at tick t is usable from t + 2.
Scenario ring() {
  Scenario s;
  s.name = "receiver-test";
  s.dt_s = 0.05;
  s.topology.delay_s = 0.1;
  s.hunters = {{1, Pose{1, 1, 0}}, {2, Pose{2, 1, 0}}, {3, Pose{3, 1, 0}}};
  s.target.pose = Pose{5, 5, 0};
  s.arena.min = Vec2(0, 0);
  s.arena.max = Vec2(9, 6);
  s.arena.given = true;
  return s;
}

/// A shared state of hunter `id` at `tick` whose target estimate names that tick, so that
/// the receiving hunter's estimate tells which sample it used last.
SharedState state(int id, std::int64_t tick) {
  SharedState st;
  st.id = id;
  st.tick = tick;
  st.pose = Pose{static_cast<double>(id), 1, 0};
  TargetEstimate e;
  e.position = Vec2(5, 5);
  e.source_tick = tick;
  e.origin_id = id;
  st.estimate = e;
  return st;
}

EventSpec event(EventKind k, int hunter) {
  EventSpec e;
  e.kind = k;
  e.hunter = hunter;
  return e;
}

std::vector<std::pair<int, std::int64_t>> missing(const Receiver& r, std::int64_t k) {
  std::vector<std::pair<int, std::int64_t>> out;
  r.for_each_missing(k, [&](int from, std::int64_t t, bool, bool) { out.emplace_back(from, t); });
  return out;
}

TEST(Receiver, WaitsForEachInNeighbourSampleWhenDueAndDeliversIt) {
  // Given hunter 1 of the ring, tick 0 expected (in-neighbours 2 and 3)
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  // Then nothing is due before tick 2, and both samples of tick 0 are due at 2
  EXPECT_TRUE(r.complete(1));
  EXPECT_FALSE(r.complete(2));
  EXPECT_EQ(missing(r, 2), (std::vector<std::pair<int, std::int64_t>>{{2, 0}, {3, 0}}));
  // When hunter 3's arrives, only hunter 2's is missing
  r.offer(state(3, 0));
  EXPECT_EQ(missing(r, 2), (std::vector<std::pair<int, std::int64_t>>{{2, 0}}));
  r.offer(state(2, 0));
  EXPECT_TRUE(r.complete(2));
  // When delivered at tick 1 nothing is used yet; at tick 2 both are
  r.deliver(1);
  EXPECT_FALSE(r.hunter().estimate().has_value());
  EXPECT_EQ(r.pending(), 2u);
  r.deliver(2);
  ASSERT_TRUE(r.hunter().estimate().has_value());
  EXPECT_EQ(r.hunter().estimate()->source_tick, 0);
  EXPECT_EQ(r.pending(), 0u);
}

TEST(Receiver, KeepsASampleThatArrivesBeforeItsTickIsExpected) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  r.offer(state(2, 1));  // the sender is a tick ahead of this receiver
  r.expect(1, topo);
  r.offer(state(2, 0));
  r.offer(state(3, 0));
  r.offer(state(3, 1));
  EXPECT_TRUE(r.complete(3));
  r.deliver(3);
  EXPECT_EQ(r.hunter().estimate()->source_tick, 1);
}

TEST(Receiver, DropsWhatTheRuleLosesAndWhatIsNotForIt) {
  // Given edge 2 -> 1 cut off by an event: hunter 1 expects only hunter 3's samples
  Scenario s = ring();
  s.topology.edges.push_back({2, 1, EdgeParamsSpec{std::nullopt, 0.999999, std::nullopt}});
  Topology topo(s);
  Receiver r(s, 1);
  for (std::int64_t t = 0; t < 50; ++t) r.expect(t, topo);
  // Then (almost) every sample of hunter 2 is lost by the rule and not waited for
  EXPECT_GE(r.stats().lost_by_rule, 49);
  for (std::int64_t t = 0; t < 50; ++t) r.offer(state(2, t));
  EXPECT_GE(r.stats().dropped, 49);
  // and a repeat of a sample already held is dropped as well
  r.offer(state(3, 10));
  const long before = r.stats().dropped;
  r.offer(state(3, 10));
  EXPECT_EQ(r.stats().dropped, before + 1);
}

TEST(Receiver, ForgetsAKilledSenderAndStopsWaitingForIt) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  r.expect(1, topo);
  r.offer(state(2, 0));
  // When hunter 2 is killed at tick 2 (Topology first, then the receiver)
  const EventSpec kill = event(EventKind::kill, 2);
  topo.apply(kill, 2);
  r.apply(kill, 2);
  r.expect(2, topo);
  // Then none of its samples is waited for or kept, and a late one is dropped
  EXPECT_EQ(missing(r, 4), (std::vector<std::pair<int, std::int64_t>>{{3, 0}, {3, 1}, {3, 2}}));
  r.offer(state(2, 1));
  r.offer(state(3, 0));
  r.offer(state(3, 1));
  r.offer(state(3, 2));
  r.deliver(4);
  EXPECT_EQ(r.hunter().estimate()->origin_id, 3);
  EXPECT_EQ(r.pending(), 0u);
}

TEST(Receiver, StartsEmptyAfterItsOwnReviveAndIgnoresOlderSamples) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  r.offer(state(2, 0));
  r.offer(state(3, 0));
  r.deliver(2);
  ASSERT_TRUE(r.hunter().estimate().has_value());
  const EventSpec kill = event(EventKind::kill, 1), revive = event(EventKind::revive, 1);
  topo.apply(kill, 3);
  r.apply(kill, 3);
  EXPECT_FALSE(r.alive());
  r.expect(3, topo);
  r.expect(4, topo);
  topo.apply(revive, 5);
  r.apply(revive, 5);
  r.expect(5, topo);
  ASSERT_TRUE(r.alive());
  EXPECT_FALSE(r.hunter().estimate().has_value());  // empty memory
  r.offer(state(2, 4));                             // sent before its revive: not for it
  EXPECT_EQ(r.stats().dropped, 1);
  EXPECT_EQ(missing(r, 7), (std::vector<std::pair<int, std::int64_t>>{{2, 5}, {3, 5}}));
}

TEST(Receiver, AMissOfItselfSkipsOnlyThatTick) {
  const Scenario s = ring();
  Receiver r(s, 2);
  r.apply(event(EventKind::miss, 2), 7);
  r.apply(event(EventKind::miss, 3), 8);  // another hunter's miss is not its own
  EXPECT_TRUE(r.misses(7));
  EXPECT_FALSE(r.misses(6));
  EXPECT_FALSE(r.misses(8));
}

TEST(Receiver, RealtimeCountsALateSampleOnceAndUsesItWhenItComes) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  r.offer(state(3, 0));
  r.deliver(2, true);
  r.deliver(3, true);
  EXPECT_EQ(r.stats().late, 1);  // hunter 2's of tick 0, once however long it is missing
  EXPECT_EQ(r.hunter().estimate()->origin_id, 3);
  r.offer(state(2, 0));
  r.deliver(4, true);
  EXPECT_EQ(r.pending(), 0u);
  EXPECT_EQ(r.stats().late, 1);
}

TEST(Receiver, RealtimeDropsASampleOnceANewerOneOfItsSenderWasUsed) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.expect(0, topo);
  r.expect(1, topo);
  r.offer(state(2, 1));  // tick 0's never comes (its sender skipped the tick)
  r.offer(state(3, 0));
  r.offer(state(3, 1));
  r.deliver(3, true);  // 2@0 is late; 2@1 is used after it in the same pass
  EXPECT_EQ(r.stats().late, 1);
  EXPECT_EQ(r.hunter().estimate()->source_tick, 1);
  r.deliver(4, true);  // from now on 2@0 is superseded: no longer waited for
  EXPECT_EQ(r.stats().superseded, 1);
  EXPECT_EQ(r.pending(), 0u);
}

TEST(Receiver, TracksTheAgeOfEveryUsedSampleWhenAsked) {
  const Scenario s = ring();
  Topology topo(s);
  Receiver r(s, 1);
  r.track_ages(true);
  r.expect(0, topo);
  r.offer(state(2, 0));
  r.offer(state(3, 0));
  r.deliver(3);
  EXPECT_EQ(r.ages().histogram.at(2).at(3), 1);
  EXPECT_EQ(r.ages().changes.at(3).front(), (std::pair<std::int64_t, std::int64_t>{0, 3}));
}

}  // namespace
}  // namespace corral::agents
