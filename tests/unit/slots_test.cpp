// SPDX-License-Identifier: Apache-2.0
/// @file slots_test.cpp
/// Slots and the decision's bookkeeping (docs/MODEL.md §§2 and 3): the slot
/// planner's ordering, best-fit offset and obstacle search, its re-check, and the
/// Decision's delay, slot (re)assignment, forgetting and team estimate. The fuzzy engine
/// itself is covered by fuzzy_test.cpp.
///
/// Tolerances: angles to 1e-12 rad. A best-fit offset is atan2 of sums of a few cos/sin
/// of angles of order pi (each faithful to ~1e-16) and the search adds whole multiples
/// of 5 degrees (one rounding each), so 1e-12 has four orders of margin. Obstacle
/// clearances in the search tests are chosen at least 0.06 m away from the keep-out
/// distance, so no result hinges on rounding.
#include "corral/decision/slots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "corral/common/messages.h"
#include "corral/decision/decision.h"

namespace corral::decision {
namespace {

constexpr double kDeg = kPi / 180.0;

/// The difference of two angles wrapped to (-pi, pi].
double angle_diff(double a, double b) {
  return wrap_angle(a - b);
}

#define EXPECT_ANGLE(a, b) EXPECT_NEAR(angle_diff((a), (b)), 0.0, 1e-12)

Scenario scenario(double capture_radius = 0.8) {
  Scenario s;
  s.name = "slots-test";
  s.dt_s = 0.05;
  s.hunters = {{1, Pose{1, 0, 0}}, {2, Pose{0, 1, 0}}, {3, Pose{-1, 0, 0}}, {4, Pose{0, -1, 0}}};
  s.target.pose = Pose{0, 0, 0};
  s.capture.radius_m = capture_radius;
  derive_arena(s);
  return s;
}

SlotHunter at_bearing(int id, double deg, double r = 1.0, const Vec2& c = Vec2(0, 0)) {
  return SlotHunter{id, true, c + r * Vec2(std::cos(deg * kDeg), std::sin(deg * kDeg))};
}

double slot_of(const SlotPlanner& p, int id) {
  for (const Slot& s : p.slots())
    if (s.id == id) return s.phi_rad;
  ADD_FAILURE() << "no slot for " << id;
  return 0.0;
}

// ---------------------------------------------------------------------------------
// SlotPlanner: ordering and best fit
// ---------------------------------------------------------------------------------

TEST(SlotPlanner, EvenlySpacedBearingsGetTheirOwnBearings) {
  // Given 4 hunters at bearings 10, 100, 190, 280 deg (ids 1..4) around the target.
  // Sorted in (-pi, pi]: 190 -> -170 (id 3, q 0), 280 -> -80 (id 4, q 1), 10 (id 1, q 2),
  // 100 (id 2, q 3); bearing - 90 q = -170, -170, -170, -170 for all.
  // Then the best fit is -170 deg, which is the 10 deg offset modulo the 90 deg spacing
  // (the offset is only defined up to which hunter is q = 0), and each hunter's slot is
  // its own bearing: 1 -> 10, 2 -> 100, 3 -> -170, 4 -> -80.
  SlotPlanner p(scenario());
  p.assign(Vec2(0, 0),
           {at_bearing(1, 10), at_bearing(2, 100), at_bearing(3, 190), at_bearing(4, 280)}, 0);
  ASSERT_TRUE(p.assigned());
  EXPECT_NEAR(std::remainder(p.offset_rad() - 10 * kDeg, 90 * kDeg), 0.0, 1e-12);
  EXPECT_ANGLE(p.offset_rad(), p.best_fit_rad());  // no obstacle: the best fit is used
  EXPECT_ANGLE(slot_of(p, 1), 10 * kDeg);
  EXPECT_ANGLE(slot_of(p, 2), 100 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), 190 * kDeg);
  EXPECT_ANGLE(slot_of(p, 4), 280 * kDeg);
  // Slots are listed by id, angles wrapped to (-pi, pi].
  const auto slots = p.slots();
  ASSERT_EQ(slots.size(), 4u);
  for (std::size_t i = 0; i < slots.size(); ++i) {
    EXPECT_EQ(slots[i].id, static_cast<int>(i) + 1);
    EXPECT_GT(slots[i].phi_rad, -kPi);
    EXPECT_LE(slots[i].phi_rad, kPi);
  }
  EXPECT_EQ(p.members(), (std::vector<int>{1, 2, 3, 4}));
}

TEST(SlotPlanner, UnevenBearingsGetTheCircularMeanOffset) {
  // Given bearings 0 (id 1), 80 (id 2), 170 (id 3), 270 = -90 (id 4).
  // Sorted: 4 (-90, q 0), 1 (0, q 1), 2 (80, q 2), 3 (170, q 3);
  // bearing - 90 q = -90, -90, -100, -100; circular mean = -95 deg (symmetric pairs).
  // Then slots: 4 -> -95, 1 -> -5, 2 -> 85, 3 -> 175.
  SlotPlanner p(scenario());
  p.assign(Vec2(0, 0),
           {at_bearing(1, 0), at_bearing(2, 80), at_bearing(3, 170), at_bearing(4, 270)}, 0);
  EXPECT_ANGLE(p.best_fit_rad(), -95 * kDeg);
  EXPECT_ANGLE(p.offset_rad(), -95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 4), -95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), -5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 2), 85 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), 175 * kDeg);
}

TEST(SlotPlanner, BearingIsAroundTheTargetNotTheOrigin) {
  // The same hunters shifted with the target to (5, -3): same slots.
  const Vec2 c(5, -3);
  SlotPlanner p(scenario());
  p.assign(c,
           {at_bearing(1, 0, 1, c), at_bearing(2, 80, 1, c), at_bearing(3, 170, 1, c),
            at_bearing(4, 270, 1, c)},
           0);
  EXPECT_ANGLE(slot_of(p, 4), -95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), 175 * kDeg);
}

TEST(SlotPlanner, TiesInBearingGoByLowerId) {
  // Given ids 5 and 2 at the same bearing 45 deg (radii 2 and 1: atan2 of a vector and
  // its double is the same double) and id 3 at -90.
  // Sorted: 3 (-90, q 0), then the tie by id: 2 (q 1), 5 (q 2).
  // bearing - 120 q = -90, 45 - 120 = -75, 45 - 240 = -195 = 165.
  // Circular mean: sum cos = 0 + 0.258819 - 0.965926 = -0.707107,
  //                sum sin = -1 - 0.965926 + 0.258819 = -1.707107,
  // atan2(-1.707107, -0.707107) = -(180 - 67.5) = -112.5 deg (tan 67.5 = 1 + sqrt 2).
  // Then slots: 3 -> -112.5, 2 -> 7.5, 5 -> 127.5. (The other tie order would swap
  // 2 and 5.)
  SlotPlanner p(scenario());
  p.assign(Vec2(0, 0), {at_bearing(5, 45, 2.0), at_bearing(3, -90), at_bearing(2, 45, 1.0)}, 0);
  EXPECT_ANGLE(p.best_fit_rad(), -112.5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), -112.5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 2), 7.5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 5), 127.5 * kDeg);
  EXPECT_EQ(p.members(), (std::vector<int>{2, 3, 5}));
}

TEST(SlotPlanner, UnknownHuntersAreOrderedLastById) {
  // Given ids 1 and 3 with no state yet, 2 known at 0 deg, 4 known at 90 deg.
  // Then the order is 2, 4 (by bearing), then 1, 3 (unknown, by id); the best fit uses
  // the known ones only: 0 - 0 = 0, 90 - 90 = 0 -> 0; slots 2 -> 0, 4 -> 90, 1 -> 180,
  // 3 -> 270 = -90.
  SlotPlanner p(scenario());
  p.assign(
      Vec2(0, 0),
      {SlotHunter{3, false, {}}, at_bearing(4, 90), SlotHunter{1, false, {}}, at_bearing(2, 0)}, 0);
  EXPECT_ANGLE(p.best_fit_rad(), 0.0);
  EXPECT_ANGLE(slot_of(p, 2), 0.0);
  EXPECT_ANGLE(slot_of(p, 4), 90 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), 180 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), -90 * kDeg);
}

// ---------------------------------------------------------------------------------
// SlotPlanner: the obstacle search
// ---------------------------------------------------------------------------------
//
// Geometry: capture radius 10 m so that a 5 deg turn moves a slot point by
// 2 * 10 * sin(2.5 deg) = 0.8724 m. Hunters at bearings 0 (id 1), 90 (id 2), 180 (id 3),
// 270 (id 4), radius 10: sorted 4 (-90), 1 (0), 2 (90), 3 (180); best fit -90; slots
// 1 -> 0, 2 -> 90, 3 -> 180, 4 -> -90. Slot 1's point is (10, 0). The keep-out distance
// is R_o + R_u + delta + k_eta = R_o + 0.18 + 0.1 + 0.3 = R_o + 0.58.

std::vector<SlotHunter> cross_hunters() {
  return {at_bearing(1, 0, 10), at_bearing(2, 90, 10), at_bearing(3, 180, 10),
          at_bearing(4, 270, 10)};
}

Scenario with_obstacle(const Vec2& centre, double radius, const Vec2& velocity = Vec2(0, 0)) {
  Scenario s = scenario(10.0);
  ObstacleSpec o;
  o.center = centre;
  o.radius_m = radius;
  o.detection_radius_m = std::max(2.5, radius);
  o.velocity_mps = velocity;
  s.obstacles = {o};
  return s;
}

TEST(SlotPlanner, ClearsUsesTheKeepOutDistance) {
  // Given an obstacle radius 0.2 at (10, 0): keep-out 0.78 m.
  SlotPlanner p(with_obstacle(Vec2(10, 0), 0.2));
  EXPECT_FALSE(p.clears(Vec2(0, 0), 0.0, 0));      // distance 0
  EXPECT_TRUE(p.clears(Vec2(0, 0), 5 * kDeg, 0));  // 0.8724 > 0.78
  EXPECT_TRUE(p.clears(Vec2(0, 0), -5 * kDeg, 0));
  EXPECT_FALSE(p.clears(Vec2(0, 0), 4 * kDeg, 0));  // 2 * 10 sin 2 = 0.698 < 0.78
  EXPECT_TRUE(p.clears(Vec2(0, 0), 90 * kDeg, 0));
}

TEST(SlotPlanner, BlockedSlotTurnsThePlusFiveDegreeStepFirst) {
  // Given the obstacle (radius 0.2, keep-out 0.78) on slot 1's point (10, 0).
  // Both +5 and -5 deg clear it (0.8724 > 0.78). Then +5 is taken (tried first):
  // offset -85, slots 1 -> 5, 2 -> 95, 3 -> -175, 4 -> -85; the best fit stays -90.
  SlotPlanner p(with_obstacle(Vec2(10, 0), 0.2));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.best_fit_rad(), -90 * kDeg);
  EXPECT_ANGLE(p.offset_rad(), -85 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), 5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 2), 95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), 185 * kDeg);
  EXPECT_ANGLE(slot_of(p, 4), -85 * kDeg);
}

TEST(SlotPlanner, WhenPlusFiveIsBlockedMinusFiveIsNext) {
  // Given the obstacle (radius 0.2) at bearing +3 deg on radius 10. Distances from it:
  // slot at 0: 2 * 10 sin 1.5 = 0.524 (blocked); +5: 2 * 10 sin 1 = 0.349 (blocked);
  // -5: 2 * 10 sin 4 = 1.395 (clear). Then offset = -90 - 5 = -95: slot 1 -> -5.
  SlotPlanner p(with_obstacle(10.0 * Vec2(std::cos(3 * kDeg), std::sin(3 * kDeg)), 0.2));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.offset_rad(), -95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), -5 * kDeg);
}

TEST(SlotPlanner, SearchOrderIsPlusOneMinusOnePlusTwo) {
  // Given a bigger obstacle (radius 0.5, keep-out 1.08) on (10, 0): +-5 deg are blocked
  // (0.8724 < 1.08), +-10 deg clear (2 * 10 sin 5 = 1.743). Then +10 is taken (+1, -1,
  // +2 in that order): offset -80, slot 1 -> 10.
  SlotPlanner p(with_obstacle(Vec2(10, 0), 0.5));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.offset_rad(), -80 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), 10 * kDeg);
}

TEST(SlotPlanner, SearchReachesMinusTwoAfterPlusTwo) {
  // Given an obstacle radius 1.0 (keep-out 1.58) at bearing +2 deg on radius 10. Slot 1's
  // point at offset step s deg is 2 * 10 sin(|s - 2| / 2) from it:
  //   0: 2*10 sin 1 = 0.349, +5: sin 1.5 -> 0.524, -5: sin 3.5 -> 1.221,
  //   +10: sin 4 -> 1.395 (all blocked), -10: sin 6 -> 2.091 (clear).
  // Then -10 is taken: offset -100, slot 1 -> -10.
  SlotPlanner r(with_obstacle(10.0 * Vec2(std::cos(2 * kDeg), std::sin(2 * kDeg)), 1.0));
  r.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(r.offset_rad(), -100 * kDeg);
  EXPECT_ANGLE(slot_of(r, 1), -10 * kDeg);
}

TEST(SlotPlanner, NoClearOffsetKeepsTheBestFit) {
  // Given an obstacle of radius 10 at the target: every slot point (at 10 m) is within
  // its keep-out 10.58 m, for every offset. Then the best fit -90 stays.
  SlotPlanner p(with_obstacle(Vec2(0, 0), 10.0));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.offset_rad(), -90 * kDeg);
  EXPECT_ANGLE(p.offset_rad(), p.best_fit_rad());
  EXPECT_ANGLE(slot_of(p, 1), 0.0);
}

TEST(SlotPlanner, RecheckKeepsWhileClearAndReSearchesWhenAMovingObstacleBlocks) {
  // Given an obstacle radius 0.2 starting at (20, 0) moving at (-1, 0) m/s, dt 0.05:
  // centre(k) = (20 - 0.05 k, 0). At k = 0 nothing blocks: offset = best fit = -90.
  SlotPlanner p(with_obstacle(Vec2(20, 0), 0.2, Vec2(-1, 0)));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.offset_rad(), -90 * kDeg);
  // At k = 150 the centre is (12.5, 0), 2.5 m from slot 1's point: still clear, kept.
  p.recheck(Vec2(0, 0), 150);
  EXPECT_ANGLE(p.offset_rad(), -90 * kDeg);
  // At k = 200 the centre is (10, 0), on slot 1's point. Then the search re-runs with
  // the same order and the same best fit: +5 clears -> offset -85; every hunter keeps
  // its place q (each slot turns by +5).
  p.recheck(Vec2(0, 0), 200);
  EXPECT_ANGLE(p.best_fit_rad(), -90 * kDeg);
  EXPECT_ANGLE(p.offset_rad(), -85 * kDeg);
  EXPECT_ANGLE(slot_of(p, 1), 5 * kDeg);
  EXPECT_ANGLE(slot_of(p, 2), 95 * kDeg);
  EXPECT_ANGLE(slot_of(p, 3), -175 * kDeg);
  EXPECT_ANGLE(slot_of(p, 4), -85 * kDeg);
  EXPECT_EQ(p.members(), (std::vector<int>{1, 2, 3, 4}));
  // At k = 400 the centre is at the target (0, 0), 10 m from every slot point: the
  // current offset clears and is kept (no return to the best fit without a block).
  p.recheck(Vec2(0, 0), 400);
  EXPECT_ANGLE(p.offset_rad(), -85 * kDeg);
}

TEST(SlotPlanner, RecheckFollowsTheNewestEstimate) {
  // Given a static obstacle (radius 0.2) at (10, 5) and the assignment made around
  // (0, 0) (clear). When the estimate moves to (0, 5), slot 1's point becomes (10, 5),
  // on the obstacle. Then the re-check turns the offset by +5 deg.
  SlotPlanner p(with_obstacle(Vec2(10, 5), 0.2));
  p.assign(Vec2(0, 0), cross_hunters(), 0);
  EXPECT_ANGLE(p.offset_rad(), -90 * kDeg);
  p.recheck(Vec2(0, 5), 1);
  EXPECT_ANGLE(p.offset_rad(), -85 * kDeg);
}

// ---------------------------------------------------------------------------------
// Decision
// ---------------------------------------------------------------------------------

/// Shared state of hunter `id` at tick `tick`, at bearing `deg` and range `r` from an
/// estimate at `est`.
SharedState state(int id, std::int64_t tick, double deg, double r, const Vec2& est = Vec2(0, 0),
                  std::int64_t source = -2, int origin = -1) {
  SharedState st;
  st.tick = tick;
  st.id = id;
  const Vec2 p = est + r * Vec2(std::cos(deg * kDeg), std::sin(deg * kDeg));
  st.pose = Pose{p.x(), p.y(), 0.0};
  TargetEstimate e;
  e.position = est;
  e.source_tick = source == -2 ? tick : source;
  e.origin_id = origin < 0 ? id : origin;
  st.estimate = e;
  return st;
}

const std::vector<int> kAll = {1, 2, 3, 4};
const double kBearings[] = {10, 100, 190, 280};

void send_all(Decision& d, std::int64_t tick, double r) {
  for (int id : kAll) d.receive(state(id, tick, kBearings[id - 1], r));
}

TEST(Decision, BeforeTheFirstOutputSearchWithNoSlots) {
  // Given a fresh decision. Then last() has tick -1, stage search, no slots.
  Decision d(scenario());
  EXPECT_EQ(d.last().tick, -1);
  EXPECT_EQ(d.last().stage, Stage::search);
  EXPECT_TRUE(d.last().slots.empty());
  EXPECT_FALSE(d.last().team_estimate.has_value());
  // When it steps with no state at all. Then every distance is infinity (L = 1): search.
  const auto& out = d.step(0, kAll);
  EXPECT_EQ(out.tick, 0);
  EXPECT_EQ(out.stage, Stage::search);
  EXPECT_TRUE(out.slots.empty());
  ASSERT_EQ(out.distance_m.size(), 4u);
  for (double x : out.distance_m) EXPECT_EQ(x, kInf);
  for (const auto& m : out.mu) {
    EXPECT_EQ(m[static_cast<int>(Label::L)], 1.0);
    EXPECT_EQ(m[static_cast<int>(Label::S)], 0.0);
  }
  EXPECT_EQ(out.ids, kAll);
}

TEST(Decision, UsesStateSentAtOrBeforeKMinusDecisionDelay) {
  // Given d_dec = max(1, ticks(0.05)) = 1, and every hunter reporting at tick 5 that it
  // is 1 m from its estimate (S = 1: hunt).
  Decision d(scenario());
  EXPECT_EQ(d.delay_ticks(), 1);
  send_all(d, 5, 1.0);
  // When the decision steps at tick 5: 5 > 5 - 1, nothing is usable yet -> search.
  EXPECT_EQ(d.step(5, kAll).stage, Stage::search);
  // At tick 6: usable (5 <= 6 - 1) -> hunt with 4 slots; distances are 1.
  const auto& out = d.step(6, kAll);
  EXPECT_EQ(out.stage, Stage::hunt);
  EXPECT_EQ(out.slots.size(), 4u);
  for (double x : out.distance_m) EXPECT_NEAR(x, 1.0, 1e-12);
}

TEST(Decision, LongerDecisionDelay) {
  // Given decision_delay 0.15 s: ticks(0.15 / 0.05) = 3. A tick-5 state is usable from
  // tick 8, not at 7.
  Scenario s = scenario();
  s.topology.decision_delay_s = 0.15;
  Decision d(s);
  EXPECT_EQ(d.delay_ticks(), 3);
  send_all(d, 5, 1.0);
  EXPECT_EQ(d.step(7, kAll).stage, Stage::search);
  EXPECT_EQ(d.step(8, kAll).stage, Stage::hunt);
}

TEST(Decision, NewestUsableStateWins) {
  // Given states at tick 3 at 5 m (M: approach) and at tick 5 at 1 m (S: hunt), d_dec 1.
  // At tick 4 only tick 3 is usable -> approach (distance 5); at tick 6 the tick-5 state
  // is the newest usable -> hunt (distance 1).
  Decision d(scenario());
  send_all(d, 3, 5.0);
  send_all(d, 5, 1.0);
  const auto& a = d.step(4, kAll);
  EXPECT_EQ(a.stage, Stage::approach);
  EXPECT_NEAR(a.distance_m[0], 5.0, 1e-12);
  const auto& b = d.step(6, kAll);
  EXPECT_EQ(b.stage, Stage::hunt);
  EXPECT_NEAR(b.distance_m[0], 1.0, 1e-12);
}

TEST(Decision, EnteringHuntAssignsSlotsAroundTheTeamEstimate) {
  // Given the hunters at bearings 10, 100, 190, 280 deg, 1 m from the estimate (0, 0).
  // Then on entering hunt each hunter's slot is its own bearing (see the planner test).
  Decision d(scenario());
  send_all(d, 5, 1.0);
  const auto& out = d.step(6, kAll);
  ASSERT_EQ(out.stage, Stage::hunt);
  ASSERT_EQ(out.slots.size(), 4u);
  for (int id : kAll) {
    ASSERT_TRUE(out.slot_of(id).has_value());
    EXPECT_ANGLE(*out.slot_of(id), kBearings[id - 1] * kDeg);
  }
  // The slots stay while the live set is unchanged, even when the hunters move (the
  // decision only re-checks them against obstacles): hunters rotated by 40 deg.
  for (int id : kAll) d.receive(state(id, 6, kBearings[id - 1] + 40, 1.0));
  const auto& kept = d.step(7, kAll);
  ASSERT_EQ(kept.stage, Stage::hunt);
  for (int id : kAll) EXPECT_ANGLE(*kept.slot_of(id), kBearings[id - 1] * kDeg);
}

TEST(Decision, LiveSetChangeReassigns) {
  // Given hunt with slots over 1..4. When hunter 4 is no longer live.
  // Then the slots are re-assigned over 1, 2, 3 at bearings 10, 100, 190:
  // sorted 3 (-170, q 0), 1 (10, q 1), 2 (100, q 2); bearing - 120 q = -170, -110, -140;
  // circular mean -140 (symmetric). Slots 3 -> -140, 1 -> -20, 2 -> 100.
  Decision d(scenario());
  send_all(d, 5, 1.0);
  ASSERT_EQ(d.step(6, kAll).stage, Stage::hunt);
  const std::vector<int> three = {1, 2, 3};
  const auto& out = d.step(7, three);
  ASSERT_EQ(out.stage, Stage::hunt);
  ASSERT_EQ(out.slots.size(), 3u);
  EXPECT_FALSE(out.slot_of(4).has_value());
  EXPECT_ANGLE(*out.slot_of(3), -140 * kDeg);
  EXPECT_ANGLE(*out.slot_of(1), -20 * kDeg);
  EXPECT_ANGLE(*out.slot_of(2), 100 * kDeg);
  EXPECT_EQ(out.ids, three);
  // When 4 is live again, the four get re-assigned: back to their bearings.
  const auto& again = d.step(8, kAll);
  ASSERT_EQ(again.slots.size(), 4u);
  for (int id : kAll) EXPECT_ANGLE(*again.slot_of(id), kBearings[id - 1] * kDeg);
}

TEST(Decision, ForgetDropsEverythingOfAHunter) {
  // Given all four reported at tick 5 and 4 also has a state in flight (tick 9).
  Decision d(scenario());
  send_all(d, 5, 1.0);
  d.receive(state(4, 9, 280, 1.0));
  ASSERT_EQ(d.step(6, kAll).stage, Stage::hunt);
  // When 4 is forgotten (killed) and, say, still listed. Then it has no state: distance
  // infinity, and the tick-9 sample in flight is gone too (still infinity at tick 12).
  d.forget(4);
  const auto& out = d.step(7, kAll);
  EXPECT_EQ(out.distance_m[3], kInf);
  EXPECT_NEAR(out.distance_m[0], 1.0, 1e-12);
  EXPECT_EQ(d.step(12, kAll).distance_m[3], kInf);
}

TEST(Decision, TeamEstimateIsNewestBySourceTickTiesByLowerOrigin) {
  // Given usable states whose estimates are: 1: source 3, origin 1, at (0, 0);
  // 2: source 5, origin 3, at (0.1, 0); 3: source 5, origin 2, at (0.2, 0); 4: none.
  // Then the team estimate is 3's: source 5 (newest), origin 2 < 3. Hunter 4's distance
  // is infinity.
  Decision d(scenario());
  d.receive(state(1, 5, 10, 1.0, Vec2(0, 0), 3, 1));
  d.receive(state(2, 5, 100, 1.0, Vec2(0.1, 0), 5, 3));
  d.receive(state(3, 5, 190, 1.0, Vec2(0.2, 0), 5, 2));
  SharedState s4;
  s4.tick = 5;
  s4.id = 4;
  s4.pose = Pose{0, -1, 0};
  d.receive(s4);
  const auto& out = d.step(6, kAll);
  ASSERT_TRUE(out.team_estimate.has_value());
  EXPECT_EQ(out.team_estimate->source_tick, 5);
  EXPECT_EQ(out.team_estimate->origin_id, 2);
  EXPECT_EQ(out.team_estimate->position, Vec2(0.2, 0));
  EXPECT_EQ(out.distance_m[3], kInf);
  // L_im is from each hunter's reported position to its own reported estimate: 1 m.
  EXPECT_NEAR(out.distance_m[1], 1.0, 1e-12);
}

TEST(Decision, SlotsAreRecheckedAgainstObstacles) {
  // Given an obstacle radius 0.2 moving at (-1, 0) from (20, 0), capture radius 10 and
  // hunters around (0, 0) at 0, 90, 180, 270 deg, 1 m away (S: hunt). The decision
  // assigns at tick 6 (clear: slot 1 at 0 deg) and re-checks every tick: at tick 200 the
  // obstacle sits on slot 1's point (10, 0) and the offset turns +5 deg.
  Scenario s = with_obstacle(Vec2(20, 0), 0.2, Vec2(-1, 0));
  Decision d(s);
  const double b[] = {0, 90, 180, 270};
  for (int id : kAll) d.receive(state(id, 5, b[id - 1], 1.0));
  auto out = d.step(6, kAll);
  ASSERT_EQ(out.stage, Stage::hunt);
  EXPECT_ANGLE(*out.slot_of(1), 0.0);
  // At tick 150 the centre is (12.5, 0): clear, kept.
  out = d.step(150, kAll);
  EXPECT_ANGLE(*out.slot_of(1), 0.0);
  // At tick 200 the centre is 20 - 0.05 * 200 = 10: on slot 1's point -> +5 deg.
  out = d.step(200, kAll);
  ASSERT_EQ(out.stage, Stage::hunt);
  EXPECT_ANGLE(*out.slot_of(1), 5 * kDeg);
  EXPECT_ANGLE(*out.slot_of(2), 95 * kDeg);
}

}  // namespace
}  // namespace corral::decision
