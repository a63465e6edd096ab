// SPDX-License-Identifier: Apache-2.0
#include "corral/common/topology.h"

#include <algorithm>
#include <cassert>
#include <functional>

#include "corral/common/rng.h"

namespace corral {

Topology::Topology(const Scenario& s)
    : seed_(s.seed),
      dt_s_(s.dt_s),
      decision_delay_ticks_(corral::delay_ticks(s.topology.decision_delay_s, s.dt_s)) {
  ids_ = s.hunter_ids();
  std::sort(ids_.begin(), ids_.end());
  index_of_ = IdIndex(ids_);
  live_.assign(ids_.size(), 1);
  cut_.assign(ids_.size(), 0);
  cut_saved_.assign(ids_.size(), {});
  revived_.assign(ids_.size(), -1);
  live_ids_ = ids_;

  default_params_ = EdgeParams{s.topology.delay_s, s.topology.loss, s.topology.jitter_s};
  const EdgeParams def = default_params_;
  auto add = [&](int from, int to) {
    if (!find(from, to)) edges_.push_back(Edge{from, to, def});
  };
  if (s.topology.links) {
    for (const auto& [a, b] : *s.topology.links) {
      add(a, b);
      add(b, a);
    }
  } else {
    // The undirected ring over the hunters in the order the scenario lists them.
    const std::size_t n = s.hunters.size();
    for (std::size_t k = 0; k < n; ++k) {
      const int a = s.hunters[k].id;
      const int b = s.hunters[(k + 1) % n].id;
      if (a == b) continue;
      add(a, b);
      add(b, a);
    }
  }
  rebuild_index();
  for (const auto& e : s.topology.edges) set_edge(e.from, e.to, e.params);
}

void Topology::rebuild_index() {
  std::sort(edges_.begin(), edges_.end(), [](const Edge& a, const Edge& b) {
    return a.to != b.to ? a.to < b.to : a.from < b.from;
  });
  in_.assign(ids_.size(), {});
  out_.assign(ids_.size(), {});
  for (const auto& e : edges_) {
    in_[slot(e.to)].push_back(&e);
    out_[slot(e.from)].push_back(&e);
  }
  for (auto& v : out_)
    std::sort(v.begin(), v.end(), [](const Edge* a, const Edge* b) { return a->to < b->to; });
  edge_ticks_.resize(edges_.size());
  for (std::size_t i = 0; i < edges_.size(); ++i) refresh_ticks(i);
}

void Topology::refresh_ticks(std::size_t i) {
  const Edge& e = edges_[i];
  EdgeTicks& t = edge_ticks_[i];
  t.from_slot = slot(e.from);
  t.to_slot = slot(e.to);
  t.delay = corral::delay_ticks(e.params.delay_s, dt_s_);
  t.jitter = ticks(e.params.jitter_s, dt_s_);
}

const Topology::Edge* Topology::find(int from, int to) const {
  for (const auto& e : edges_)
    if (e.from == from && e.to == to) return &e;
  return nullptr;
}

static void merge(EdgeParams& p, const EdgeParamsSpec& s) {
  if (s.delay_s) p.delay_s = *s.delay_s;
  if (s.loss) p.loss = *s.loss;
  if (s.jitter_s) p.jitter_s = *s.jitter_s;
}

void Topology::set_edge(int from, int to, const EdgeParamsSpec& p) {
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    Edge& e = edges_[i];
    if (e.from == from && e.to == to) {
      merge(e.params, p);
      refresh_ticks(i);
      return;
    }
  }
  // A new edge takes the topology section's defaults for the parameters not given.
  Edge e{from, to, default_params_};
  merge(e.params, p);
  edges_.push_back(e);
  rebuild_index();
}

void Topology::set_all_edges(const EdgeParamsSpec& p) {
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    merge(edges_[i].params, p);
    refresh_ticks(i);
  }
}

void Topology::cut(int id) {
  const int k = slot(id);
  if (k < 0 || cut_[k]) return;
  cut_[k] = 1;
  // What `restore` gives back: the parameters of every edge to and from it now.
  auto& saved = cut_saved_[static_cast<std::size_t>(k)];
  saved.clear();
  for (const auto& e : edges_)
    if (e.from == id || e.to == id) saved.push_back(e);
}

void Topology::restore(int id) {
  const int k = slot(id);
  if (k < 0 || !cut_[k]) return;
  cut_[k] = 0;
  for (const Edge& old : cut_saved_[static_cast<std::size_t>(k)]) {
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      if (edges_[i].from == old.from && edges_[i].to == old.to) {
        edges_[i].params = old.params;  // edge events during the cut are undone
        refresh_ticks(i);
      }
    }
  }
  cut_saved_[static_cast<std::size_t>(k)].clear();
}

void Topology::kill(int id, std::int64_t) {
  const int k = slot(id);
  if (k < 0 || !live_[k]) return;
  live_[k] = 0;
  live_ids_.erase(std::find(live_ids_.begin(), live_ids_.end(), id));
}

void Topology::revive(int id, std::int64_t tick) {
  const int k = slot(id);
  if (k < 0 || live_[k]) return;
  live_[k] = 1;
  revived_[k] = tick;
  live_ids_.insert(std::upper_bound(live_ids_.begin(), live_ids_.end(), id), id);
}

void Topology::apply(const EventSpec& e, std::int64_t tick) {
  switch (e.kind) {
    case EventKind::edge: set_edge(e.edge.from, e.edge.to, e.edge.params); break;
    case EventKind::all_edges: set_all_edges(e.edge.params); break;
    case EventKind::cut: cut(e.hunter); break;
    case EventKind::restore: restore(e.hunter); break;
    case EventKind::kill: kill(e.hunter, tick); break;
    case EventKind::revive: revive(e.hunter, tick); break;
    case EventKind::miss: break;  // the hunter stays in the graph for this tick
  }
}

std::int64_t Topology::revived_at(int id) const {
  const int k = slot(id);
  return k >= 0 ? revived_[k] : -1;
}

const std::vector<const Topology::Edge*>& Topology::no_edges() {
  static const std::vector<const Edge*> none;
  return none;
}

std::int64_t Topology::delay_ticks(const Edge& e) const {
  if (const EdgeTicks* t = ticks_of(e)) return t->delay;
  return corral::delay_ticks(e.params.delay_s, dt_s_);
}

std::int64_t Topology::max_age_ticks() const {
  std::int64_t m = 1;
  for (const EdgeTicks& t : edge_ticks_) m = std::max(m, t.delay + t.jitter);
  return m;
}

std::optional<std::int64_t> Topology::arrival(int from, int to, std::int64_t send_tick) const {
  const Edge* e = find(from, to);
  if (!e) return std::nullopt;
  return arrival(*e, send_tick);
}

std::optional<std::int64_t> Topology::arrival(const Edge& e, std::int64_t send_tick) const {
  std::int64_t due;
  if (arrives(e, send_tick, due)) return due;
  return std::nullopt;
}

namespace {

// The seeded draws of section 7: true when the sample sent at `send_tick` over from -> to
// is lost.
bool lost(std::uint64_t seed, int from, int to, std::int64_t send_tick, double loss) {
  const double u = rng::uniform(rng::Key(seed, rng::kLoss).with(from).with(to).with(send_tick));
  return u < loss;
}

// A whole number of ticks in [0, jitter], uniform.
std::int64_t extra_ticks(std::uint64_t seed, int from, int to, std::int64_t send_tick,
                         std::int64_t jitter) {
  const double u = rng::uniform(rng::Key(seed, rng::kJitter).with(from).with(to).with(send_tick));
  std::int64_t extra = static_cast<std::int64_t>(u * static_cast<double>(jitter + 1));
  if (extra > jitter) extra = jitter;
  return extra;
}

}  // namespace

bool Topology::arrives_general(const Edge& e, std::int64_t send_tick, std::int64_t& due) const {
  EdgeTicks own;
  const EdgeTicks* t = ticks_of(e);
  if (!t) {  // not one of ours: computed as refresh_ticks would
    own = {slot(e.from), slot(e.to), corral::delay_ticks(e.params.delay_s, dt_s_),
           ticks(e.params.jitter_s, dt_s_)};
    t = &own;
  }
  const int kf = t->from_slot, kt = t->to_slot;
  if (!live_[kf] || !live_[kt] || cut_[kf] || cut_[kt]) return false;
  if (e.params.loss > 0.0 && lost(seed_, e.from, e.to, send_tick, e.params.loss)) return false;
  due = send_tick + t->delay;
  if (t->jitter > 0) due += extra_ticks(seed_, e.from, e.to, send_tick, t->jitter);
  return true;
}

}  // namespace corral
