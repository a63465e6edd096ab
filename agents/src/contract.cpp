// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/contract.h"

#include <algorithm>
#include <cmath>

namespace corral::agents {

ContractNet::ContractNet(const Scenario& s, int id)
    : id_(id),
      R_c_m_(s.capture.radius_m),
      v_max_mps_(s.vehicle.max_wheel_speed_mps),
      period_ticks_(std::max<std::int64_t>(1, ticks(kPeriod_s, s.dt_s))),
      window_ticks_(std::max<std::int64_t>(1, ticks(kBidWindow_s, s.dt_s))) {}

void ContractNet::forget(int neighbour) {
  pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                [&](const ContractPacket& p) { return p.from == neighbour; }),
                 pending_.end());
}

void ContractNet::handle(const ContractItem& it, std::vector<ContractItem>& outbox) {
  if (!seen_.insert({it.kind, it.auction_tick, it.announcer, it.bidder}).second) return;
  const Key ak{it.auction_tick, it.announcer};
  const bool have = best_.has_value();
  const Key bk = have ? Key{best_->auction_tick, best_->announcer} : Key{-1, 0};
  const bool stale = have && newer(bk, ak);  // an auction older than the newest known
  switch (it.kind) {
    case ContractItem::announce:
      if (stale) return;  // superseded: not relayed
      if (!have || newer(ak, bk)) {
        best_ = it;
        bid_sent_ = false;
        awarded_ = false;
        bids_.clear();
      }
      break;
    case ContractItem::bid:
      if (stale) return;
      if (have && ak == bk && it.announcer == id_ && it.values.size() == best_->ids.size())
        bids_.emplace_back(it.bidder, it.values);
      break;
    case ContractItem::award:
      if (award_key_ && !newer(ak, *award_key_)) return;  // an older award: not relayed
      award_key_ = ak;
      slot_rad_.reset();
      for (std::size_t i = 0; i < it.ids.size() && i < it.values.size(); ++i)
        if (it.ids[i] == id_) slot_rad_ = it.values[i];
      break;
    default: return;
  }
  outbox.push_back(it);  // relayed once, at this tick
}

void ContractNet::award(std::vector<ContractItem>& outbox) {
  const std::size_t n = best_->ids.size();
  struct Pair {
    double cost;
    int bidder;
    std::size_t q;
  };
  std::vector<Pair> pairs;
  pairs.reserve(bids_.size() * n);
  for (const auto& [bidder, costs] : bids_)
    for (std::size_t q = 0; q < n; ++q) pairs.push_back({costs[q], bidder, q});
  // Greedy: the cheapest (hunter, slot) pair first; ties by hunter id, then slot.
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.cost != b.cost) return a.cost < b.cost;
    if (a.bidder != b.bidder) return a.bidder < b.bidder;
    return a.q < b.q;
  });
  std::vector<std::pair<int, double>> won;
  std::vector<char> slot_taken(n, 0);
  std::vector<int> got;
  for (const Pair& p : pairs) {
    if (slot_taken[p.q] || std::find(got.begin(), got.end(), p.bidder) != got.end()) continue;
    slot_taken[p.q] = 1;
    got.push_back(p.bidder);
    won.emplace_back(p.bidder, wrap_angle(best_->theta0_rad + 2.0 * kPi * static_cast<double>(p.q) /
                                                                  static_cast<double>(n)));
  }
  std::sort(won.begin(), won.end());
  ContractItem a;
  a.kind = ContractItem::award;
  a.auction_tick = best_->auction_tick;
  a.announcer = id_;
  for (const auto& [who, phi] : won) {
    a.ids.push_back(who);
    a.values.push_back(phi);
  }
  awarded_ = true;
  handle(a, outbox);
}

std::optional<double> ContractNet::step(std::int64_t k, const Vec2& position,
                                        const std::optional<Vec2>& sighting, const Topology& topo,
                                        ContractPacket& out) {
  out.tick = k;
  out.from = id_;
  out.items.clear();

  // What was received for this tick, in an order that does not depend on arrival.
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const ContractPacket& a, const ContractPacket& b) {
                     return a.tick != b.tick ? a.tick < b.tick : a.from < b.from;
                   });
  for (const ContractPacket& p : pending_)
    for (const ContractItem& it : p.items) handle(it, out.items);
  pending_.clear();

  std::vector<int> members;
  for (int id : topo.live_ids())
    if (!topo.is_cut(id)) members.push_back(id);
  const bool lost_or_back = !last_members_.empty() && members != last_members_;
  last_members_ = members;
  const bool member = std::binary_search(members.begin(), members.end(), id_);

  // Announce: on a sighting, when it knows no auction, when the last one is older than a
  // period and a bid window (nobody re-auctioned), every period, and when a hunter is lost.
  if (sighting && member && members.size() >= 1) {
    const bool due = !best_ || k % period_ticks_ == 0 || lost_or_back ||
                     k - best_->auction_tick >= period_ticks_ + window_ticks_;
    if (due) {
      ContractItem a;
      a.kind = ContractItem::announce;
      a.auction_tick = k;
      a.announcer = id_;
      a.target = *sighting;
      const Vec2 rel = position - *sighting;
      a.theta0_rad = std::atan2(rel.y(), rel.x());
      a.ids = members;
      handle(a, out.items);
    }
  }

  // Bid: its time to each slot of the newest auction it knows.
  if (best_ && !bid_sent_ && std::binary_search(best_->ids.begin(), best_->ids.end(), id_)) {
    ContractItem b;
    b.kind = ContractItem::bid;
    b.auction_tick = best_->auction_tick;
    b.announcer = best_->announcer;
    b.bidder = id_;
    const std::size_t n = best_->ids.size();
    for (std::size_t q = 0; q < n; ++q) {
      const double phi =
          best_->theta0_rad + 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n);
      const Vec2 slot = best_->target + R_c_m_ * Vec2(std::cos(phi), std::sin(phi));
      b.values.push_back((slot - position).norm() / v_max_mps_);
    }
    bid_sent_ = true;
    handle(b, out.items);
  }

  // Award: its own auction, once every invited hunter has bid or the window is over.
  if (best_ && best_->announcer == id_ && !awarded_ &&
      (bids_.size() == best_->ids.size() || k >= best_->auction_tick + window_ticks_))
    award(out.items);

  // Memory of relayed items: only auctions that can still matter.
  if (k % period_ticks_ == 0 && best_) {
    const std::int64_t keep = best_->auction_tick - 2 * (period_ticks_ + window_ticks_);
    for (auto it = seen_.begin(); it != seen_.end();)
      it = std::get<1>(*it) < keep ? seen_.erase(it) : std::next(it);
  }
  return slot_rad_;
}

}  // namespace corral::agents
