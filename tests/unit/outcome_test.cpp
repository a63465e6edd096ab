// SPDX-License-Identifier: Apache-2.0
/// @file outcome_test.cpp
/// Outcome rules and run metrics (docs/MODEL.md §5): the capture condition and
/// its edge cases, the capture hold and the run's end, collision events (pairs entering
/// contact), minimum clearance, path length, control effort and stage time.
///
/// Tolerances: tick counts are integers and exact. Distances built from axis-aligned
/// positions are exact (sqrt(fl(r^2)) == r in IEEE arithmetic); the capture-radius
/// boundary is probed 1e-9 m either side, far above rounding (1e-16) and far below any
/// physical scale. Motion is driven by equal wheel speeds along theta = 0, so x advances
/// by fl(0.7 * 0.05) = 0.035 m per tick with rounding below 1e-15 over 20 ticks;
/// contact thresholds are placed at least 0.0175 m from every position reached, and
/// metrics built from those positions are checked to 1e-12.
#include "corral/world/outcome.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "corral/world/world.h"

namespace corral::world {
namespace {

constexpr double kDeg = kPi / 180.0;

Vec2 polar(double r, double deg) {
  return r * Vec2(std::cos(deg * kDeg), std::sin(deg * kDeg));
}

// ---------------------------------------------------------------------------------
// capture_condition and largest_angular_gap
// ---------------------------------------------------------------------------------

TEST(CaptureCondition, ThreeHuntersEvenlyOnTheCircle) {
  // Given 3 hunters at 0.8 m and 0, 120, 240 deg: gaps 120 deg < 180. Then captured.
  const std::vector<Vec2> h = {Vec2(0.8, 0), polar(0.8, 120), polar(0.8, 240)};
  EXPECT_TRUE(capture_condition(Vec2(0, 0), h, 0.8, 0.15));
  // Around a target elsewhere, likewise.
  const Vec2 t(3, -2);
  EXPECT_TRUE(capture_condition(t, {t + h[0], t + h[1], t + h[2]}, 0.8, 0.15));
}

TEST(CaptureCondition, RadiusPlusMinusToleranceBoundaries) {
  // Given R_c = 0.8, tolerance 0.15: the band is [0.65, 0.95]. One hunter on the +x axis
  // at distance r, the other two at 0.8 m, 120 and 240 deg.
  auto with = [](double r) {
    return capture_condition(Vec2(0, 0), {Vec2(r, 0), polar(0.8, 120), polar(0.8, 240)}, 0.8, 0.15);
  };
  EXPECT_TRUE(with(0.65 + 1e-9));
  EXPECT_FALSE(with(0.65 - 1e-9));
  EXPECT_TRUE(with(0.95 - 1e-9));
  EXPECT_FALSE(with(0.95 + 1e-9));
  EXPECT_TRUE(with(0.8));
  EXPECT_FALSE(with(0.3));
  EXPECT_FALSE(with(2.0));
}

TEST(CaptureCondition, NeedsAtLeastThreeHunters) {
  // Two hunters on the circle, opposite or not: never (section 5).
  EXPECT_FALSE(capture_condition(Vec2(0, 0), {Vec2(0.8, 0), Vec2(-0.8, 0)}, 0.8, 0.15));
  EXPECT_FALSE(capture_condition(Vec2(0, 0), {Vec2(0.8, 0), Vec2(0, 0.8)}, 0.8, 0.15));
  EXPECT_FALSE(capture_condition(Vec2(0, 0), {Vec2(0.8, 0)}, 0.8, 0.15));
  EXPECT_FALSE(capture_condition(Vec2(0, 0), {}, 0.8, 0.15));
}

TEST(CaptureCondition, TargetOnTheHullEdgeIsNotStrictlyInside) {
  // Given hunters at 0, 90 and 180 deg (exact axis points): the target lies on the edge
  // from 0 to 180 deg; bearings 0, pi/2, pi give a wrap-around gap 0 + 2 pi - pi = pi
  // exactly. Then not captured (the gap must be below pi).
  const std::vector<Vec2> edge = {Vec2(0.8, 0), Vec2(0, 0.8), Vec2(-0.8, 0)};
  EXPECT_EQ(largest_angular_gap(Vec2(0, 0), edge), kPi);
  EXPECT_FALSE(capture_condition(Vec2(0, 0), edge, 0.8, 0.15));
  // Moving the third hunter 1e-6 m below the axis puts the target strictly inside:
  // bearings -pi + 1.25e-6, 0, pi/2 -> largest gap pi - 1.25e-6 < pi.
  const std::vector<Vec2> inside = {Vec2(0.8, 0), Vec2(0, 0.8), Vec2(-0.8, -1e-6)};
  EXPECT_LT(largest_angular_gap(Vec2(0, 0), inside), kPi);
  EXPECT_TRUE(capture_condition(Vec2(0, 0), inside, 0.8, 0.15));
  // And 1e-6 m above: the target is outside (gap pi + 1.25e-6).
  const std::vector<Vec2> outside = {Vec2(0.8, 0), Vec2(0, 0.8), Vec2(-0.8, 1e-6)};
  EXPECT_GT(largest_angular_gap(Vec2(0, 0), outside), kPi);
  EXPECT_FALSE(capture_condition(Vec2(0, 0), outside, 0.8, 0.15));
}

TEST(CaptureCondition, AllHuntersOnOneSideIsNotCaptured) {
  // Four hunters at 0.8 m within a 150 deg arc (0, 50, 100, 150): gap 210 deg.
  EXPECT_FALSE(capture_condition(
      Vec2(0, 0), {polar(0.8, 0), polar(0.8, 50), polar(0.8, 100), polar(0.8, 150)}, 0.8, 0.15));
}

TEST(LargestAngularGap, WrapAround) {
  // Given bearings 170, -170 (= 190) and 0 deg. Sorted -170, 0, 170: gaps 170, 170 and the
  // wrap-around 170 -> 190 = 20. Then 170 deg (to 1e-12).
  EXPECT_NEAR(largest_angular_gap(Vec2(0, 0), {polar(1, 170), polar(1, -170), polar(1, 0)}),
              170 * kDeg, 1e-12);
  // Given 10, 20, 30 deg: the wrap-around 30 -> 370 is the largest: 340 deg.
  EXPECT_NEAR(largest_angular_gap(Vec2(0, 0), {polar(1, 30), polar(1, 10), polar(1, 20)}),
              340 * kDeg, 1e-12);
  // Given 175 and -175 and 0: the gap across pi is only 10; the largest is 175.
  EXPECT_NEAR(largest_angular_gap(Vec2(0, 0), {polar(1, 175), polar(1, -175), polar(1, 0)}),
              175 * kDeg, 1e-12);
  // A square: 90 deg. One point: a full turn. Around another centre likewise.
  EXPECT_NEAR(largest_angular_gap(Vec2(0, 0), {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)}),
              90 * kDeg, 1e-12);
  EXPECT_NEAR(largest_angular_gap(Vec2(0, 0), {Vec2(1, 1)}), 2 * kPi, 1e-12);
  EXPECT_NEAR(largest_angular_gap(Vec2(5, 5), {Vec2(6, 5), Vec2(5, 6), Vec2(4, 5), Vec2(5, 4)}),
              90 * kDeg, 1e-12);
}

// ---------------------------------------------------------------------------------
// OutcomeTracker: the hold and the end of the run
// ---------------------------------------------------------------------------------

/// Hunters 1-3 on the capture circle (0.8 m at 90, 210, 330 deg) around a static target
/// at the origin; hunter 4 far away at (5, 5), so the condition holds exactly while 4
/// is not live.
Scenario circle_scenario() {
  Scenario s;
  s.name = "outcome-test";
  s.dt_s = 0.05;
  s.duration_s = 60.0;
  const Vec2 a = polar(0.8, 90), b = polar(0.8, 210), c = polar(0.8, 330);
  s.hunters = {{1, Pose{a.x(), a.y(), 0}},
               {2, Pose{b.x(), b.y(), 0}},
               {3, Pose{c.x(), c.y(), 0}},
               {4, Pose{5, 5, 0}}};
  s.target.pose = Pose{0, 0, 0};
  derive_arena(s);
  return s;
}

EventSpec event(EventKind k, int hunter) {
  EventSpec e;
  e.kind = k;
  e.hunter = hunter;
  return e;
}

/// Runs world + tracker to the end: `before(k, w)` applies events of tick k, `cmds(k, w)`
/// gives the commands of tick k (indexed like vehicles()). Returns the tick at which
/// evaluate() first said "done" (-1 if it never did within `max_ticks`), after the final
/// bookkeeping (finish, with no hunter lost).
std::int64_t run(
    World& w, OutcomeTracker& t, const std::function<void(std::int64_t, World&)>& before,
    const std::function<std::vector<const WheelCommand*>(std::int64_t, const World&)>& cmds,
    std::int64_t max_ticks = 5000) {
  for (std::int64_t k = 0; k <= max_ticks; ++k) {
    EXPECT_EQ(w.tick(), k);
    if (before) before(k, w);
    if (t.evaluate(w)) {
      t.finish(w, {});
      return k;
    }
    w.step(cmds ? cmds(k, w) : std::vector<const WheelCommand*>(w.vehicles().size(), nullptr));
  }
  return -1;
}

TEST(OutcomeTracker, CaptureFromTickZeroHoldsTenTicks) {
  // Given hold 0.5 s at dt 0.05: H = max(1, ticks(0.5)) = 10, and the condition holding
  // from tick 0 (hunter 4 killed before tick 0 is evaluated).
  // Then the hold completes at tick 9 = k_c + H - 1 with k_c = 0; captured; 10 ticks.
  const Scenario s = circle_scenario();
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 0) w.apply_event(event(EventKind::kill, 4));
      },
      nullptr);
  EXPECT_EQ(end, 9);
  const Outcome& o = t.outcome();
  EXPECT_TRUE(o.captured);
  ASSERT_TRUE(o.capture_tick.has_value());
  EXPECT_EQ(*o.capture_tick, 0);
  EXPECT_EQ(o.end_tick, 9);
  EXPECT_EQ(o.ticks(), 10);
  EXPECT_TRUE(t.done());
  EXPECT_EQ(o.collisions, 0);
}

TEST(OutcomeTracker, ConditionNeedsEveryLiveHunter) {
  // Given the same start with hunter 4 live (far away). Then never captured; the run
  // ends at ticks(duration) = ticks(1.0 / 0.05) = 20, not captured, 21 ticks evaluated.
  Scenario s = circle_scenario();
  s.duration_s = 1.0;
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(w, t, nullptr, nullptr);
  EXPECT_EQ(end, 20);
  const Outcome& o = t.outcome();
  EXPECT_FALSE(o.captured);
  EXPECT_FALSE(o.capture_tick.has_value());
  EXPECT_EQ(o.end_tick, 20);
  EXPECT_EQ(o.ticks(), 21);
}

TEST(OutcomeTracker, BrokenHoldRestarts) {
  // Given the condition true at ticks 0-4 (4 killed), false at tick 5 (4 revived, far
  // away), true again from tick 6 (4 killed again).
  // Then the first 5-tick hold does not count; k_c = 6, the run ends at 6 + 10 - 1 = 15.
  const Scenario s = circle_scenario();
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 0 || k == 6) w.apply_event(event(EventKind::kill, 4));
        if (k == 5) w.apply_event(event(EventKind::revive, 4));
      },
      nullptr);
  EXPECT_EQ(end, 15);
  EXPECT_TRUE(t.outcome().captured);
  EXPECT_EQ(t.outcome().capture_tick, 6);
  EXPECT_EQ(t.outcome().end_tick, 15);
}

TEST(OutcomeTracker, HoldZeroIsOneTick) {
  // Given hold 0: H = max(1, ticks(0)) = 1. Then the first tick of the condition is both
  // k_c and k_end: captured at tick 0.
  Scenario s = circle_scenario();
  s.capture.hold_s = 0.0;
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 0) w.apply_event(event(EventKind::kill, 4));
      },
      nullptr);
  EXPECT_EQ(end, 0);
  EXPECT_TRUE(t.outcome().captured);
  EXPECT_EQ(t.outcome().capture_tick, 0);
  EXPECT_EQ(t.outcome().ticks(), 1);
}

TEST(OutcomeTracker, NonWholeHoldRoundsUp) {
  // Given hold 0.12 s: ticks(2.4) = 3. Condition from tick 4 (4 killed at tick 4).
  // Then k_c = 4, k_end = 4 + 3 - 1 = 6.
  Scenario s = circle_scenario();
  s.capture.hold_s = 0.12;
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 4) w.apply_event(event(EventKind::kill, 4));
      },
      nullptr);
  EXPECT_EQ(end, 6);
  EXPECT_EQ(t.outcome().capture_tick, 4);
}

TEST(OutcomeTracker, HoldCompletingAtTheLastTickIsACapture) {
  // Given duration 0.45 s (ticks = ceil(9 - 1e-9) = 9) and the 10-tick hold from tick 0:
  // it completes at tick 9 = the last tick. Then captured at k_c = 0.
  Scenario s = circle_scenario();
  s.duration_s = 0.45;
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 0) w.apply_event(event(EventKind::kill, 4));
      },
      nullptr);
  EXPECT_EQ(end, 9);
  EXPECT_TRUE(t.outcome().captured);
  // With duration 0.4 s (8 ticks) the hold cannot complete: not captured, ends at 8.
  s.duration_s = 0.4;
  World w2(s);
  OutcomeTracker t2(s);
  const auto end2 = run(
      w2, t2,
      [](std::int64_t k, World& w) {
        if (k == 0) w.apply_event(event(EventKind::kill, 4));
      },
      nullptr);
  EXPECT_EQ(end2, 8);
  EXPECT_FALSE(t2.outcome().captured);
  EXPECT_EQ(t2.outcome().end_tick, 8);
}

// ---------------------------------------------------------------------------------
// Collisions, clearance, path length
// ---------------------------------------------------------------------------------

/// Hunter 1 starts at the origin facing +x; hunter 2 and 3 and the target are placed by
/// the caller. Nothing can capture (the hunters are far from the target).
Scenario line_scenario(const Vec2& h2, const Vec2& target, const Vec2& h3 = Vec2(10, 10)) {
  Scenario s;
  s.name = "collision-test";
  s.dt_s = 0.05;
  s.duration_s = 1.0;  // 20 ticks
  s.hunters = {{1, Pose{0, 0, 0}}, {2, Pose{h2.x(), h2.y(), 0}}, {3, Pose{h3.x(), h3.y(), 0}}};
  s.target.pose = Pose{target.x(), target.y(), 0};
  derive_arena(s);
  return s;
}

/// Hunter 1's drive: forward (0.7 m/s) at ticks 0-10, still at 11-13, backward at 14-15,
/// forward at 16-17, still after. Its x at tick k (after k steps) is 0.035 n with n the
/// net forward steps: x(10) = 0.35, x(11..14) = 0.385, x(15) = 0.35, x(16) = 0.315,
/// x(17) = 0.35, x(18..20) = 0.385.
struct Drive {
  WheelCommand fwd{0, 1, 0.7, 0.7, {0.7, 0}};
  WheelCommand back{0, 1, -0.7, -0.7, {-0.7, 0}};
  std::vector<const WheelCommand*> operator()(std::int64_t k, const World& w) const {
    std::vector<const WheelCommand*> c(w.vehicles().size(), nullptr);
    const int i = w.index_of(1);
    if (k <= 10 || k == 16 || k == 17) c[i] = &fwd;
    if (k == 14 || k == 15) c[i] = &back;
    return c;
  }
};

TEST(OutcomeTracker, HunterHunterCollisionCountedOncePerEntry) {
  // Given hunter 2 at x = 0.7275: contact (distance < 2 * 0.18 = 0.36) exactly when
  // x1 > 0.3675, i.e. at x1 = 0.385 (distance 0.3425), not at 0.35 (0.3775).
  // Then contact starts at tick 11 (event), stays through 14 (no new event), ends at 15,
  // re-enters at 18 (second event): 2 events, at ticks 11 and 18, pair (1, 2).
  const Scenario s = line_scenario(Vec2(0.7275, 0), Vec2(-10, -10));
  World w(s);
  OutcomeTracker t(s);
  const auto end = run(w, t, nullptr, Drive{});
  EXPECT_EQ(end, 20);
  const Outcome& o = t.outcome();
  EXPECT_EQ(o.collisions, 2);
  ASSERT_EQ(o.collision_events.size(), 2u);
  EXPECT_EQ(o.collision_events[0].tick, 11);
  EXPECT_EQ(o.collision_events[1].tick, 18);
  for (const auto& e : o.collision_events) {
    EXPECT_FALSE(e.obstacle);
    EXPECT_TRUE((e.hunter == 1 && e.other == 2) || (e.hunter == 2 && e.other == 1));
  }
  EXPECT_FALSE(o.min_clearance_m.has_value());  // no obstacles
}

TEST(OutcomeTracker, HunterTargetCollision) {
  // Given the target at x = 0.7275 instead (same radius 0.18). Then events at 11 and 18
  // with other = 0 (the target).
  const Scenario s = line_scenario(Vec2(10, -10), Vec2(0.7275, 0));
  World w(s);
  OutcomeTracker t(s);
  run(w, t, nullptr, Drive{});
  const Outcome& o = t.outcome();
  EXPECT_EQ(o.collisions, 2);
  ASSERT_EQ(o.collision_events.size(), 2u);
  EXPECT_EQ(o.collision_events[0].tick, 11);
  EXPECT_EQ(o.collision_events[0].hunter, 1);
  EXPECT_EQ(o.collision_events[0].other, kTargetId);
  EXPECT_FALSE(o.collision_events[0].obstacle);
  EXPECT_EQ(o.collision_events[1].tick, 18);
}

TEST(OutcomeTracker, HunterObstacleCollisionAndMinClearance) {
  // Given an obstacle (radius 0.5) centred at x = 1.0475: clearance = 1.0475 - x1 - 0.68,
  // negative (contact) exactly when x1 > 0.3675: at x1 = 0.385 (clearance -0.0175), not
  // at 0.35 (+0.0175). Then events at ticks 11 and 18 with obstacle index 0, and the
  // minimum clearance over ticks 0-20 is -0.0175 (to 1e-12).
  Scenario s = line_scenario(Vec2(10, -10), Vec2(-10, -10));
  ObstacleSpec o;
  o.center = Vec2(1.0475, 0);
  o.radius_m = 0.5;
  s.obstacles = {o};
  World w(s);
  OutcomeTracker t(s);
  run(w, t, nullptr, Drive{});
  const Outcome& out = t.outcome();
  EXPECT_EQ(out.collisions, 2);
  ASSERT_EQ(out.collision_events.size(), 2u);
  EXPECT_TRUE(out.collision_events[0].obstacle);
  EXPECT_EQ(out.collision_events[0].hunter, 1);
  EXPECT_EQ(out.collision_events[0].other, 0);
  EXPECT_EQ(out.collision_events[0].tick, 11);
  EXPECT_EQ(out.collision_events[1].tick, 18);
  ASSERT_TRUE(out.min_clearance_m.has_value());
  EXPECT_NEAR(*out.min_clearance_m, 1.0475 - 0.385 - 0.68, 1e-12);
}

TEST(OutcomeTracker, KilledHuntersBodyStillCounts) {
  // Given hunter 2 killed at tick 0 (its body stays at x = 0.7275). Then hunter 1 driving
  // into it still makes collision events (ticks 11 and 18).
  const Scenario s = line_scenario(Vec2(0.7275, 0), Vec2(-10, -10));
  World w(s);
  OutcomeTracker t(s);
  run(
      w, t,
      [](std::int64_t k, World& w) {
        if (k == 0) w.apply_event(event(EventKind::kill, 2));
      },
      Drive{});
  EXPECT_EQ(t.outcome().collisions, 2);
  ASSERT_EQ(t.outcome().collision_events.size(), 2u);
  EXPECT_EQ(t.outcome().collision_events[0].tick, 11);
}

TEST(OutcomeTracker, ContactAtTickZeroIsAnEvent) {
  // Given hunters 1 and 2 overlapping at the start (0.3 m apart < 0.36) and never moving.
  // Then one event at tick 0 (there is no tick before, so the pair "enters" contact
  // there) and no more while they stay in contact.
  const Scenario s = line_scenario(Vec2(0.3, 0), Vec2(-10, -10));
  World w(s);
  OutcomeTracker t(s);
  run(w, t, nullptr, nullptr);
  EXPECT_EQ(t.outcome().collisions, 1);
  ASSERT_EQ(t.outcome().collision_events.size(), 1u);
  EXPECT_EQ(t.outcome().collision_events[0].tick, 0);
}

TEST(OutcomeTracker, MinClearanceOverHuntersObstaclesAndTicks) {
  // Given static hunters at (3, 0), (0, 2.5), (-4, 0) and obstacles radius 0.5 at the
  // origin and radius 1 at (0, 6) moving at (0, -0.5) m/s. Clearances at tick 0:
  //   obstacle 0: 3 - 0.68 = 2.32, 2.5 - 0.68 = 1.82, 4 - 0.68 = 3.32;
  //   obstacle 1 (centre (0, 6)): hunter 2: 3.5 - 1.18 = 2.32.
  // At tick k obstacle 1 is at (0, 6 - 0.025 k); over ticks 0..20 it reaches (0, 5.5):
  //   hunter 2's clearance to it is 3.0 - 1.18 = 1.82 at tick 20 (equal to obstacle 0's).
  // Then min_clearance = 1.82 (to 1e-12).
  Scenario s = line_scenario(Vec2(0, 2.5), Vec2(-10, -10), Vec2(-4, 0));
  s.hunters[0].pose = Pose{3, 0, 0};
  ObstacleSpec a, b;
  a.center = Vec2(0, 0);
  a.radius_m = 0.5;
  b.center = Vec2(0, 6);
  b.radius_m = 1.0;
  b.velocity_mps = Vec2(0, -0.5);
  s.obstacles = {a, b};
  World w(s);
  OutcomeTracker t(s);
  run(w, t, nullptr, nullptr);
  ASSERT_TRUE(t.outcome().min_clearance_m.has_value());
  EXPECT_NEAR(*t.outcome().min_clearance_m, 1.82, 1e-12);
  // Letting the moving obstacle come 0.5 m closer (duration 2 s: centre (0, 5) at tick
  // 40): hunter 2's clearance 2.5 - 1.18 = 1.32 is then the minimum.
  s.duration_s = 2.0;
  World w2(s);
  OutcomeTracker t2(s);
  run(w2, t2, nullptr, nullptr);
  EXPECT_NEAR(*t2.outcome().min_clearance_m, 1.32, 1e-12);
  EXPECT_EQ(t2.outcome().collisions, 0);
}

TEST(OutcomeTracker, PathLength) {
  // Given the drive above (11 + 2 + 2 = 15 steps of 0.035 m) for hunter 1, hunter 3
  // turning in place (v_r = -v_l: its centre does not move), hunter 2 still.
  // Then path lengths over ticks 0-20: 1 -> 15 * 0.035 = 0.525, 2 -> 0, 3 -> 0.
  const Scenario s = line_scenario(Vec2(5, 0), Vec2(-10, -10));
  World w(s);
  OutcomeTracker t(s);
  const WheelCommand spin{0, 3, 0.5, -0.5, {0, 0}};
  Drive drive;
  run(w, t, nullptr, [&](std::int64_t k, const World& w) {
    auto c = drive(k, w);
    c[w.index_of(3)] = &spin;
    return c;
  });
  const auto& pl = t.outcome().path_length_m;
  ASSERT_EQ(pl.size(), 3u);
  EXPECT_NEAR(pl.at(1), 0.525, 1e-12);
  EXPECT_EQ(pl.at(2), 0.0);
  EXPECT_EQ(pl.at(3), 0.0);
}

TEST(OutcomeTracker, ControlEffortAndStageTime) {
  // Given two hunters' commands with u = (0.3, 0.4) (|u|^2 = 0.25) and (0, 0.1)
  // (|u|^2 = 0.01) for 3 ticks of stage search, then 2 ticks of hunt, dt 0.05.
  // Then effort = 5 * (0.25 + 0.01) * 0.05 = 0.065; stage time search = 3 * 0.05 = 0.15,
  // approach 0, hunt 2 * 0.05 = 0.1 (counted in ticks, then multiplied: k dt exactly).
  const Scenario s = circle_scenario();
  OutcomeTracker t(s);
  const std::vector<WheelCommand> cmds = {WheelCommand{0, 1, 0, 0, {0.3, 0.4}},
                                          WheelCommand{0, 2, 0, 0, {0.0, 0.1}}};
  for (int k = 0; k < 3; ++k) t.add_commands(cmds, 0);
  for (int k = 0; k < 2; ++k) t.add_commands(cmds, 2);
  const Outcome& o = t.outcome();
  EXPECT_NEAR(o.control_effort, 0.065, 1e-15);
  EXPECT_EQ(o.stage_time_s[0], 3 * 0.05);
  EXPECT_EQ(o.stage_time_s[1], 0.0);
  EXPECT_EQ(o.stage_time_s[2], 2 * 0.05);
  // Many ticks: 1200 ticks of approach is 1200 * 0.05 = 60 s exactly (not a sum of
  // 1200 roundings).
  OutcomeTracker u(s);
  for (int k = 0; k < 1200; ++k) u.add_commands({}, 1);
  EXPECT_EQ(u.outcome().stage_time_s[1], 1200 * 0.05);
}

TEST(OutcomeTracker, FinishRecordsTheLost) {
  const Scenario s = circle_scenario();
  const World w(s);
  OutcomeTracker t(s);
  t.finish(w, std::vector<int>{2, 4});
  EXPECT_EQ(t.outcome().lost, (std::vector<int>{2, 4}));
}

}  // namespace
}  // namespace corral::world
