// SPDX-License-Identifier: Apache-2.0
/// @file topology.h
/// The delayed communication graph of docs/MODEL.md §2 (paper Fig 2): directed
/// edges j -> i ("i receives from j") with delay, jitter and loss, the hunters' liveness,
/// and the scenario events that change them. One object, used by every caller: the
/// oracle, the world, each hunter and the decision apply the same events in the same
/// order and so agree on every delivery.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "corral/common/id_index.h"
#include "corral/common/scenario.h"

namespace corral {

struct EdgeParams {
  double delay_s = 0.1;
  double loss = 0.0;
  double jitter_s = 0.0;
};

class Topology {
 public:
  struct Edge {
    int from = 0;
    int to = 0;
    EdgeParams params;
  };

  /// Builds the graph of the scenario: `links` (or the ring over the hunters in listed
  /// order), each link giving both directions, then `edges` adding or overriding.
  explicit Topology(const Scenario& s);

  /// Applies one event at tick `tick` (section 2): edge, all_edges, cut, restore, kill,
  /// revive. Call for every event of a tick, in file order, before anything else of it.
  void apply(const EventSpec& e, std::int64_t tick);

  /// Sets the parameters of one edge (adding it) or of all edges; unset fields stay.
  void set_edge(int from, int to, const EdgeParamsSpec& p);
  void set_all_edges(const EdgeParamsSpec& p);
  void cut(int id);
  void restore(int id);
  void kill(int id, std::int64_t tick);
  void revive(int id, std::int64_t tick);

  /// The tick from which i may use a sample j sends at `send_tick` over j -> i, or
  /// nullopt when there is no such edge, either end is dead or cut, or the seeded loss
  /// draw drops it. Delay, loss and jitter are those in force now (call at the send tick).
  std::optional<std::int64_t> arrival(int from, int to, std::int64_t send_tick) const;
  std::optional<std::int64_t> arrival(const Edge& e, std::int64_t send_tick) const;
  /// arrival(e, send_tick) without the optional, for per-sample loops: true and `due`
  /// set when the sample arrives, false when it does not.
  bool arrives(const Edge& e, std::int64_t send_tick, std::int64_t& due) const;
  /// An in-edge at its sender's tick, as a receiver asks it: `none` when the sender is
  /// not live (it sends nothing), else arrives() as `lost` or `due` (and `due` set).
  enum class Send { none, lost, due };
  /// live(e.from), read from the edge's own slot when it is one of ours.
  bool sender_live(const Edge& e) const;
  Send send(const Edge& e, std::int64_t send_tick, std::int64_t& due) const;

  /// Ticks of the hunters -> decision link: max(1, ticks(decision_delay)).
  std::int64_t decision_delay_ticks() const { return decision_delay_ticks_; }

  // The per-sample and per-term queries are defined inline below the class: they run
  // several times per hunter and tick.
  bool live(int id) const;
  bool is_cut(int id) const;
  /// Tick of the hunter's last revival (samples sent before it are not for it); -1 never.
  std::int64_t revived_at(int id) const;
  /// Live hunter ids in id order.
  const std::vector<int>& live_ids() const { return live_ids_; }
  /// All hunter ids in id order.
  const std::vector<int>& ids() const { return ids_; }

  /// Edges into i (a_ij = 1), in sender id order; for the consensus sum.
  const std::vector<const Edge*>& in_edges(int i) const;
  /// A hunter's slot (-1: not one), fixed for the topology's life: a caller that asks
  /// every tick keeps it and calls live_at / in_edges_at (one id lookup the less each).
  int slot_of(int id) const { return slot(id); }
  bool live_at(int slot) const { return slot >= 0 && live_[static_cast<std::size_t>(slot)]; }
  const std::vector<const Edge*>& in_edges_at(int slot) const {
    return slot >= 0 ? in_[static_cast<std::size_t>(slot)] : no_edges();
  }
  /// Edges out of j, in receiver id order.
  const std::vector<const Edge*>& out_edges(int j) const;
  const Edge* find(int from, int to) const;
  const std::vector<Edge>& edges() const { return edges_; }
  /// Delay in ticks of an edge now: max(1, ticks(delay)).
  std::int64_t delay_ticks(const Edge& e) const;
  /// Largest delay + jitter in ticks over all edges now (how old a usable sample can be).
  std::int64_t max_age_ticks() const;

 private:
  int slot(int id) const;  // index into the per-hunter arrays
  void rebuild_index();
  static const std::vector<const Edge*>& no_edges();

  // What arrival() needs of an edge, kept beside edges_ (same index) and refreshed
  // whenever an edge changes, so that the per-sample path does no lookup or division.
  struct EdgeTicks {
    int from_slot = -1;
    int to_slot = -1;
    std::int64_t delay = 1;   // max(1, ticks(delay))
    std::int64_t jitter = 0;  // ticks(jitter)
  };
  void refresh_ticks(std::size_t i);
  /// The cached ticks of `e` when it is one of edges_ (null for an Edge from elsewhere).
  const EdgeTicks* ticks_of(const Edge& e) const;
  bool arrives_general(const Edge& e, std::int64_t send_tick, std::int64_t& due) const;
  std::vector<EdgeTicks> edge_ticks_;

  std::uint64_t seed_;
  EdgeParams default_params_;
  double dt_s_;
  std::int64_t decision_delay_ticks_;
  std::vector<int> ids_;
  std::vector<Edge> edges_;  // sorted by (to, from)
  std::vector<std::vector<const Edge*>> in_;
  std::vector<std::vector<const Edge*>> out_;
  std::vector<char> live_;
  std::vector<char> cut_;
  std::vector<std::vector<Edge>> cut_saved_;  // per hunter: its edges as they were at the cut
  std::vector<std::int64_t> revived_;
  std::vector<int> live_ids_;
  IdIndex index_of_;  // id -> slot, -1 when not a hunter
};

inline const Topology::EdgeTicks* Topology::ticks_of(const Edge& e) const {
  if (edges_.empty()) return nullptr;
  const std::less<const Edge*> before;
  const Edge* first = edges_.data();
  if (before(&e, first) || !before(&e, first + edges_.size())) return nullptr;
  return &edge_ticks_[static_cast<std::size_t>(&e - first)];
}

inline bool Topology::arrives(const Edge& e, std::int64_t send_tick, std::int64_t& due) const {
  const EdgeTicks* t = ticks_of(e);
  // The usual edge (ours, no loss, no jitter) here; the rest, with its seeded draws, out
  // of line.
  if (!t || e.params.loss > 0.0 || t->jitter > 0) return arrives_general(e, send_tick, due);
  const auto kf = static_cast<std::size_t>(t->from_slot), kt = static_cast<std::size_t>(t->to_slot);
  if (!live_[kf] || !live_[kt] || cut_[kf] || cut_[kt]) return false;
  due = send_tick + t->delay;
  return true;
}

inline Topology::Send Topology::send(const Edge& e, std::int64_t send_tick,
                                     std::int64_t& due) const {
  const EdgeTicks* t = ticks_of(e);
  if (!t || e.params.loss > 0.0 || t->jitter > 0) {
    if (!live(e.from)) return Send::none;
    return arrives_general(e, send_tick, due) ? Send::due : Send::lost;
  }
  // arrives()'s usual edge, with the sender's liveness read from its slot.
  const auto kf = static_cast<std::size_t>(t->from_slot), kt = static_cast<std::size_t>(t->to_slot);
  if (!live_[kf]) return Send::none;
  if (!live_[kt] || cut_[kf] || cut_[kt]) return Send::lost;
  due = send_tick + t->delay;
  return Send::due;
}

inline bool Topology::sender_live(const Edge& e) const {
  const EdgeTicks* t = ticks_of(e);
  return t ? live_[static_cast<std::size_t>(t->from_slot)] != 0 : live(e.from);
}

inline int Topology::slot(int id) const {
  return index_of_.find(id);
}

inline bool Topology::live(int id) const {
  const int k = slot(id);
  return k >= 0 && live_[static_cast<std::size_t>(k)];
}

inline bool Topology::is_cut(int id) const {
  const int k = slot(id);
  return k >= 0 && cut_[static_cast<std::size_t>(k)];
}

inline const std::vector<const Topology::Edge*>& Topology::in_edges(int i) const {
  const int k = slot(i);
  return k >= 0 ? in_[static_cast<std::size_t>(k)] : no_edges();
}

inline const std::vector<const Topology::Edge*>& Topology::out_edges(int j) const {
  const int k = slot(j);
  return k >= 0 ? out_[static_cast<std::size_t>(k)] : no_edges();
}

}  // namespace corral
