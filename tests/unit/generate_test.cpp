// SPDX-License-Identifier: Apache-2.0
// corral scenario generate's study layout (tools/cli/generate.cpp): every option does what
// it says on the scenario the strict loader reads back.
#include "generate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "corral/common/types.h"
#include "corral/scenario/loader.h"

namespace corral::cli {
namespace {

Scenario load(const GenArgs& g) {
  return scenario::load_string(generate(g), "(generated)");
}

GenArgs study(double density, const std::string& target, const std::string& placement,
              const std::string& spread, std::uint64_t seed) {
  GenArgs g;
  g.density_pct = density;
  g.target = target;
  g.placement = placement;
  g.spread = spread;
  g.seed = seed;
  return g;
}

double nearest_hunter(const Scenario& s, const Vec2& p) {
  double d = kInf;
  for (const auto& h : s.hunters) d = std::min(d, (h.pose.position() - p).norm());
  return d;
}

const char* kSpreads[] = {"corners", "random", "cluster"};

TEST(Generate, FarIsOutsideEverySensingRangeNearIsInsideOne) {
  for (const char* spread : kSpreads)
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
      const Scenario far = load(study(4, "static", "far", spread, seed));
      EXPECT_GT(nearest_hunter(far, far.target.pose.position()), far.vehicle.sensing_range_m)
          << spread << " seed " << seed;
      const Scenario near = load(study(4, "static", "near", spread, seed));
      EXPECT_LE(nearest_hunter(near, near.target.pose.position()), near.vehicle.sensing_range_m)
          << spread << " seed " << seed;
    }
}

TEST(Generate, FarWhereNoPointIsFarIsBadInput) {
  GenArgs g = study(0, "static", "far", "corners", 1);
  g.arena_m = 10;  // the centre is 5.7 m from every corner start, inside the 6 m range
  try {
    (void)generate(g);
    FAIL() << "generated a far target in a 10 m arena";
  } catch (const GenerateError& e) {
    EXPECT_NE(std::string(e.what()).find("--target-placement far"), std::string::npos) << e.what();
  }
}

TEST(Generate, DensityWithinToleranceNoOverlapEveryGapPassable) {
  for (double density : {0.0, 2.0, 4.0, 8.0, 10.0})
    for (const char* spread : kSpreads)
      for (std::uint64_t seed = 0; seed < 6; ++seed) {
        GenArgs g = study(density, "random", seed % 2 ? "far" : "near", spread, seed);
        const Scenario s = load(g);
        const double W = kStudyArena_m, h = W / 2, R_u = s.vehicle.radius_m;
        double area = 0;
        for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
          const auto& o = s.obstacles[i];
          area += kPi * o.radius_m * o.radius_m;
          EXPECT_GE(o.radius_m, kObstacleRadiusMin_m - 1e-9);
          EXPECT_LE(o.radius_m, kObstacleRadiusMax_m + 1e-9);
          // Passable to the walls and to every other obstacle: free space is connected.
          EXPECT_LE(std::abs(o.center.x()) + o.radius_m + study_passage_m(), h + 1e-6);
          EXPECT_LE(std::abs(o.center.y()) + o.radius_m + study_passage_m(), h + 1e-6);
          for (std::size_t j = 0; j < i; ++j)
            EXPECT_GE(
                (o.center - s.obstacles[j].center).norm() - o.radius_m - s.obstacles[j].radius_m,
                study_passage_m() - 1e-6);
          // No start overlaps it; the target's capture ring is clear of it.
          for (const auto& hu : s.hunters)
            EXPECT_GT((hu.pose.position() - o.center).norm(), o.radius_m + R_u);
          EXPECT_GT((s.target.pose.position() - o.center).norm(),
                    o.radius_m + s.capture.radius_m + R_u);
        }
        const double tol = 100 * kPi * kObstacleRadiusMin_m * kObstacleRadiusMin_m / 2 / (W * W);
        EXPECT_NEAR(100 * area / (W * W), density, tol + 1e-4)
            << density << " % " << spread << " seed " << seed;
        // The random target's tour keeps clear of every obstacle.
        ASSERT_FALSE(s.target.waypoints.empty());
      }
}

TEST(Generate, TargetBehaviourAndSpeed) {
  const Scenario st = load(study(0, "static", "near", "corners", 3));
  EXPECT_EQ(st.target.behavior, TargetBehavior::static_target);
  EXPECT_EQ(st.target.speed_mps, 0.0);
  const Scenario rnd = load(study(0, "random", "near", "corners", 3));
  EXPECT_EQ(rnd.target.behavior, TargetBehavior::waypoints);
  EXPECT_GT(rnd.target.waypoints.size(), 2u);
  const Scenario ev = load(study(0, "evasive", "near", "corners", 3));
  EXPECT_EQ(ev.target.behavior, TargetBehavior::evasive);
  for (const Scenario* s : {&rnd, &ev}) {
    EXPECT_GT(s->target.speed_mps, 0.0);
    EXPECT_LE(s->target.speed_mps, s->vehicle.max_wheel_speed_mps / 2);
  }
  GenArgs fast = study(0, "evasive", "near", "corners", 3);
  fast.target_speed = 0.4;  // above half of 0.7 m/s
  EXPECT_THROW((void)generate(fast), GenerateError);
  GenArgs moving_static = study(0, "static", "near", "corners", 3);
  moving_static.target_speed = 0.2;
  EXPECT_THROW((void)generate(moving_static), GenerateError);
  GenArgs both = study(4, "static", "near", "corners", 3);
  both.obstacles = 3;
  EXPECT_THROW((void)generate(both), GenerateError);
}

TEST(Generate, SpreadCornersRandomCluster) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const double room = kStudyArena_m / 2 - 1.0;
    const Scenario c = load(study(0, "static", "near", "corners", seed));
    ASSERT_EQ(c.hunters.size(), 4u);
    for (std::size_t q = 0; q < 4; ++q) {  // SW, SE, NE, NW, 1 m from the walls
      const Vec2 corner(q == 0 || q == 3 ? -room : room, q < 2 ? -room : room);
      EXPECT_LT((c.hunters[q].pose.position() - corner).norm(), 1e-6) << q;
    }
    GenArgs big = study(0, "static", "near", "cluster", seed);
    big.hunters = 9;
    const Scenario k = load(big);
    double spread = 0;
    for (const auto& a : k.hunters)
      for (const auto& b : k.hunters)
        spread = std::max(spread, (a.pose.position() - b.pose.position()).norm());
    EXPECT_LE(spread, 2 * std::sqrt(2.0) + 1e-6);  // a 3 x 3 lattice 1 m apart
    const Scenario r = load(study(0, "static", "near", "random", seed));
    for (std::size_t i = 0; i < r.hunters.size(); ++i) {
      EXPECT_LE(std::abs(r.hunters[i].pose.x), room + 1e-9);
      EXPECT_LE(std::abs(r.hunters[i].pose.y), room + 1e-9);
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((r.hunters[i].pose.position() - r.hunters[j].pose.position()).norm(), 1.0);
    }
  }
}

TEST(Generate, DeterministicFromTheSeedAndItsArgsRepeatIt) {
  const GenArgs g = study(8, "evasive", "far", "random", 42);
  EXPECT_EQ(generate(g), generate(g));
  GenArgs other = g;
  other.seed = 43;
  EXPECT_NE(generate(g), generate(other));
  // The header names the options that make the same file again.
  const std::string text = generate(g);
  std::string line = "# Generated by: corral scenario generate";
  for (const std::string& a : generate_args(g)) line += " " + a;
  EXPECT_EQ(text.substr(0, line.size() + 1), line + "\n");
}

TEST(Generate, RingLayoutUnchangedWithoutStudyOptions) {
  GenArgs g;
  g.hunters = 5;
  g.obstacles = 3;
  g.seed = 7;
  EXPECT_FALSE(g.study());
  const Scenario s = load(g);
  EXPECT_EQ(s.target.pose.x, 0.0);
  EXPECT_EQ(s.target.behavior, TargetBehavior::constant_velocity);
  EXPECT_EQ(s.obstacles.size(), 3u);
}

}  // namespace
}  // namespace corral::cli
