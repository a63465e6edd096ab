// SPDX-License-Identifier: Apache-2.0
/// @file topology_test.cpp
/// The delayed communication graph and the delivery rule (docs/MODEL.md §2):
/// the default ring, links and directed edge overrides, delay, loss and jitter, the
/// scenario events (edge, all_edges, cut/restore, kill/revive) through Topology::apply,
/// the decision link's delay, and EventSchedule (events by tick, file order).
///
/// Everything here is integer ticks (section 0), so expectations are exact. The one
/// statistical check (loss rate) uses a 5-sigma binomial bound: with N = 20000 draws
/// and p = 0.3, sigma = sqrt(p (1 - p) / N) = sqrt(0.21 / 20000) = 0.00324, so the
/// bound is 0.0162; the draws are seeded, so the test is deterministic, and 5 sigma
/// only guards against a biased generator.
#include "corral/common/topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "corral/common/events.h"

namespace corral {
namespace {

/// Four hunters listed in the order 3, 1, 4, 2 (so the ring is 3-1-4-2-3), dt = 0.05.
Scenario scenario4(std::vector<int> order = {3, 1, 4, 2}) {
  Scenario s;
  s.name = "topology-test";
  s.seed = 42;
  s.dt_s = 0.05;
  for (std::size_t k = 0; k < order.size(); ++k)
    s.hunters.push_back({order[k], Pose{static_cast<double>(k), 0.0, 0.0}});
  s.target.pose = Pose{0, 5, 0};
  derive_arena(s);
  return s;
}

std::vector<int> froms(const std::vector<const Topology::Edge*>& es) {
  std::vector<int> v;
  for (auto* e : es) v.push_back(e->from);
  return v;
}
std::vector<int> tos(const std::vector<const Topology::Edge*>& es) {
  std::vector<int> v;
  for (auto* e : es) v.push_back(e->to);
  return v;
}

TEST(Topology, DefaultIsTheUndirectedRingOverTheListedOrder) {
  // Given hunters listed 3, 1, 4, 2 and no topology section.
  // Then the edges are both directions of 3-1, 1-4, 4-2, 2-3 (8 directed edges), each
  // with the default delay 0.1 s, loss 0, jitter 0; 3-4 and 1-2 are absent.
  const Topology t(scenario4());
  EXPECT_EQ(t.edges().size(), 8u);
  for (auto [a, b] : std::vector<std::pair<int, int>>{{3, 1}, {1, 4}, {4, 2}, {2, 3}}) {
    for (auto [f, to] : {std::pair{a, b}, std::pair{b, a}}) {
      const Topology::Edge* e = t.find(f, to);
      ASSERT_NE(e, nullptr) << f << "->" << to;
      EXPECT_EQ(e->params.delay_s, 0.1);
      EXPECT_EQ(e->params.loss, 0.0);
      EXPECT_EQ(e->params.jitter_s, 0.0);
    }
  }
  EXPECT_EQ(t.find(3, 4), nullptr);
  EXPECT_EQ(t.find(4, 3), nullptr);
  EXPECT_EQ(t.find(1, 2), nullptr);
  EXPECT_EQ(t.find(2, 1), nullptr);
  EXPECT_EQ(t.find(1, 1), nullptr);
  // In-neighbours in sender id order, out-neighbours in receiver id order.
  EXPECT_EQ(froms(t.in_edges(1)), (std::vector<int>{3, 4}));
  EXPECT_EQ(froms(t.in_edges(2)), (std::vector<int>{3, 4}));
  EXPECT_EQ(froms(t.in_edges(3)), (std::vector<int>{1, 2}));
  EXPECT_EQ(froms(t.in_edges(4)), (std::vector<int>{1, 2}));
  EXPECT_EQ(tos(t.out_edges(1)), (std::vector<int>{3, 4}));
  EXPECT_EQ(tos(t.out_edges(3)), (std::vector<int>{1, 2}));
  for (int i : {1, 2, 3, 4})
    for (auto* e : t.in_edges(i)) EXPECT_EQ(e->to, i);
  // Ids in id order, all live.
  EXPECT_EQ(t.ids(), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(t.live_ids(), (std::vector<int>{1, 2, 3, 4}));
}

TEST(Topology, DelayGivesArrivalAtSendTickPlusDelayTicks) {
  // Given the default delay 0.1 s at dt = 0.05: d = max(1, ticks(0.1)) = 2.
  // Then a sample sent at tick k is usable from k + 2, for every k.
  const Topology t(scenario4());
  for (std::int64_t k : {0, 1, 7, 1000}) {
    EXPECT_EQ(t.arrival(3, 1, k), k + 2) << k;
    EXPECT_EQ(t.arrival(1, 3, k), k + 2) << k;
  }
  EXPECT_EQ(t.delay_ticks(*t.find(3, 1)), 2);
  // No edge: nullopt.
  EXPECT_EQ(t.arrival(1, 2, 5), std::nullopt);
}

TEST(Topology, NonWholeDelayRoundsUpAndZeroDelayMeansNextTick) {
  // Given delay 0.12 s: ticks = ceil(2.4) = 3 -> k + 3. Given delay 0: max(1, 0) = 1 ->
  // k + 1. Given delay 0.3 s: 0.3 / 0.05 = 6 (to rounding) -> 6 -> k + 6.
  Scenario s = scenario4();
  s.topology.delay_s = 0.12;
  EXPECT_EQ(Topology(s).arrival(3, 1, 10), 13);
  s.topology.delay_s = 0.0;
  EXPECT_EQ(Topology(s).arrival(3, 1, 10), 11);
  EXPECT_EQ(Topology(s).arrival(3, 1, 0), 1);
  s.topology.delay_s = 0.3;
  EXPECT_EQ(Topology(s).arrival(3, 1, 10), 16);
}

TEST(Topology, LossRateMatchesProbabilityAndIsAPureFunction) {
  // Given loss 0.3 on every edge. When 20000 samples are sent over 3 -> 1.
  // Then the lost fraction is 0.3 within 5 sigma = 0.0162 (file comment), and every
  // delivered sample still arrives at k + 2.
  Scenario s = scenario4();
  s.topology.loss = 0.3;
  const Topology a(s);
  const int N = 20000;
  int lost = 0;
  for (int k = 0; k < N; ++k) {
    const auto when = a.arrival(3, 1, k);
    if (!when)
      ++lost;
    else
      EXPECT_EQ(*when, k + 2);
  }
  EXPECT_NEAR(static_cast<double>(lost) / N, 0.3, 5.0 * std::sqrt(0.3 * 0.7 / N));
  // A second Topology of the same scenario, queried in the reverse order (and
  // interleaved with another edge), agrees on every send tick: the draw is keyed by
  // (seed, edge, tick) only.
  const Topology b(s);
  for (int k = N - 1; k >= 0; --k) {
    (void)b.arrival(1, 3, k);
    EXPECT_EQ(b.arrival(3, 1, k), a.arrival(3, 1, k)) << k;
  }
  // Different edges draw differently (not the same loss pattern on 3->1 and 1->3).
  int differ = 0;
  for (int k = 0; k < 1000; ++k)
    differ += a.arrival(3, 1, k).has_value() != a.arrival(1, 3, k).has_value();
  EXPECT_GT(differ, 0);
  // A different seed gives a different pattern.
  Scenario s2 = s;
  s2.seed = 43;
  const Topology c(s2);
  int differ_seed = 0;
  for (int k = 0; k < 1000; ++k)
    differ_seed += a.arrival(3, 1, k).has_value() != c.arrival(3, 1, k).has_value();
  EXPECT_GT(differ_seed, 0);
}

TEST(Topology, ZeroLossNeverDrops) {
  const Topology t(scenario4());
  for (int k = 0; k < 5000; ++k) ASSERT_TRUE(t.arrival(3, 1, k).has_value()) << k;
}

TEST(Topology, JitterAddsWholeTicksWithinRangeAllHitAndPure) {
  // Given delay 0.1 (2 ticks) and jitter 0.15 s: ticks(0.15 / 0.05 = 2.9999999999999996)
  // = 3, so the extra delay is a whole number in [0, 3].
  // When 4000 samples are sent. Then arrival - k - 2 is in [0, 3], each of 0, 1, 2, 3
  // occurs (each has probability 1/4: missing one in 4000 draws has probability
  // 4 (3/4)^4000 ~ 1e-500), and a second object agrees sample by sample.
  Scenario s = scenario4();
  s.topology.jitter_s = 0.15;
  const Topology a(s), b(s);
  std::set<std::int64_t> seen;
  std::vector<int> count(4, 0);
  for (int k = 0; k < 4000; ++k) {
    const auto when = a.arrival(3, 1, k);
    ASSERT_TRUE(when.has_value());
    const std::int64_t extra = *when - k - 2;
    ASSERT_GE(extra, 0);
    ASSERT_LE(extra, 3);
    seen.insert(extra);
    ++count[extra];
  }
  EXPECT_EQ(seen, (std::set<std::int64_t>{0, 1, 2, 3}));
  // Roughly uniform: each within 5 sigma of 1000 (sigma = sqrt(4000 * 0.25 * 0.75) = 27.4).
  for (int c : count) EXPECT_NEAR(c, 1000, 5 * 27.4);
  for (int k = 3999; k >= 0; --k) EXPECT_EQ(b.arrival(3, 1, k), a.arrival(3, 1, k)) << k;
  EXPECT_EQ(a.max_age_ticks(), 2 + 3);
}

TEST(Topology, EmptyLinksGiveNoEdges) {
  // Given links: [] (an explicit empty list). Then no edge exists and nothing arrives.
  Scenario s = scenario4();
  s.topology.links = std::vector<std::pair<int, int>>{};
  const Topology t(s);
  EXPECT_TRUE(t.edges().empty());
  for (int i : {1, 2, 3, 4}) {
    EXPECT_TRUE(t.in_edges(i).empty());
    EXPECT_TRUE(t.out_edges(i).empty());
    for (int j : {1, 2, 3, 4}) EXPECT_EQ(t.arrival(j, i, 0), std::nullopt);
  }
}

TEST(Topology, ExplicitLinksGiveBothDirections) {
  // Given links [[1, 2], [2, 3]] (not the ring). Then 1<->2 and 2<->3 exist, 3-4 etc. not.
  Scenario s = scenario4({1, 2, 3, 4});
  s.topology.links = std::vector<std::pair<int, int>>{{1, 2}, {2, 3}};
  const Topology t(s);
  EXPECT_EQ(t.edges().size(), 4u);
  EXPECT_NE(t.find(1, 2), nullptr);
  EXPECT_NE(t.find(2, 1), nullptr);
  EXPECT_NE(t.find(2, 3), nullptr);
  EXPECT_NE(t.find(3, 2), nullptr);
  EXPECT_EQ(t.find(3, 4), nullptr);
  EXPECT_EQ(t.find(4, 1), nullptr);
  EXPECT_TRUE(t.in_edges(4).empty());
}

TEST(Topology, EdgesOverrideOneDirectionOnly) {
  // Given the ring 1-2-3-4 (listed 1, 2, 3, 4), topology delay 0.1, and
  // edges: {from 1, to 2, delay 0.5} (overrides one direction of an existing link) and
  //        {from 1, to 3, delay 0.3, loss 0.1} (adds a directed edge: 3 receives from 1).
  Scenario s = scenario4({1, 2, 3, 4});
  EdgeSpec e12{1, 2, {}};
  e12.params.delay_s = 0.5;
  EdgeSpec e13{1, 3, {}};
  e13.params.delay_s = 0.3;
  e13.params.loss = 0.1;
  s.topology.edges = {e12, e13};
  const Topology t(s);
  // Then 1 -> 2 has delay 0.5 (10 ticks), 2 -> 1 keeps 0.1 (2 ticks).
  EXPECT_EQ(t.find(1, 2)->params.delay_s, 0.5);
  EXPECT_EQ(t.find(2, 1)->params.delay_s, 0.1);
  EXPECT_EQ(t.arrival(1, 2, 0), 10);
  EXPECT_EQ(t.arrival(2, 1, 0), 2);
  // 1 -> 3 exists with delay 0.3 and loss 0.1 (jitter: the default 0); 3 -> 1 does not.
  ASSERT_NE(t.find(1, 3), nullptr);
  EXPECT_EQ(t.find(1, 3)->params.delay_s, 0.3);
  EXPECT_EQ(t.find(1, 3)->params.loss, 0.1);
  EXPECT_EQ(t.find(1, 3)->params.jitter_s, 0.0);
  EXPECT_EQ(t.find(3, 1), nullptr);
  EXPECT_EQ(froms(t.in_edges(3)), (std::vector<int>{1, 2, 4}));
  EXPECT_EQ(tos(t.out_edges(1)), (std::vector<int>{2, 3, 4}));
  // Overriding the loss only leaves the delay of the existing link (the default).
  Scenario s2 = scenario4({1, 2, 3, 4});
  EdgeSpec l21{2, 1, {}};
  l21.params.loss = 0.25;
  s2.topology.edges = {l21};
  const Topology t2(s2);
  EXPECT_EQ(t2.find(2, 1)->params.loss, 0.25);
  EXPECT_EQ(t2.find(2, 1)->params.delay_s, 0.1);
  EXPECT_EQ(t2.find(1, 2)->params.loss, 0.0);
}

TEST(Topology, EdgeEventAddsMissingEdgeWithTopologyDefaultsAndKeepsOmittedKeys) {
  // Given topology defaults delay 0.2, jitter 0.05 and the ring 3-1-4-2.
  Scenario s = scenario4();
  s.topology.delay_s = 0.2;
  s.topology.jitter_s = 0.05;
  Topology t(s);
  // When an `edge` event {from 1, to 2, loss 0.5} applies at tick 40 (1 -> 2 is absent).
  EventSpec add;
  add.at_s = 2.0;
  add.kind = EventKind::edge;
  add.edge.from = 1;
  add.edge.to = 2;
  add.edge.params.loss = 0.5;
  t.apply(add, 40);
  // Then 1 -> 2 exists with loss 0.5 and the topology's delay 0.2 and jitter 0.05;
  // 2 -> 1 is still absent; the new edge appears in the neighbour lists in id order.
  const Topology::Edge* e = t.find(1, 2);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->params.loss, 0.5);
  EXPECT_EQ(e->params.delay_s, 0.2);
  EXPECT_EQ(e->params.jitter_s, 0.05);
  EXPECT_EQ(t.find(2, 1), nullptr);
  EXPECT_EQ(froms(t.in_edges(2)), (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(tos(t.out_edges(1)), (std::vector<int>{2, 3, 4}));
  // When an `edge` event sets only the delay of 3 -> 1. Then loss and jitter are kept.
  EventSpec d;
  d.kind = EventKind::edge;
  d.edge.from = 3;
  d.edge.to = 1;
  d.edge.params.delay_s = 0.5;
  t.apply(d, 41);
  EXPECT_EQ(t.find(3, 1)->params.delay_s, 0.5);
  EXPECT_EQ(t.find(3, 1)->params.jitter_s, 0.05);
  EXPECT_EQ(t.find(3, 1)->params.loss, 0.0);
  EXPECT_EQ(t.find(1, 3)->params.delay_s, 0.2);  // the other direction is untouched
  // The new delay applies to samples sent from now on: 0.5 s = 10 ticks + jitter in [0, 1].
  const auto when = t.arrival(3, 1, 41);
  ASSERT_TRUE(when.has_value());
  EXPECT_GE(*when, 51);
  EXPECT_LE(*when, 52);
}

TEST(Topology, AllEdgesEventSetsEveryEdge) {
  // Given the ring with delay 0.1. When all_edges {delay 0.5} applies.
  // Then every edge has delay 0.5 (10 ticks) and keeps its loss and jitter.
  Scenario s = scenario4();
  EdgeSpec lossy{3, 1, {}};
  lossy.params.loss = 0.2;
  s.topology.edges = {lossy};
  Topology t(s);
  EventSpec ev;
  ev.kind = EventKind::all_edges;
  ev.edge.params.delay_s = 0.5;
  t.apply(ev, 7);
  for (const auto& e : t.edges()) EXPECT_EQ(e.params.delay_s, 0.5) << e.from << "->" << e.to;
  EXPECT_EQ(t.find(3, 1)->params.loss, 0.2);
  EXPECT_EQ(t.find(1, 3)->params.loss, 0.0);
  EXPECT_EQ(t.edges().size(), 8u);  // adds nothing
  EXPECT_EQ(t.arrival(4, 2, 7), 17);
}

TEST(Topology, CutLosesEverythingToAndFromAndRestoreGivesItBack) {
  // Given the ring 3-1-4-2 with delay 0.1 and loss 0.
  Topology t(scenario4());
  // A sample sent by 3 before the cut is already in flight: its arrival was fixed at
  // the send tick (tick 9 -> 11) and stays valid.
  const auto in_flight = t.arrival(3, 1, 9);
  ASSERT_EQ(in_flight, 11);
  // When `cut 1` applies at tick 10.
  EventSpec cut;
  cut.kind = EventKind::cut;
  cut.hunter = 1;
  t.apply(cut, 10);
  // Then every edge to and from 1 loses every sample sent from tick 10 on...
  EXPECT_TRUE(t.is_cut(1));
  for (std::int64_t k = 10; k < 20; ++k) {
    EXPECT_EQ(t.arrival(3, 1, k), std::nullopt);
    EXPECT_EQ(t.arrival(4, 1, k), std::nullopt);
    EXPECT_EQ(t.arrival(1, 3, k), std::nullopt);
    EXPECT_EQ(t.arrival(1, 4, k), std::nullopt);
    // ... while edges not touching 1 still deliver.
    EXPECT_EQ(t.arrival(4, 2, k), k + 2);
    EXPECT_EQ(t.arrival(2, 3, k), k + 2);
  }
  // 1 is still live (a cut is not a kill).
  EXPECT_TRUE(t.live(1));
  EXPECT_EQ(t.live_ids(), (std::vector<int>{1, 2, 3, 4}));
  // When `restore 1` applies at tick 20. Then the edges deliver again with the
  // parameters they had before the cut (delay 0.1: k + 2).
  EventSpec restore;
  restore.kind = EventKind::restore;
  restore.hunter = 1;
  t.apply(restore, 20);
  EXPECT_FALSE(t.is_cut(1));
  EXPECT_EQ(t.arrival(3, 1, 20), 22);
  EXPECT_EQ(t.arrival(1, 4, 20), 22);
  EXPECT_EQ(t.find(3, 1)->params.delay_s, 0.1);
}

TEST(Topology, RestoreGivesBackThePreCutParametersEvenAfterAnEventDuringTheCut) {
  // SPEC: docs/MODEL.md §2, Events: "`restore` gives those edges back the
  // parameters they had before the cut". Read literally: an `all_edges` event while 1
  // is cut does not change what the restore gives 1's edges back (delay 0.1 s, 2 ticks),
  // while the edges not touching 1 keep the new delay (0.5 s, 10 ticks).
  Topology t(scenario4());
  EventSpec cut, all, restore;
  cut.kind = EventKind::cut;
  cut.hunter = 1;
  all.kind = EventKind::all_edges;
  all.edge.params.delay_s = 0.5;
  restore.kind = EventKind::restore;
  restore.hunter = 1;
  t.apply(cut, 10);
  t.apply(all, 12);
  t.apply(restore, 15);
  EXPECT_EQ(t.arrival(4, 2, 15), 25);  // not touching 1: the new delay
  EXPECT_EQ(t.find(3, 1)->params.delay_s, 0.1);
  EXPECT_EQ(t.arrival(3, 1, 15), 17);
  EXPECT_EQ(t.arrival(1, 4, 15), 17);
}

TEST(Topology, KillAndRevive) {
  Topology t(scenario4());
  // When `kill 4` applies at tick 30.
  EventSpec kill;
  kill.kind = EventKind::kill;
  kill.hunter = 4;
  t.apply(kill, 30);
  // Then 4 is not live, live_ids drops it (id order kept), and nothing arrives to or
  // from it; other edges still deliver.
  EXPECT_FALSE(t.live(4));
  EXPECT_EQ(t.live_ids(), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(t.ids(), (std::vector<int>{1, 2, 3, 4}));
  for (std::int64_t k = 30; k < 35; ++k) {
    EXPECT_EQ(t.arrival(4, 1, k), std::nullopt);
    EXPECT_EQ(t.arrival(4, 2, k), std::nullopt);
    EXPECT_EQ(t.arrival(1, 4, k), std::nullopt);
    EXPECT_EQ(t.arrival(2, 4, k), std::nullopt);
    EXPECT_EQ(t.arrival(3, 1, k), k + 2);
  }
  EXPECT_EQ(t.revived_at(4), -1);  // never revived
  // Killing twice changes nothing.
  t.apply(kill, 31);
  EXPECT_EQ(t.live_ids(), (std::vector<int>{1, 2, 3}));
  // When `revive 4` applies at tick 50. Then it is live again, revived_at = 50, and its
  // samples sent from 50 on arrive.
  EventSpec revive;
  revive.kind = EventKind::revive;
  revive.hunter = 4;
  t.apply(revive, 50);
  EXPECT_TRUE(t.live(4));
  EXPECT_EQ(t.live_ids(), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(t.revived_at(4), 50);
  EXPECT_EQ(t.arrival(4, 1, 50), 52);
  EXPECT_EQ(t.arrival(1, 4, 50), 52);
  // Killing the smallest id keeps the others in id order.
  EventSpec k1 = kill;
  k1.hunter = 1;
  t.apply(k1, 60);
  EXPECT_EQ(t.live_ids(), (std::vector<int>{2, 3, 4}));
  // Unknown ids are neither live nor cut.
  EXPECT_FALSE(t.live(9));
  EXPECT_FALSE(t.is_cut(9));
}

TEST(Topology, DecisionDelayTicks) {
  // d_dec = max(1, ticks(decision_delay)): 0.05 -> 1 (default), 0 -> 1, 0.12 -> 3,
  // 0.1 -> 2.
  Scenario s = scenario4();
  EXPECT_EQ(Topology(s).decision_delay_ticks(), 1);
  s.topology.decision_delay_s = 0.0;
  EXPECT_EQ(Topology(s).decision_delay_ticks(), 1);
  s.topology.decision_delay_s = 0.12;
  EXPECT_EQ(Topology(s).decision_delay_ticks(), 3);
  s.topology.decision_delay_s = 0.1;
  EXPECT_EQ(Topology(s).decision_delay_ticks(), 2);
}

TEST(Topology, ParametersInForceAtTheSendTickGovern) {
  // Given delay 0.1 (2 ticks). A sample sent at tick 5 is due at 7. When an `edge` event
  // at tick 6 raises the delay to 0.5 s, the tick-5 answer was already 7 and a sample
  // sent at tick 6 is due at 6 + 10 = 16 (delay is the one in force at the send tick).
  Topology t(scenario4());
  EXPECT_EQ(t.arrival(3, 1, 5), 7);
  EventSpec e;
  e.kind = EventKind::edge;
  e.edge.from = 3;
  e.edge.to = 1;
  e.edge.params.delay_s = 0.5;
  t.apply(e, 6);
  EXPECT_EQ(t.arrival(3, 1, 6), 16);
}

// ---------------------------------------------------------------------------------
// EventSchedule
// ---------------------------------------------------------------------------------

TEST(EventSchedule, EventsApplyAtTicksOfAtInFileOrder) {
  // Given dt = 0.05 and events in this file order:
  //   0: at 0.5 kill 2        -> ticks(10.0) = 10
  //   1: at 0.1 cut 3         -> ticks(2.0) = 2
  //   2: at 0.09 restore 3    -> ticks(1.8) = 2 (first tick at or after 0.09 s)
  //   3: at 0.0 all_edges     -> tick 0
  //   4: at 0.1 revive 2      -> tick 2
  //   5: at 0.12 edge 1->2    -> ticks(2.4) = 3
  Scenario s = scenario4();
  auto ev = [](double at, EventKind k, int h) {
    EventSpec e;
    e.at_s = at;
    e.kind = k;
    e.hunter = h;
    return e;
  };
  s.events = {ev(0.5, EventKind::kill, 2),     ev(0.1, EventKind::cut, 3),
              ev(0.09, EventKind::restore, 3), ev(0.0, EventKind::all_edges, 0),
              ev(0.1, EventKind::revive, 2),   ev(0.12, EventKind::edge, 0)};
  const EventSchedule sched(s);
  // Then tick 0 holds event 3; tick 2 holds 1, 2, 4 in file order; tick 3 holds 5;
  // tick 10 holds 0; other ticks are empty.
  ASSERT_EQ(sched.at(0).size(), 1u);
  EXPECT_EQ(sched.at(0)[0]->kind, EventKind::all_edges);
  EXPECT_TRUE(sched.at(1).empty());
  ASSERT_EQ(sched.at(2).size(), 3u);
  EXPECT_EQ(sched.at(2)[0]->kind, EventKind::cut);
  EXPECT_EQ(sched.at(2)[1]->kind, EventKind::restore);
  EXPECT_EQ(sched.at(2)[2]->kind, EventKind::revive);
  ASSERT_EQ(sched.at(3).size(), 1u);
  EXPECT_EQ(sched.at(3)[0]->kind, EventKind::edge);
  EXPECT_TRUE(sched.at(4).empty());
  EXPECT_TRUE(sched.at(9).empty());
  ASSERT_EQ(sched.at(10).size(), 1u);
  EXPECT_EQ(sched.at(10)[0]->kind, EventKind::kill);
  EXPECT_EQ(sched.at(10)[0]->hunter, 2);
  EXPECT_TRUE(sched.at(11).empty());
  EXPECT_TRUE(sched.at(-1).empty());
  EXPECT_EQ(EventSchedule::tick_of(s.events[2], s.dt_s), 2);
  // Exactly representable boundary: at 0.3 s with dt 0.1 -> tick 3 (not 4), despite
  // 0.3 / 0.1 = 2.9999999999999996.
  EventSpec e;
  e.at_s = 0.3;
  EXPECT_EQ(EventSchedule::tick_of(e, 0.1), 3);
}

TEST(EventSchedule, AppliedThroughTopologyInOrderWithinATick) {
  // Given cut 3 then restore 3 at the same tick (file order). When applied in the
  // schedule's order. Then 3 ends restored; in the reverse file order it ends cut.
  Scenario s = scenario4();
  EventSpec cut, restore;
  cut.at_s = restore.at_s = 0.1;
  cut.kind = EventKind::cut;
  restore.kind = EventKind::restore;
  cut.hunter = restore.hunter = 3;
  s.events = {cut, restore};
  {
    Topology t(s);
    const EventSchedule sched(s);
    for (const EventSpec* e : sched.at(2)) t.apply(*e, 2);
    EXPECT_FALSE(t.is_cut(3));
  }
  s.events = {restore, cut};
  {
    Topology t(s);
    const EventSchedule sched(s);
    for (const EventSpec* e : sched.at(2)) t.apply(*e, 2);
    EXPECT_TRUE(t.is_cut(3));
  }
}

}  // namespace
}  // namespace corral
