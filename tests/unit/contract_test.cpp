// SPDX-License-Identifier: Apache-2.0
// The contract net baseline (docs/MODEL.md §9): announce, bid, award over the
// delayed ring; re-auction when a hunter is lost; independent of arrival order.
#include "corral/agents/contract.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "corral/common/topology.h"

using namespace corral;
using agents::ContractNet;
using agents::ContractPacket;

namespace {

Scenario ring(int n) {
  Scenario s;
  s.name = "contract";
  s.dt_s = 0.05;
  for (int i = 1; i <= n; ++i)
    s.hunters.push_back({i, Pose{4.0 * std::cos(i), 4.0 * std::sin(i), 0}});
  return s;  // topology: the default ring, 0.1 s per edge (2 ticks)
}

/// Runs `ticks` ticks of the contract net alone over the scenario's topology; hunters in
/// `sighted` see the target at the origin. `reverse` hands the packets due at a tick in
/// the reverse order (the outcome must not change). Returns each hunter's slot.
std::map<int, std::optional<double>> run(const Scenario& s, int ticks,
                                         const std::vector<int>& sighted, bool reverse,
                                         Topology* topo_out = nullptr, int kill_at = -1,
                                         int kill = 0) {
  Topology topo(s);
  std::map<int, ContractNet> net;
  for (const auto& h : s.hunters) net.emplace(h.id, ContractNet(s, h.id));
  std::vector<std::pair<std::int64_t, std::pair<int, ContractPacket>>> flight;  // due, (to, packet)
  std::map<int, std::optional<double>> slot;
  for (std::int64_t k = 0; k < ticks; ++k) {
    if (k == kill_at) {
      EventSpec e;
      e.kind = EventKind::kill;
      e.hunter = kill;
      topo.apply(e, k);
      net.erase(kill);
      slot.erase(kill);
      flight.erase(std::remove_if(flight.begin(), flight.end(),
                                  [&](auto& f) { return f.second.second.from == kill; }),
                   flight.end());
    }
    std::vector<std::pair<int, ContractPacket>> due;
    for (auto it = flight.begin(); it != flight.end();) {
      if (it->first <= k) {
        due.push_back(it->second);
        it = flight.erase(it);
      } else {
        ++it;
      }
    }
    if (reverse) std::reverse(due.begin(), due.end());
    for (auto& [to, p] : due)
      if (net.count(to)) net.at(to).receive(p);
    for (auto& [id, cn] : net) {
      const Pose& pose = s.hunters[static_cast<std::size_t>(s.hunter_index(id))].pose;
      const bool sees = std::find(sighted.begin(), sighted.end(), id) != sighted.end();
      ContractPacket out;
      slot[id] = cn.step(k, pose.position(), sees ? std::optional<Vec2>(Vec2(0, 0)) : std::nullopt,
                         topo, out);
      for (const Topology::Edge* e : topo.out_edges(id))
        if (auto at = topo.arrival(*e, k)) flight.push_back({*at, {e->to, out}});
    }
  }
  if (topo_out) *topo_out = topo;
  return slot;
}

std::vector<double> sorted_slots(const std::map<int, std::optional<double>>& m) {
  std::vector<double> v;
  for (const auto& [id, s] : m)
    if (s) v.push_back(*s);
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST(ContractNet, GivenOneSighterOnARing_WhenTheAuctionEnds_ThenEveryHunterHoldsADistinctSlot) {
  const Scenario s = ring(6);
  const auto slots = run(s, 40, {4}, false);  // only hunter 4 sees: messages relay over 3 hops
  const auto v = sorted_slots(slots);
  ASSERT_EQ(v.size(), 6u);
  for (std::size_t i = 1; i < v.size(); ++i)
    EXPECT_NEAR(v[i] - v[i - 1], 2 * kPi / 6, 1e-9);  // evenly spaced
}

TEST(ContractNet, GivenNoSighting_ThenNoSlot) {
  const auto slots = run(ring(4), 60, {}, false);
  EXPECT_TRUE(sorted_slots(slots).empty());
}

TEST(ContractNet, GivenPacketsInAnotherOrder_ThenTheSameAwards) {
  const Scenario s = ring(5);
  // Several announcers at once: the lowest id's auction must win whatever the order.
  EXPECT_EQ(run(s, 120, {2, 3, 5}, false), run(s, 120, {2, 3, 5}, true));
}

TEST(ContractNet, GivenAHunterIsLost_WhenReauctioned_ThenTheRestShareNSlotsMinusOne) {
  const Scenario s = ring(5);
  // Killed at tick 50, between the 2 s re-auctions (40 ticks): the loss triggers one.
  const auto slots = run(s, 75, {1, 2, 3, 4, 5}, false, nullptr, 50, 3);
  const auto v = sorted_slots(slots);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(slots.count(3), 0u);
  std::vector<double> gaps;
  for (std::size_t i = 1; i < v.size(); ++i) gaps.push_back(v[i] - v[i - 1]);
  for (double g : gaps)
    EXPECT_NEAR(std::fmod(g + 1e-9, 2 * kPi / 4), 0.0, 1e-6);  // 4 slots, 90 degrees apart
}

TEST(ContractNet, GivenBidsByTime_ThenTheNearestHunterTakesTheSlotNextToIt) {
  // Two hunters right on the ring at opposite sides, a third far out: the two near ones
  // keep the slots they sit on.
  Scenario s;
  s.dt_s = 0.05;
  s.hunters = {{1, Pose{0.8, 0, 0}}, {2, Pose{-0.4, 0.69282, 0}}, {3, Pose{-4, -6.9, 0}}};
  const auto slots = run(s, 40, {1}, false);
  ASSERT_TRUE(slots.at(1) && slots.at(2) && slots.at(3));
  EXPECT_NEAR(*slots.at(1), 0.0, 1e-12);  // theta0: the announcer's own bearing
  EXPECT_NEAR(*slots.at(2), 2 * kPi / 3, 1e-9);
  EXPECT_NEAR(*slots.at(3), -2 * kPi / 3, 1e-9);  // wrapped to (-pi, pi]
}
