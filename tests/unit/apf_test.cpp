// SPDX-License-Identifier: Apache-2.0
/// @file apf_test.cpp
/// The improved artificial potential field (docs/MODEL.md §4, paper Eq 3-7, 15):
/// attraction with the gravitational threshold, the variable safety distance, the
/// obstacle and vehicle repulsion, and the strategy that composes them (final clip,
/// vortex side and its memory, the classic ablation, the mode table).
///
/// Tolerances: hand values are checked to 1e-12 (a handful of operations on numbers of
/// order 1; the worst case is a subtraction of two f values of ~6 that loses one digit),
/// or, where the hand arithmetic is written to 4-6 significant digits, to that precision.
/// The finite-difference check of Eq 5's gradient uses a central difference with
/// h = 1e-6 m: truncation h^2 |U'''| / 6 is below 1e-8 of |U'| for d - d_min >= 0.01 m
/// (U ~ 1 / (d - d_min) there) and rounding eps |U| / h is below 1e-9 of |U'|; 1e-6
/// relative is a safe bound.
#include "corral/agents/apf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "corral/agents/strategy.h"
#include "corral/common/messages.h"
#include "corral/common/scenario.h"

namespace corral::agents {
namespace {

// Section 4 defaults.
constexpr double kPhi = 0.5, kDGoal = 1.4;
constexpr double kMu = 0.5, kC = 0.5, kDelta = 0.1, kKv = 0.5, kKeta = 0.3;
constexpr double kRu = 0.18, kRo = 0.5, kVmax = 0.7;
constexpr double kDmin = kRo + kRu;                    // 0.68 m
constexpr double kBase = kRo + kRu + kDelta;           // 0.78 m
constexpr double kZone = kBase + kKv * kVmax + kKeta;  // 0.78 + 0.35 + 0.3 = 1.43 m

/// f(d) written as in the spec, independently of the code under test.
double f_spec(double d, double d_min = kDmin, double mu = kMu, double c = kC) {
  const double den = 1.0 - std::exp(-(d - d_min) / c);
  return (mu / c) * std::exp(-d / c) / (den * den);
}

// ---------------------------------------------------------------------------------
// Eq 3: attraction
// ---------------------------------------------------------------------------------

TEST(Attraction, InsideThresholdIsLinear) {
  // Given xi = (1, 1), goal = (1.6, 1.8): d = |(0.6, 0.8)| = 1 <= 1.4.
  // Then goal term = phi (goal - xi) = 0.5 * (0.6, 0.8) = (0.3, 0.4).
  const Vec2 g = attraction(Vec2(1, 1), Vec2(1.6, 1.8), kPhi, kDGoal, true);
  EXPECT_NEAR(g.x(), 0.3, 1e-12);
  EXPECT_NEAR(g.y(), 0.4, 1e-12);
}

TEST(Attraction, AtThresholdBothBranchesAgree) {
  // Given d = d_G* = 1.4 exactly. Then phi * 1.4 = 0.7 along the goal: (0.7, 0).
  const Vec2 g = attraction(Vec2(0, 0), Vec2(1.4, 0), kPhi, kDGoal, true);
  EXPECT_NEAR(g.x(), 0.7, 1e-12);
  EXPECT_NEAR(g.y(), 0.0, 1e-12);
  // Just beyond: the norm stays 0.7 (continuous at d_G*).
  const Vec2 h = attraction(Vec2(0, 0), Vec2(1.4 + 1e-9, 0), kPhi, kDGoal, true);
  EXPECT_NEAR(h.norm(), 0.7, 1e-12);
}

TEST(Attraction, BeyondThresholdIsBoundedByPhiDGoal) {
  // Given xi = 0, goal = (3, 4): d = 5 > 1.4. Then phi d_G* (goal - xi) / d
  // = 0.5 * 1.4 / 5 * (3, 4) = 0.14 * (3, 4) = (0.42, 0.56); norm 0.7 = v_goal_max.
  const Vec2 g = attraction(Vec2(0, 0), Vec2(3, 4), kPhi, kDGoal, true);
  EXPECT_NEAR(g.x(), 0.42, 1e-12);
  EXPECT_NEAR(g.y(), 0.56, 1e-12);
  // Far away (d = 1000): still 0.7.
  EXPECT_NEAR(attraction(Vec2(0, 0), Vec2(0, -1000), kPhi, kDGoal, true).norm(), 0.7, 1e-12);
}

TEST(Attraction, ClassicHasNoThreshold) {
  // Given the classic APF (section 9: goal = phi (xi_G - xi), unbounded).
  // Then goal (3, 4) gives 0.5 * (3, 4) = (1.5, 2.0); inside the threshold it equals
  // the improved value.
  const Vec2 g = attraction(Vec2(0, 0), Vec2(3, 4), kPhi, kDGoal, false);
  EXPECT_NEAR(g.x(), 1.5, 1e-12);
  EXPECT_NEAR(g.y(), 2.0, 1e-12);
  const Vec2 a = attraction(Vec2(1, 1), Vec2(1.6, 1.8), kPhi, kDGoal, false);
  const Vec2 b = attraction(Vec2(1, 1), Vec2(1.6, 1.8), kPhi, kDGoal, true);
  EXPECT_EQ(a, b);
}

TEST(Attraction, AtTheGoalIsZeroNotNaN) {
  const Vec2 g = attraction(Vec2(2, 3), Vec2(2, 3), kPhi, kDGoal, true);
  EXPECT_EQ(g.x(), 0.0);
  EXPECT_EQ(g.y(), 0.0);
}

// ---------------------------------------------------------------------------------
// Eq 4: variable safety distance
// ---------------------------------------------------------------------------------

double rsafe(const Vec2& v_rel, const Vec2& to_obstacle, bool variable = true) {
  return safety_distance(kRo, kRu, kDelta, kKv, kKeta, kVmax, v_rel, to_obstacle, variable);
}

TEST(SafetyDistance, HeadOnClosing) {
  // Given v_rel = (0.4, 0) straight at the obstacle (eta = 0, Vrel = 0.4).
  // Then R_safe = 0.78 + 0.5 * 0.4 + 0.3 * cos 0 * min(1, 0.4 / 0.7)
  //             = 0.78 + 0.2 + 0.3 * 0.571429 = 1.151429.
  EXPECT_NEAR(rsafe(Vec2(0.4, 0), Vec2(1, 0)), 0.78 + 0.2 + 0.3 * 0.4 / 0.7, 1e-12);
  EXPECT_NEAR(rsafe(Vec2(0.4, 0), Vec2(1, 0)), 1.151429, 1e-6);
}

TEST(SafetyDistance, ObliqueSixtyDegrees) {
  // Given |v| = 0.4 at eta = 60 deg to the obstacle direction: closing speed
  // Vrel = 0.4 cos 60 = 0.2, cos eta = 0.5.
  // Then R_safe = 0.78 + 0.5 * 0.2 + 0.3 * 0.5 * min(1, 0.2 / 0.7)
  //             = 0.78 + 0.1 + 0.042857 = 0.922857.
  const double eta = kPi / 3.0;
  const Vec2 v(0.4 * std::cos(eta), 0.4 * std::sin(eta));
  EXPECT_NEAR(rsafe(v, Vec2(1, 0)), 0.78 + 0.1 + 0.15 * 0.2 / 0.7, 1e-12);
  EXPECT_NEAR(rsafe(v, Vec2(1, 0)), 0.922857, 1e-6);
}

TEST(SafetyDistance, RecedingAndPerpendicularGiveTheBase) {
  // Given the hunter moving away (eta = 180 deg) or across (eta = 90 deg, Vrel = 0).
  // Then R_safe = R_o + R_u + delta = 0.78 (Eq 4 "otherwise").
  EXPECT_NEAR(rsafe(Vec2(-0.4, 0), Vec2(1, 0)), kBase, 1e-15);
  EXPECT_NEAR(rsafe(Vec2(0, 0.4), Vec2(1, 0)), kBase, 1e-15);
  EXPECT_NEAR(rsafe(Vec2(-0.3, 0.3), Vec2(1, 0)), kBase, 1e-15);  // eta = 135 deg
  // Not moving relative to the obstacle: the base, no 0/0.
  EXPECT_NEAR(rsafe(Vec2(0, 0), Vec2(1, 0)), kBase, 1e-15);
}

TEST(SafetyDistance, ContinuousAsClosingSpeedGoesToZero) {
  // Given Vrel = 1e-12 head-on. Then R_safe = 0.78 + 5e-13 + 0.3 * 1e-12 / 0.7 -> the
  // base to 1e-12 (the min(1, Vrel / v_max) factor removes the jump of k_eta cos eta).
  EXPECT_NEAR(rsafe(Vec2(1e-12, 0), Vec2(1, 0)), kBase, 1e-12);
  // And just inside 90 deg with a finite speed: Vrel = 0.4 cos(89.9999 deg) ~ 7e-7.
  const double eta = kPi / 2.0 - 1e-8;
  EXPECT_NEAR(rsafe(Vec2(0.4 * std::cos(eta), 0.4 * std::sin(eta)), Vec2(1, 0)), kBase, 1e-8);
}

TEST(SafetyDistance, ClosingFasterThanVmaxSaturatesTheFactor) {
  // Given Vrel = 1.4 = 2 v_max head-on. Then min(1, 2) = 1:
  // R_safe = 0.78 + 0.5 * 1.4 + 0.3 * 1 * 1 = 1.78.
  EXPECT_NEAR(rsafe(Vec2(1.4, 0), Vec2(1, 0)), 1.78, 1e-12);
  // Vrel = 2.1: 0.78 + 1.05 + 0.3 = 2.13 (the factor stays 1).
  EXPECT_NEAR(rsafe(Vec2(2.1, 0), Vec2(1, 0)), 2.13, 1e-12);
  // Vrel = v_max exactly: 0.78 + 0.35 + 0.3 = 1.43 = the zone of influence.
  EXPECT_NEAR(rsafe(Vec2(0.7, 0), Vec2(1, 0)), kZone, 1e-12);
}

TEST(SafetyDistance, MovingObstacleUsesRelativeVelocity) {
  // Given a still hunter and an obstacle coming at it at 0.4 m/s (hunter at the left,
  // obstacle moving -x): v_rel = v_hunter - v_obstacle = (0, 0) - (-0.4, 0) = (0.4, 0).
  // Then R_safe is the head-on value 1.151429; moving together gives the base.
  const Vec2 v_h(0, 0), v_o(-0.4, 0);
  EXPECT_NEAR(rsafe(v_h - v_o, Vec2(1, 0)), 0.78 + 0.2 + 0.3 * 0.4 / 0.7, 1e-12);
  EXPECT_NEAR(rsafe(Vec2(0.4, 0) - Vec2(0.4, 0), Vec2(1, 0)), kBase, 1e-15);
}

TEST(SafetyDistance, ClassicIsFixed) {
  // Given variable = false (classic APF, section 9). Then always the base 0.78.
  EXPECT_NEAR(rsafe(Vec2(0.4, 0), Vec2(1, 0), false), kBase, 1e-15);
  EXPECT_NEAR(rsafe(Vec2(1.4, 0), Vec2(1, 0), false), kBase, 1e-15);
}

// ---------------------------------------------------------------------------------
// Eq 5: repulsion gradient and the shifted, capped obstacle force
// ---------------------------------------------------------------------------------

TEST(RepulsionGradient, IsTheDerivativeOfEq5Potential) {
  // Given U(d) = mu / (e^{d/c} - e^{d_min/c}) (Eq 5). Then f(d) = -dU/dd, checked by a
  // central difference with h = 1e-6 to 1e-6 relative (file comment).
  const auto U = [](double d) { return kMu / (std::exp(d / kC) - std::exp(kDmin / kC)); };
  const double h = 1e-6;
  for (double d : {0.69, 0.7, 0.75, 0.78, 1.0, 1.43, 2.0, 3.0, 5.0}) {
    const double fd = -(U(d + h) - U(d - h)) / (2.0 * h);
    const double f = repulsion_gradient(d, kDmin, kMu, kC);
    EXPECT_NEAR(f, fd, 1e-6 * fd) << "d = " << d;
    // And the exact derivative (mu / c) e^{d/c} / (e^{d/c} - e^{d_min/c})^2, to 1e-12
    // relative (no cancellation for d - d_min >= 0.01).
    const double den = std::exp(d / kC) - std::exp(kDmin / kC);
    const double exact = (kMu / kC) * std::exp(d / kC) / (den * den);
    EXPECT_NEAR(f, exact, 1e-12 * exact) << "d = " << d;
  }
}

TEST(RepulsionGradient, HandValue) {
  // d = 0.78: e^{-1.56} = 0.210136, 1 - e^{-0.2} = 0.181269, squared 0.0328584;
  // f = (0.5 / 0.5) * 0.210136 / 0.0328584 = 6.39521 (to 1e-4: 6 digits of hand work).
  EXPECT_NEAR(repulsion_gradient(0.78, kDmin, kMu, kC), 6.39521, 1e-4);
  EXPECT_NEAR(repulsion_gradient(0.78, kDmin, kMu, kC), f_spec(0.78), 1e-12);
}

TEST(RepulsionGradient, NoOverflowOrNaNAtTheExtremes) {
  // Given d far away (d / c = 2000 and 2e6: e^{d/c} overflows in the naive form, giving
  // inf / inf = NaN). Then f is finite and >= 0 (it underflows to 0).
  for (double d : {1000.0, 1e6, 1e300}) {
    const double f = repulsion_gradient(d, kDmin, kMu, kC);
    EXPECT_TRUE(std::isfinite(f)) << d;
    EXPECT_GE(f, 0.0) << d;
  }
  // Small c: d / c = 20 / 0.01 = 2000.
  EXPECT_TRUE(std::isfinite(repulsion_gradient(20.0, kDmin, kMu, 0.01)));
  // Given d one ulp above d_min (d - d_min = 1.1e-16): f ~ e^{-1.36} / (2.2e-16)^2 ~ 5e30:
  // large, positive, not NaN.
  const double d1 = std::nextafter(kDmin, 1.0);
  const double f1 = repulsion_gradient(d1, kDmin, kMu, kC);
  EXPECT_FALSE(std::isnan(f1));
  EXPECT_GT(f1, 1e20);
}

TEST(ObstacleRepulsion, ContactIsFmax) {
  // d <= d_min (bodies touch or overlap): F_max = 10.
  EXPECT_EQ(obstacle_repulsion(kDmin, kDmin, kBase, kMu, kC), kForceMax);
  EXPECT_EQ(obstacle_repulsion(0.5, kDmin, kBase, kMu, kC), kForceMax);
  EXPECT_EQ(obstacle_repulsion(0.0, kDmin, kBase, kMu, kC), kForceMax);
  EXPECT_EQ(kForceMax, 10.0);
}

TEST(ObstacleRepulsion, ZeroAtAndBeyondRsafe) {
  for (double R : {kBase, 1.1514, kZone}) {
    EXPECT_EQ(obstacle_repulsion(R, kDmin, R, kMu, kC), 0.0) << R;
    EXPECT_EQ(obstacle_repulsion(R + 0.01, kDmin, R, kMu, kC), 0.0) << R;
    EXPECT_EQ(obstacle_repulsion(100.0, kDmin, R, kMu, kC), 0.0) << R;
    EXPECT_EQ(obstacle_repulsion(1e300, kDmin, R, kMu, kC), 0.0) << R;
  }
}

TEST(ObstacleRepulsion, ContinuousAtRsafe) {
  // Given d = R_safe - h. Then |F| = f(d) - f(R_safe) ~ |f'(R_safe)| h: at R_safe = 0.78,
  // |f'| = f (1/c + 2 e^{-x/c} / (c (1 - e^{-x/c}))) with x = 0.1:
  // 6.395 * (2 + 2 * 0.818731 / (0.5 * 0.181269)) = 6.395 * 20.07 = 128.3, so for
  // h = 1e-9, |F| ~ 1.3e-7; the bound 200 h allows for the curvature.
  for (double h : {1e-6, 1e-9}) {
    const double F = obstacle_repulsion(kBase - h, kDmin, kBase, kMu, kC);
    EXPECT_GT(F, 0.0);
    EXPECT_LT(F, 200.0 * h);
  }
}

TEST(ObstacleRepulsion, HandValueBelowTheCap) {
  // Given d = 0.78, R_safe = 1.0. f(0.78) = 6.39521; f(1.0) = e^{-2} / (1 - e^{-0.64})^2
  // = 0.135335 / 0.472708^2 = 0.135335 / 0.223453 = 0.605655.
  // Then |F| = 6.39521 - 0.605655 = 5.78956 (below F_max, so not capped).
  const double F = obstacle_repulsion(0.78, kDmin, 1.0, kMu, kC);
  EXPECT_NEAR(F, 5.78956, 1e-4);
  EXPECT_NEAR(F, f_spec(0.78) - f_spec(1.0), 1e-12);
}

TEST(ObstacleRepulsion, CappedAtFmax) {
  // Given d = 0.70 (2 cm from contact): f = e^{-1.4} / (1 - e^{-0.04})^2
  // = 0.246597 / 0.0392106^2 = 160.4 > 10. Then |F| = F_max = 10.
  EXPECT_EQ(obstacle_repulsion(0.70, kDmin, kZone, kMu, kC), kForceMax);
  // Very close to contact: one ulp above d_min, still exactly F_max, finite.
  EXPECT_EQ(obstacle_repulsion(std::nextafter(kDmin, 1.0), kDmin, kBase, kMu, kC), kForceMax);
  EXPECT_EQ(obstacle_repulsion(kDmin + 1e-300, kDmin, kBase, kMu, kC), kForceMax);
  // Monotone between contact and R_safe.
  double prev = kForceMax;
  for (double d = kDmin + 1e-3; d < kZone; d += 1e-3) {
    const double F = obstacle_repulsion(d, kDmin, kZone, kMu, kC);
    EXPECT_TRUE(std::isfinite(F));
    EXPECT_LE(F, prev + 1e-12) << d;
    prev = F;
  }
}

// ---------------------------------------------------------------------------------
// Eq 7: vehicle repulsion
// ---------------------------------------------------------------------------------

TEST(VehicleRepulsion, HandValues) {
  // k = 0.05, g_safe = 0.2.
  // g = 0.15: (1/0.15 - 5)^2 / 0.15^2 = (5/3)^2 / (9/400) = (25/9) (400/9) = 10000/81;
  //           times 0.05: 500/81 = 6.172840.
  EXPECT_NEAR(vehicle_repulsion(0.15, 0.2, 0.05), 500.0 / 81.0, 1e-12);
  // g = 0.18: (50/9 - 5)^2 / 0.0324 = (25/81) (2500/81) = 62500/6561; times 0.05:
  //           3125/6561 = 0.476299.
  EXPECT_NEAR(vehicle_repulsion(0.18, 0.2, 0.05), 3125.0 / 6561.0, 1e-12);
  // g = 0.1: (10 - 5)^2 / 0.01 * 0.05 = 125 -> capped at F_max.
  EXPECT_EQ(vehicle_repulsion(0.1, 0.2, 0.05), kForceMax);
}

TEST(VehicleRepulsion, ContactAndBeyondGsafe) {
  EXPECT_EQ(vehicle_repulsion(0.0, 0.2, 0.05), kForceMax);    // touching
  EXPECT_EQ(vehicle_repulsion(-0.05, 0.2, 0.05), kForceMax);  // overlapping
  EXPECT_EQ(vehicle_repulsion(0.2, 0.2, 0.05), 0.0);          // at g_safe
  EXPECT_EQ(vehicle_repulsion(0.3, 0.2, 0.05), 0.0);          // beyond
  // Just inside g_safe: g = 0.199999: (1/g - 5) = 2.5e-5, squared 6.25e-10, / 0.04,
  // * 0.05 = 7.8e-10: continuous with 0 (bound 1e-8).
  EXPECT_LT(vehicle_repulsion(0.199999, 0.2, 0.05), 1e-8);
  EXPECT_GT(vehicle_repulsion(0.199999, 0.2, 0.05), 0.0);
}

// ---------------------------------------------------------------------------------
// The strategy
// ---------------------------------------------------------------------------------

Scenario scenario(StrategyKind k) {
  Scenario s;
  s.name = "apf-test";
  s.strategy = k;
  s.hunters = {{1, Pose{-5, 0, 0}}, {2, Pose{5, 0, 0}}, {3, Pose{0, 5, 0}}};
  s.target.pose = Pose{0, -5, 0};
  s.obstacles = {ObstacleSpec{}};  // centre (0, 0), radius 0.5, detection 2.5
  derive_arena(s);
  return s;
}

/// An observation of a hunter at `p` (heading 0) with velocity `v`, sensing the obstacle
/// at the origin (radius 0.5) moving with `v_obs` when `with_obstacle`.
Observation observation(const Vec2& p, const Vec2& v = Vec2(0, 0), bool with_obstacle = true,
                        const Vec2& v_obs = Vec2(0, 0)) {
  Observation o;
  o.tick = 10;
  o.id = 1;
  o.set_pose(Pose{p.x(), p.y(), 0.0});
  o.velocity_mps = v;
  if (with_obstacle) o.obstacles.push_back(SensedObstacle{0, Vec2(0, 0), kRo, v_obs});
  return o;
}

StrategyInput input(const Observation& obs, int id, Mode mode, const Vec2& goal_point) {
  StrategyInput in;
  in.obs = &obs;
  in.id = id;
  in.mode = mode;
  in.xi = obs.pose.position() + Vec2(0.05, 0);  // heading 0: b = 0.05 ahead along +x
  in.goal_point = goal_point;
  return in;
}

TEST(Strategy, MakesTheRequestedKinds) {
  EXPECT_EQ(make_strategy(scenario(StrategyKind::improved_apf))->kind(),
            StrategyKind::improved_apf);
  EXPECT_EQ(make_strategy(scenario(StrategyKind::classic_apf))->kind(), StrategyKind::classic_apf);
}

TEST(Strategy, ApproachWithoutObstaclesIsTheClippedAttraction) {
  // Given no obstacles and the estimate at (3, 4) + xi. Then u = attraction = 0.7 along
  // (0.6, 0.8): (0.42, 0.56), no repulsion.
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  const Observation obs = observation(Vec2(-5, -5), Vec2(0, 0), false);
  VortexMemory mem;
  const StrategyInput in = input(obs, 1, Mode::approach, Vec2(-5 + 0.05 + 3, -5 + 4));
  const Vec2 u = st->command(in, mem);
  EXPECT_NEAR(u.x(), 0.42, 1e-12);
  EXPECT_NEAR(u.y(), 0.56, 1e-12);
}

TEST(Strategy, FinalClipToVmax) {
  // Given a goal term of 0.7 along +y and a vehicle 0.01 m gap away on the +x side
  // (F_max = 10 along -x: g = 0.37 - 0.36 = 0.01, k (100 - 5)^2 / 1e-4 >> 10).
  // Then u = clip((-10, 0.7), 0.7) = 0.7 (-10, 0.7) / |(-10, 0.7)|, norm exactly v_max.
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  Observation obs = observation(Vec2(-5, -5), Vec2(0, 0), false);
  obs.vehicles.push_back(SensedVehicle{2, Pose{-5 + 0.37, -5, 0}, kRu});
  VortexMemory mem;
  const StrategyInput in = input(obs, 1, Mode::approach, Vec2(-5 + 0.05, -5 + 10));
  const Vec2 u = st->command(in, mem);
  const Vec2 raw(-10.0, 0.7);
  EXPECT_NEAR(u.norm(), 0.7, 1e-12);
  EXPECT_NEAR(u.x(), 0.7 * raw.x() / raw.norm(), 1e-12);
  EXPECT_NEAR(u.y(), 0.7 * raw.y() / raw.norm(), 1e-12);
}

TEST(Strategy, FinalClipUsesTheVehiclesWheelLimit) {
  // Given max_wheel_speed = 0.5 (v_max = v_wheel_max, section 1) and a huge pull.
  // Then |u| = 0.5.
  Scenario s = scenario(StrategyKind::classic_apf);
  s.vehicle.max_wheel_speed_mps = 0.5;
  const auto st = make_strategy(s);
  const Observation obs = observation(Vec2(-5, -5), Vec2(0, 0), false);
  VortexMemory mem;
  const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(50, 50)), mem);
  EXPECT_NEAR(u.norm(), 0.5, 1e-12);
}

TEST(Strategy, VehicleRepulsionHandValue) {
  // Given the hunter at its goal (goal term 0) and another vehicle 0.54 m away on +x
  // (gap 0.54 - 0.18 - 0.18 = 0.18). Then u = 3125/6561 = 0.476299 along -x.
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  Observation obs = observation(Vec2(-5, -5), Vec2(0, 0), false);
  obs.vehicles.push_back(SensedVehicle{0, Pose{-5 + 0.54, -5, 0}, kRu});
  VortexMemory mem;
  const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(-5 + 0.05, -5)), mem);
  // 1e-12: g = 0.54 - 0.36 carries ~1e-15 of rounding and |dF/dg| = 2 k a (1/g + a) / g^3
  // = 2 * 0.05 * 0.5556 * 6.111 / 0.005832 = 58 there, so F is off by < 1e-13.
  EXPECT_NEAR(u.x(), -3125.0 / 6561.0, 1e-12);
  EXPECT_NEAR(u.y(), 0.0, 1e-12);
}

TEST(Strategy, HuntIsEq15ClippedToVmax) {
  // Given hunt mode, consensus bracket (0.5, -0.25), v_T = (0.1, 0.05), no obstacles.
  // Then goal = -kappa (w_p / w_c) bracket + v_T = -4 * 0.2 * (0.5, -0.25) + (0.1, 0.05)
  //           = (-0.4, 0.2) + (0.1, 0.05) = (-0.3, 0.25).
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  const Observation obs = observation(Vec2(-5, -5), Vec2(0, 0), false);
  VortexMemory mem;
  StrategyInput in = input(obs, 1, Mode::hunt, Vec2(0, 0));
  in.consensus = Vec2(0.5, -0.25);
  in.target_velocity = Vec2(0.1, 0.05);
  Vec2 u = st->command(in, mem);
  EXPECT_NEAR(u.x(), -0.3, 1e-12);
  EXPECT_NEAR(u.y(), 0.25, 1e-12);
  // A large bracket (5, 0): goal = (-4, 0) + v_T -> clipped to v_max = 0.7 (the hunt
  // goal's v_goal_max is v_max).
  in.consensus = Vec2(5, 0);
  u = st->command(in, mem);
  EXPECT_NEAR(u.norm(), 0.7, 1e-12);
  const Vec2 g(-3.9, 0.05);
  EXPECT_NEAR(u.x(), 0.7 * g.x() / g.norm(), 1e-12);
}

TEST(Strategy, VortexSideFollowsTheGoalsTurn) {
  // Given the hunter at (-0.75, 0) (d = 0.75 < R_safe = 0.78, standing still), the
  // obstacle at the origin, so n = (-1, 0), and the estimate up-right at (3, 1).
  // goal term = 0.7 (3.7, 1) / |(3.7, 1)| (xi = (-0.7, 0)); cross(n, goal) =
  // -1 * goal_y < 0 -> clockwise (-1): tangent = -mag (-n_y, n_x) = -mag (0, -1) = (0, mag),
  // i.e. around the obstacle on the goal's (upper) side.
  // Then u = clip(goal + mag n + (0, mag), 0.7) with mag = f(0.75) - f(0.78).
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  const Observation obs = observation(Vec2(-0.75, 0));
  VortexMemory mem;
  const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(3, 1)), mem);
  ASSERT_GE(mem.side.size(), 1u);
  EXPECT_EQ(mem.side[0], -1);
  const double mag = std::min(kForceMax, f_spec(0.75) - f_spec(0.78));
  const Vec2 e(3.7, 1.0);
  const Vec2 goal = 0.7 * e / e.norm();
  const Vec2 expect = clip_norm(goal + mag * Vec2(-1, 0) + mag * Vec2(0, 1), 0.7);
  EXPECT_NEAR(u.x(), expect.x(), 1e-12);
  EXPECT_NEAR(u.y(), expect.y(), 1e-12);
  // The mirror image: estimate down-right -> counter-clockwise (+1), tangent (0, -mag).
  VortexMemory mem2;
  const Vec2 w = st->command(input(obs, 1, Mode::approach, Vec2(3, -1)), mem2);
  EXPECT_EQ(mem2.side[0], 1);
  const Vec2 expect2 =
      clip_norm(Vec2(goal.x(), -goal.y()) + mag * Vec2(-1, 0) + mag * Vec2(0, -1), 0.7);
  EXPECT_NEAR(w.x(), expect2.x(), 1e-12);
  EXPECT_NEAR(w.y(), expect2.y(), 1e-12);
}

TEST(Strategy, VortexTieGoesCounterClockwiseForOddIds) {
  // Given the estimate straight behind the obstacle ((3, 0): goal along +x = -n, so
  // cross(n, goal) = 0 exactly). Then odd id 1 -> counter-clockwise (+1), tangent
  // (-n_y, n_x) mag = (0, -mag); even id 2 -> clockwise (-1), tangent (0, +mag).
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  const Observation obs = observation(Vec2(-0.75, 0));
  const double mag = f_spec(0.75) - f_spec(0.78);
  VortexMemory odd, even;
  const Vec2 u1 = st->command(input(obs, 1, Mode::approach, Vec2(3, 0)), odd);
  const Vec2 u2 = st->command(input(obs, 2, Mode::approach, Vec2(3, 0)), even);
  EXPECT_EQ(odd.side[0], 1);
  EXPECT_EQ(even.side[0], -1);
  const Vec2 e1 = clip_norm(Vec2(0.7, 0) + mag * Vec2(-1, 0) + mag * Vec2(0, -1), 0.7);
  const Vec2 e2 = clip_norm(Vec2(0.7, 0) + mag * Vec2(-1, 0) + mag * Vec2(0, 1), 0.7);
  EXPECT_NEAR(u1.x(), e1.x(), 1e-12);
  EXPECT_NEAR(u1.y(), e1.y(), 1e-12);
  EXPECT_NEAR(u2.x(), e2.x(), 1e-12);
  EXPECT_NEAR(u2.y(), e2.y(), 1e-12);
  // Id 3 is odd too.
  VortexMemory three;
  st->command(input(obs, 3, Mode::approach, Vec2(3, 0)), three);
  EXPECT_EQ(three.side[0], 1);
}

TEST(Strategy, VortexSideIsKeptUntilLeavingTheZone) {
  // Zone of influence = 0.78 + 0.5 * 0.7 + 0.3 = 1.43 m.
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  VortexMemory mem;
  // Given the hunter enters the zone at d = 1.2 with the goal up-right: side -1 is chosen
  // on entry although no force acts yet (d > R_safe = 0.78).
  {
    const Observation obs = observation(Vec2(-1.2, 0));
    const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(3, 1)), mem);
    EXPECT_EQ(mem.side[0], -1);
    const Vec2 e = Vec2(3, 1) - Vec2(-1.15, 0);
    EXPECT_NEAR(u.x(), 0.7 * e.x() / e.norm(), 1e-12);  // no repulsion yet
    EXPECT_NEAR(u.y(), 0.7 * e.y() / e.norm(), 1e-12);
  }
  // When it closes to d = 0.75 and the goal has moved down-right (a fresh choice would
  // be +1). Then the side stays -1: tangent (0, +mag).
  {
    const Observation obs = observation(Vec2(-0.75, 0));
    const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(3, -1)), mem);
    EXPECT_EQ(mem.side[0], -1);
    const double mag = f_spec(0.75) - f_spec(0.78);
    const Vec2 e(3.7, -1.0);
    const Vec2 expect = clip_norm(0.7 * e / e.norm() + mag * Vec2(-1, 0) + mag * Vec2(0, 1), 0.7);
    EXPECT_NEAR(u.x(), expect.x(), 1e-12);
    EXPECT_NEAR(u.y(), expect.y(), 1e-12);
  }
  // Still inside the zone at d = 1.42 with the goal below: kept.
  {
    const Observation obs = observation(Vec2(-1.42, 0));
    st->command(input(obs, 1, Mode::approach, Vec2(3, -1)), mem);
    EXPECT_EQ(mem.side[0], -1);
  }
  // When it leaves the zone (d = 1.5 >= 1.43, obstacle still sensed). Then the side is
  // cleared...
  {
    const Observation obs = observation(Vec2(-1.5, 0));
    st->command(input(obs, 1, Mode::approach, Vec2(3, -1)), mem);
    EXPECT_EQ(mem.side[0], 0);
  }
  // ... and re-entering with the goal below picks +1 afresh.
  {
    const Observation obs = observation(Vec2(-0.75, 0));
    st->command(input(obs, 1, Mode::approach, Vec2(3, -1)), mem);
    EXPECT_EQ(mem.side[0], 1);
  }
}

TEST(Strategy, ClassicHasNoVortexAndAFixedSafetyDistance) {
  const auto improved = make_strategy(scenario(StrategyKind::improved_apf));
  const auto classic = make_strategy(scenario(StrategyKind::classic_apf));
  // Given the hunter at d = 0.75 (inside the base 0.78), standing still, goal up-right.
  // Then classic u = clip(phi (goal - xi) + mag n, 0.7), no tangential term and no side
  // chosen. phi (goal - xi) = 0.5 (3.7, 1) = (1.85, 0.5) (unbounded before the final clip).
  {
    const Observation obs = observation(Vec2(-0.75, 0));
    VortexMemory mem;
    const Vec2 u = classic->command(input(obs, 1, Mode::approach, Vec2(3, 1)), mem);
    for (signed char s : mem.side) EXPECT_EQ(s, 0);
    const double mag = f_spec(0.75) - f_spec(0.78);
    const Vec2 expect = clip_norm(Vec2(1.85, 0.5) + mag * Vec2(-1, 0), 0.7);
    EXPECT_NEAR(u.x(), expect.x(), 1e-12);
    EXPECT_NEAR(u.y(), expect.y(), 1e-12);
  }
  // Given the hunter at d = 0.85 closing head-on at 0.5 m/s, goal term (0, 0.1).
  // Improved: R_safe = 0.78 + 0.25 + 0.3 * 0.5 / 0.7 = 1.244286 > 0.85 -> repulsion.
  // Classic: R_safe = 0.78 < 0.85 -> none: u = (0, 0.1) exactly.
  {
    const Observation obs = observation(Vec2(-0.85, 0), Vec2(0.5, 0));
    const Vec2 goal_pt = Vec2(-0.8, 0.2);  // xi + (0, 0.2): phi * 0.2 = 0.1 along +y
    VortexMemory mc, mi;
    const Vec2 uc = classic->command(input(obs, 1, Mode::approach, goal_pt), mc);
    EXPECT_NEAR(uc.x(), 0.0, 1e-12);
    EXPECT_NEAR(uc.y(), 0.1, 1e-12);
    const Vec2 ui = improved->command(input(obs, 1, Mode::approach, goal_pt), mi);
    const double R = 0.78 + 0.25 + 0.3 * 0.5 / 0.7;
    const double mag = f_spec(0.85) - f_spec(R);
    // cross(n, goal) = cross((-1, 0), (0, 0.1)) = -0.1 -> -1: tangent (0, mag).
    EXPECT_EQ(mi.side[0], -1);
    const Vec2 expect = clip_norm(Vec2(0, 0.1) + mag * Vec2(-1, 0) + mag * Vec2(0, 1), 0.7);
    EXPECT_NEAR(ui.x(), expect.x(), 1e-12);
    EXPECT_NEAR(ui.y(), expect.y(), 1e-12);
  }
}

TEST(Strategy, ImprovedWithVortexOffHasNoTangent) {
  // Given controller.vortex = false. Then improved keeps the threshold and the variable
  // safety distance but adds no tangent: u = clip(0.7 e/|e| + mag n, 0.7).
  Scenario s = scenario(StrategyKind::improved_apf);
  s.controller.vortex = false;
  const auto st = make_strategy(s);
  const Observation obs = observation(Vec2(-0.75, 0));
  VortexMemory mem;
  const Vec2 u = st->command(input(obs, 1, Mode::approach, Vec2(3, 1)), mem);
  const double mag = f_spec(0.75) - f_spec(0.78);
  const Vec2 e(3.7, 1.0);
  const Vec2 expect = clip_norm(0.7 * e / e.norm() + mag * Vec2(-1, 0), 0.7);
  EXPECT_NEAR(u.x(), expect.x(), 1e-12);
  EXPECT_NEAR(u.y(), expect.y(), 1e-12);
}

TEST(Strategy, MovingObstacleUsesTheRelativeVelocity) {
  // Given a still hunter at d = 0.85 and the obstacle coming at it at 0.5 m/s, versus the
  // hunter moving at 0.5 m/s into a still obstacle. Then both see v_rel = (0.5, 0) and
  // the same R_safe = 1.244286: identical commands. Moving together: v_rel = 0, base
  // R_safe 0.78 < 0.85: no repulsion.
  const auto st = make_strategy(scenario(StrategyKind::improved_apf));
  const Vec2 goal_pt(-0.8, 0.2);
  VortexMemory m1, m2, m3;
  const Vec2 a = st->command(input(observation(Vec2(-0.85, 0), Vec2(0, 0), true, Vec2(-0.5, 0)), 1,
                                   Mode::approach, goal_pt),
                             m1);
  const Vec2 b = st->command(input(observation(Vec2(-0.85, 0), Vec2(0.5, 0), true, Vec2(0, 0)), 1,
                                   Mode::approach, goal_pt),
                             m2);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - Vec2(0, 0.1)).norm(), 0.01);  // a repulsion acts
  const Vec2 c = st->command(input(observation(Vec2(-0.85, 0), Vec2(0.5, 0), true, Vec2(0.5, 0)), 1,
                                   Mode::approach, goal_pt),
                             m3);
  EXPECT_NEAR(c.x(), 0.0, 1e-12);
  EXPECT_NEAR(c.y(), 0.1, 1e-12);
}

TEST(ModeFor, TheNineCellsOfSectionFour) {
  // | stage    | no estimate | estimate, no slot | estimate and slot |
  // | search   | search      | approach          | approach          |
  // | approach | search      | approach          | approach          |
  // | hunt     | search      | approach          | hunt              |
  const Mode expect[3][3] = {{Mode::search, Mode::approach, Mode::approach},
                             {Mode::search, Mode::approach, Mode::approach},
                             {Mode::search, Mode::approach, Mode::hunt}};
  for (int stage = 0; stage < 3; ++stage) {
    EXPECT_EQ(mode_for(stage, false, false), expect[stage][0]) << stage;
    EXPECT_EQ(mode_for(stage, true, false), expect[stage][1]) << stage;
    EXPECT_EQ(mode_for(stage, true, true), expect[stage][2]) << stage;
    // A slot without an estimate is still "no estimate".
    EXPECT_EQ(mode_for(stage, false, true), Mode::search) << stage;
  }
}

}  // namespace
}  // namespace corral::agents
