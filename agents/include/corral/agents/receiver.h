// SPDX-License-Identifier: Apache-2.0
/// @file receiver.h
/// One hunter with its side of the delayed topology (docs/MODEL.md §2, "Delivery rule"):
/// for every tick it computes, with the topology in force, when each in-neighbour's
/// sample of that tick becomes usable (Topology::arrival, the seeded loss draw included)
/// and holds what arrives until then; kill and revive forgetting; the contract net's
/// packets, which travel with the shared state over the same edges. The one
/// implementation of the rule: the oracle and `corral vehicle` both call it, so a run
/// never depends on how fast a sample travelled. Pure: no DDS, no clock.
///
/// A tick k, in the order of §8:
///   apply(e, k) for each event of k  ->  expect(k, topo)
///   offer(...) as samples arrive (any time, any order)
///   complete(k) / for_each_missing(k) (lockstep: wait until complete)
///   deliver(k)  ->  hunter().step(...)
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "corral/agents/contract.h"
#include "corral/agents/hunter.h"
#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/common/topology.h"

namespace corral::agents {

/// What a receiver counts of its deliveries (reported under run.processes.vehicle-N).
struct DeliveryStats {
  long lost_by_rule = 0;  ///< samples the topology will not deliver (loss draw, cut, no edge)
  long late = 0;          ///< realtime: samples not here when due, each counted once
  long superseded = 0;    ///< realtime: samples dropped once a newer one of their sender was used
  long dropped = 0;       ///< samples offered that are not for it (forgotten, not expected, again)
};

/// Sample ages as a receiver used them (ticks between sending and use), per sender.
struct AgeLog {
  std::map<int, std::map<std::int64_t, long>> histogram;  ///< sender -> age -> count
  /// sender -> (send tick, age) each time the age changed.
  std::map<int, std::vector<std::pair<std::int64_t, std::int64_t>>> changes;
};

class Receiver {
 public:
  /// Hunter `id` of scenario `s`, alive with empty memory.
  Receiver(const Scenario& s, int id);

  int id() const { return id_; }
  /// False from a kill of this hunter until its revive.
  bool alive() const { return hunter_.has_value(); }
  /// @pre alive()
  Hunter& hunter() { return *hunter_; }
  const Hunter& hunter() const { return *hunter_; }

  /// One event of tick t, applied after Topology::apply: a kill of this hunter ends it
  /// (samples for it are dropped), a revive starts it again with empty memory; a kill of
  /// a sender makes it forget that sender (its samples in flight and held). A `miss` of
  /// this hunter: it does not step at t (misses(t)).
  void apply(const EventSpec& e, std::int64_t t);
  /// True when a `miss` event of this hunter applies at tick t.
  bool misses(std::int64_t t) const { return miss_tick_ == t; }

  /// Tick t, after its events: the sample each live in-neighbour sends at t, and the tick
  /// from which it is usable, or that the rule loses it.
  void expect(std::int64_t t, const Topology& topo) {
    expect(t, topo, [](int) { return Sent{}; });
  }
  /// What a sender has sent at the tick expect() runs for, when the caller holds it
  /// already (the oracle, which runs every hunter in one process): null when not.
  struct Sent {
    const SharedState* state = nullptr;
    const ContractPacket* packet = nullptr;
    /// The caller keeps `state` and `packet` unchanged through deliver(valid_through),
    /// and calls deliver() every tick: a sample due by then is used from there, not
    /// copied (the oracle keeps each tick's steps for a few ticks). -1: copied.
    std::int64_t valid_through = -1;
  };
  /// expect(t, topo) with `sent(from)` giving each in-neighbour's samples of tick t that
  /// are at hand, which go in at once, as offer() would put them.
  template <class Source>
  void expect(std::int64_t t, const Topology& topo, Source&& sent) {
    if (t > expected_to_) expected_to_ = t;
    if (&topo != slot_topo_) {  // the slot of this hunter, once per topology object
      slot_topo_ = &topo;
      topo_slot_ = topo.slot_of(id_);
    }
    if (!hunter_ || !topo.live_at(topo_slot_)) return;
    for (const Topology::Edge* e : topo.in_edges_at(topo_slot_)) {
      std::int64_t due;
      const Topology::Send sends = topo.send(*e, t, due);
      if (sends == Topology::Send::none) continue;  // a sender not live sends nothing
      if (sends == Topology::Send::lost) {
        ++stats_.lost_by_rule;
        continue;
      }
      Pending* p = early_ > 0 ? find(e->from, t) : nullptr;  // it came early
      // Entries whose due ticks grow with their place let deliver() stop at the first one
      // not due; one placed early, or due before the last, ends that.
      if (p || due < last_due_) due_ordered_ = false;
      if (!p) p = &push(e->from, t);
      p->flags |= kExpected;
      p->due = due;
      last_due_ = due;
      --early_;
      const Sent x = sent(e->from);
      const bool by_ref = due <= x.valid_through;
      if (x.state) put(*p, *x.state, by_ref);
      if (x.packet) put(*p, *x.packet, by_ref);
    }
    if (early_ > 0) drop_unexpected();
  }

  /// A sample from an in-neighbour (its shared state; with contract_net also its packet
  /// of the same tick). Kept until used; dropped when it is not for this receiver: sent
  /// before this hunter's revive or its sender's kill, already held, or not expected
  /// once its tick has been expected.
  void offer(const SharedState& st);
  void offer(const ContractPacket& p);

  /// True when every expected sample due by tick k is here (lockstep waits for this).
  bool complete(std::int64_t k) const;
  /// f(sender, send_tick, state_missing, packet_missing) for every expected sample due by
  /// k that is not here (with contract_net a sample is its state and its packet).
  template <class F>
  void for_each_missing(std::int64_t k, F&& f) const {
    for (std::size_t i = head_; i < tail_; ++i) {
      const Pending& p = q_[i];
      if ((p.flags & (kDone | kExpected)) == kExpected && p.due <= k && !here(p))
        f(p.from, p.tick, !(p.flags & kState), contract_ && !(p.flags & kPacket));
    }
  }

  /// Tick k: hands the hunter every expected sample due by k that is here. With
  /// `realtime`, one that is due and not here is counted late once and used when it
  /// comes, unless a newer sample of its sender was used first (superseded); without,
  /// the caller has waited until complete(k).
  void deliver(std::int64_t k, bool realtime = false);

  const DeliveryStats& stats() const { return stats_; }
  /// Records the age of every sample used (off by default: the oracle does not report it).
  void track_ages(bool on) { track_ages_ = on; }
  const AgeLog& ages() const { return ages_; }
  /// Samples held or expected.
  std::size_t pending() const { return live_; }

 private:
  enum Flag : std::uint8_t {
    kExpected = 1,  // expect() computed its due tick
    kState = 2,
    kPacket = 4,
    kLate = 8,   // realtime: counted late
    kDone = 16,  // used or dropped: its slot waits for the head to pass it
  };
  struct Pending {
    int from = 0;
    std::uint8_t flags = kDone;
    std::int64_t tick = 0;
    std::int64_t due = 0;
    SharedState state;
    ContractPacket packet;
    const SharedState* state_ref = nullptr;  // the state where the caller keeps it (Sent)
    const ContractPacket* packet_ref = nullptr;
    const SharedState& state_used() const { return state_ref ? *state_ref : state; }
    const ContractPacket& packet_used() const { return packet_ref ? *packet_ref : packet; }
  };
  bool here(const Pending& p) const { return (p.flags & need_) == need_; }
  // The per-sample steps, inline: they run for every sample of every hunter and tick.
  Pending* find(int from, std::int64_t tick) {
    for (std::size_t i = tail_; i-- > head_;) {  // newest last: usually near the end
      Pending& p = q_[i];
      if (p.from == from && p.tick == tick && !(p.flags & kDone)) return &p;
    }
    return nullptr;
  }
  Pending* entry_for(int from, std::int64_t tick) {
    if (refused(from, tick)) return nullptr;
    if (Pending* p = find(from, tick)) return p;
    return tick > expected_to_ ? &push(from, tick) : nullptr;
  }
  /// A new entry, not yet expected (the caller marks it so when it is).
  Pending& push(int from, std::int64_t tick) {
    if (tail_ == q_.size()) make_room();
    Pending& p = q_[tail_++];
    p.from = from;
    p.tick = tick;
    p.flags = 0;
    p.state_ref = nullptr;
    p.packet_ref = nullptr;
    ++live_;
    ++early_;
    return p;
  }
  void make_room();
  /// Holds a sample in p: a copy, or with `by_ref` where the caller keeps it (Sent).
  void put(Pending& p, const SharedState& st, bool by_ref = false) {
    if (p.flags & kState) {
      ++stats_.dropped;  // the same sample again
      return;
    }
    if (by_ref)
      p.state_ref = &st;
    else
      p.state = st;
    p.flags |= kState;
  }
  void put(Pending& p, const ContractPacket& cp, bool by_ref = false) {
    if (p.flags & kPacket) {
      ++stats_.dropped;
      return;
    }
    if (by_ref)
      p.packet_ref = &cp;
    else
      p.packet = cp;
    p.flags |= kPacket;
  }
  void drop_unexpected();
  bool refused(int from, std::int64_t tick) const {
    if (!hunter_ || tick < revived_at_) return true;
    return !forgotten_before_.empty() && forgotten_since(from, tick);
  }
  bool forgotten_since(int from, std::int64_t tick) const;
  void forget_sender(int from, std::int64_t t);
  static constexpr int kAnySender = -1;
  void drop_sent_before(std::int64_t t, int from = kAnySender);
  void drop(Pending& p) {
    if (p.flags & kDone) return;
    if (!(p.flags & kExpected)) --early_;
    p.flags |= kDone;
    --live_;
  }
  void pop_done() {
    while (head_ < tail_ && (q_[head_].flags & kDone)) ++head_;
    if (head_ == tail_) {
      head_ = tail_ = 0;
      due_ordered_ = true;
      last_due_ = 0;
    }
  }
  void use(Pending& p, std::int64_t k);
  std::int64_t newest_used(int from) const;

  const Scenario* s_;
  int id_;
  bool contract_;
  std::uint8_t need_;  // what makes a sample here: its state (and with contract_net its packet)
  std::optional<Hunter> hunter_;
  // Entries q_[head_, tail_) in expect() order (by send tick, then sender id), which is
  // nearly the order of use: done entries at the head leave it, those behind a live one
  // wait. Slots are reused in place and moved down only when the head has gone far, so
  // a steady run neither allocates nor copies samples more than once in a while.
  std::vector<Pending> q_;
  std::size_t head_ = 0, tail_ = 0;
  bool due_ordered_ = true;        // expected entries' due ticks never fall along the queue
  std::int64_t last_due_ = 0;      // the due tick of the last entry expected
  std::size_t live_ = 0;           // entries not done
  std::size_t early_ = 0;          // live entries not yet expected (arrived before their tick)
  std::int64_t expected_to_ = -1;  // last tick expect() ran for
  std::int64_t revived_at_ = -1;   // samples sent before it are not for this hunter
  std::int64_t miss_tick_ = -1;
  const Topology* slot_topo_ = nullptr;  // the topology topo_slot_ is of
  int topo_slot_ = -1;
  std::map<int, std::int64_t> forgotten_before_;  // sender -> tick of its last kill
  std::map<int, std::int64_t> newest_used_;       // realtime: sender -> newest send tick used
  DeliveryStats stats_;
  bool track_ages_ = false;
  AgeLog ages_;
};

}  // namespace corral::agents
