// SPDX-License-Identifier: Apache-2.0
/// @file contract.h
/// The improved contract net baseline (docs/MODEL.md §9, paper refs [15, 16]):
/// the capture slots are tasks; a hunter that sights the target announces them, every
/// hunter bids its estimated time to each slot, the announcer awards them. Re-auctioned
/// every 2 s and when the set of live (uncut) hunters changes.
///
/// The messages travel the same delayed topology as the shared state: each hunter sends,
/// every tick, one ContractPacket to its out-neighbours (delivered by the same rule, the
/// same draw, as its SharedState of that tick) and relays every item it has not seen
/// before, so that announcements, bids and awards cross any connected graph hop by hop.
/// Pure and deterministic: the packets received for a tick are processed in the order
/// (send tick, sender id), whatever order they arrived in, so the oracle and the
/// distributed vehicles agree bit for bit.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <tuple>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/common/topology.h"
#include "corral/common/types.h"

namespace corral::agents {

/// One message of the contract net.
struct ContractItem {
  enum Kind : int { announce = 0, bid = 1, award = 2 };
  int kind = announce;
  std::int64_t auction_tick = 0;  ///< the auction's identity: (auction_tick, announcer)
  int announcer = 0;
  int bidder = 0;              ///< bid: who bids; otherwise 0
  Vec2 target{0, 0};           ///< announce: the target position the slots are around
  double theta0_rad = 0;       ///< announce: slot q is at theta0 + 2 pi q / n
  std::vector<int> ids;        ///< announce: the hunters invited (n = size); award: winners
  std::vector<double> values;  ///< bid: time to slot q (s); award: slot angle of ids[i]
};

/// What a hunter sends its out-neighbours at one tick (possibly no item).
struct ContractPacket {
  std::int64_t tick = 0;
  int from = 0;
  std::vector<ContractItem> items;
};

/// One hunter's side of the contract net.
class ContractNet {
 public:
  /// Re-auction period (docs/MODEL.md §9) and how long an announcer waits for
  /// bids before it awards with those it has (all bids in: it awards at once).
  static constexpr double kPeriod_s = 2.0;
  static constexpr double kBidWindow_s = 1.0;

  ContractNet(const Scenario& s, int id);

  /// A neighbour's packet, delivered under the rule of section 2 (due now).
  void receive(const ContractPacket& p) { pending_.push_back(p); }
  /// Forgets a neighbour's packets not yet processed (it was killed).
  void forget(int neighbour);

  /// Tick k: processes the packets received, announces / bids / awards as due, and
  /// writes the packet this hunter sends at k into `out`. `sighting` is the target's
  /// position when its own observation of tick k sees it; `position` its own.
  /// Returns its slot angle, when it holds one.
  std::optional<double> step(std::int64_t k, const Vec2& position,
                             const std::optional<Vec2>& sighting, const Topology& topo,
                             ContractPacket& out);

 private:
  using Key = std::pair<std::int64_t, int>;  // (auction_tick, announcer); larger is newer
  static bool newer(const Key& a, const Key& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  }
  void handle(const ContractItem& it, std::vector<ContractItem>& outbox);
  void award(std::vector<ContractItem>& outbox);

  int id_;
  double R_c_m_;
  double v_max_mps_;
  std::int64_t period_ticks_;
  std::int64_t window_ticks_;
  std::vector<ContractPacket> pending_;
  std::optional<ContractItem> best_;                       // the newest auction known (an announce)
  bool bid_sent_ = false;                                  // on best_
  bool awarded_ = false;                                   // best_ is this hunter's and was awarded
  std::vector<std::pair<int, std::vector<double>>> bids_;  // this hunter's auction: bidder, costs
  std::optional<Key> award_key_;                           // the award this hunter follows
  std::optional<double> slot_rad_;
  std::vector<int> last_members_;                           // live, uncut hunters at the last step
  std::set<std::tuple<int, std::int64_t, int, int>> seen_;  // (kind, auction, announcer, bidder)
};

}  // namespace corral::agents
