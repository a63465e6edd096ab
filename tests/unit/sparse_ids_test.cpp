// SPDX-License-Identifier: Apache-2.0
/// @file sparse_ids_test.cpp
/// Hunter ids are mapped, never used as indexes (issue 16: id 2147483647 sized tables to
/// 8 GB): IdIndex against a plain search, the oracle run with ids at the ends of the
/// allowed range equal to the run with ids 1..4, and world::all_finite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "corral/common/id_index.h"
#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"
#include "corral/sim/sim.h"
#include "corral/world/world.h"

namespace corral {
namespace {

/// The slot of id by a plain search (what IdIndex must agree with).
int search(const std::vector<int>& ids, int id) {
  const auto it = std::find(ids.begin(), ids.end(), id);
  return it == ids.end() ? -1 : static_cast<int>(it - ids.begin());
}

void expect_agrees(const std::vector<int>& ids, const std::vector<int>& probes) {
  const IdIndex index(ids);
  for (int id : ids) EXPECT_EQ(index.find(id), search(ids, id)) << id;
  for (int id : probes) EXPECT_EQ(index.find(id), search(ids, id)) << id;
}

TEST(IdIndex, DenseAndSparseIdsGiveTheSlotOrMinusOne) {
  const int kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
  const std::vector<int> probes = {kMin,   -1,     0,       1,       2,        3,
                                   4,      5,      6,       99,      100,      101,
                                   250000, 999999, 1000000, 1000001, kMax - 1, kMax};
  // Dense (a direct table): 1..4, the target's 0 with them, an unordered team.
  expect_agrees({1, 2, 3, 4}, probes);
  expect_agrees({0, 1, 2, 3, 4}, probes);
  expect_agrees({4, 2, 3, 1}, probes);
  // Sparse (a search): the ends of the id range and beyond (what the loader refuses).
  expect_agrees({1, 250000, 999999, 1000000}, probes);
  expect_agrees({kMax, 1, kMin}, probes);
  expect_agrees({100}, probes);
  expect_agrees({}, probes);
}

/// paper-5.2 with its hunters' ids replaced (the same order, the same parity: the vortex
/// side of section 4.4 depends on it).
Scenario renumbered(StrategyKind strategy, const std::vector<int>& ids) {
  Scenario s = scenario::load_default();
  s.strategy = strategy;
  for (std::size_t i = 0; i < s.hunters.size(); ++i) s.hunters[i].id = ids[i];
  return s;
}

TEST(SparseIds, TheOracleRunIsTheSameWithIdsAtTheEndsOfTheRange) {
  // Given paper-5.2 with ids 1..4 and with 1, 250000, 999999, 1000000 (the largest the
  // loader accepts), for two strategies (the contract net keys its auction by ids),
  const std::vector<int> sparse = {1, 250000, 999999, schema::kMaxHunterId};
  for (StrategyKind st : {StrategyKind::improved_apf, StrategyKind::contract_net}) {
    SCOPED_TRACE(to_string(st));
    const world::Outcome a = sim::run_oracle(renumbered(st, {1, 2, 3, 4})).outcome;
    const world::Outcome b = sim::run_oracle(renumbered(st, sparse)).outcome;
    // when both are run, then every outcome is equal to the bit, hunter by hunter.
    EXPECT_EQ(a.captured, b.captured);
    EXPECT_EQ(a.capture_tick, b.capture_tick);
    EXPECT_EQ(a.end_tick, b.end_tick);
    EXPECT_EQ(a.collisions, b.collisions);
    EXPECT_EQ(a.control_effort, b.control_effort);
    EXPECT_EQ(a.min_clearance_m, b.min_clearance_m);
    EXPECT_EQ(a.stage_time_s, b.stage_time_s);
    EXPECT_EQ(a.consensus_disagreement, b.consensus_disagreement);
    for (std::size_t i = 0; i < sparse.size(); ++i)
      EXPECT_EQ(a.path_length_m.at(static_cast<int>(i) + 1), b.path_length_m.at(sparse[i])) << i;
    EXPECT_TRUE(a.captured);
  }
}

TEST(AllFinite, TrueForARunAndFalseForANanAnywhere) {
  // Given the default scenario, the world is finite at the start and after steps;
  Scenario s = scenario::load_default();
  world::World w(s);
  EXPECT_TRUE(world::all_finite(w));
  const WheelCommand stop{};
  std::vector<const WheelCommand*> cmds(w.vehicles().size(), &stop);
  for (int k = 0; k < 10; ++k) w.step(cmds);
  EXPECT_TRUE(world::all_finite(w));
  // a NaN in a start pose (the loader refuses it; built here directly) is found,
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Scenario bad_pose = s;
  bad_pose.hunters[2].pose.y = nan;
  EXPECT_FALSE(world::all_finite(world::World(bad_pose)));
  // and so is an infinite one, and an obstacle that moves at an infinite speed.
  Scenario bad_target = s;
  bad_target.target.pose.x = kInf;
  EXPECT_FALSE(world::all_finite(world::World(bad_target)));
  Scenario bad_obstacle = s;
  bad_obstacle.obstacles[1].velocity_mps = Vec2(kInf, 0.0);
  EXPECT_FALSE(world::all_finite(world::World(bad_obstacle)));  // its centre: c + 0 * inf
}

}  // namespace
}  // namespace corral
