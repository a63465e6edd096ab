// SPDX-License-Identifier: Apache-2.0
#include "corral/eval/referee.h"

#include <algorithm>
#include <cstring>

#include "corral/common/heading.h"

namespace corral::eval {

using world::World;

double consensus_disagreement(const World& w, const Topology& topo,
                              const decision::DecisionOutput& steering, const Scenario& s) {
  const auto& live = topo.live_ids();
  if (steering.slots.size() != live.size() || live.empty()) return 0.0;
  const Vec2 target = w.vehicles()[0].pose.position();
  const double b = s.controller.lookahead_m, R = s.capture.radius_m;
  // True error state of every vehicle with a slot, by vehicle index: on the stack for a
  // usual team (xhat is read only where `has` is set, so only `has` is reset).
  const std::size_t nv = w.vehicles().size();
  constexpr std::size_t kOnStack = 16;
  Vec2 xhat_stack[kOnStack];
  char has_stack[kOnStack];
  std::vector<Vec2> xhat_heap;
  std::vector<char> has_heap;
  Vec2* xhat = xhat_stack;
  char* has = has_stack;
  if (nv > kOnStack) {
    xhat_heap.resize(nv);
    has_heap.resize(nv);
    xhat = xhat_heap.data();
    has = has_heap.data();
  }
  std::fill(has, has + nv, 0);
  for (const auto& slot : steering.slots) {
    const int idx = w.index_of(slot.id);
    if (idx <= 0) continue;
    const Pose& p = w.vehicles()[idx].pose;
    const CosSin heading =
        w.vehicles()[idx].heading;  // the carried pair, as the hunter's own step uses it
    const Vec2 xi(p.x + b * heading.c, p.y + b * heading.s);
    xhat[idx] = xi - (target + R * slot.dir);
    has[idx] = 1;
  }
  double sum = 0.0;
  for (int i : live) {
    const int ii = w.index_of(i);
    if (!has[ii]) return 0.0;
    Vec2 acc(0, 0);
    for (const Topology::Edge* e : topo.in_edges(i)) {
      const int jj = w.index_of(e->from);
      if (topo.live(e->from) && has[jj]) acc += xhat[ii] - xhat[jj];
    }
    sum += acc.squaredNorm();
  }
  return s.controller.w_p * s.controller.w_p * sum * s.dt_s;
}

void ConsensusMeter::plan(const World& w, const Topology& topo) {
  rows_.clear();
  from_.clear();
  for (int i : topo.live_ids()) {
    Row r;
    r.self = w.index_of(i);
    r.first = from_.size();
    for (const Topology::Edge* e : topo.in_edges(i))
      if (topo.live(e->from)) from_.push_back(w.index_of(e->from));
    r.count = from_.size() - r.first;
    rows_.push_back(r);
  }
  xhat_.assign(w.vehicles().size(), Vec2(0, 0));
  has_.assign(w.vehicles().size(), 0);
  planned_ = true;
}

double ConsensusMeter::operator()(const World& w, const Topology& topo,
                                  const decision::DecisionOutput& steering, const Scenario& s) {
  const auto& live = topo.live_ids();
  if (steering.slots.size() != live.size() || live.empty()) return 0.0;
  if (!planned_) plan(w, topo);
  const Vec2 target = w.vehicles()[0].pose.position();
  const double b = s.controller.lookahead_m, R = s.capture.radius_m;
  std::fill(has_.begin(), has_.end(), 0);
  for (const auto& slot : steering.slots) {
    const int idx = w.index_of(slot.id);
    if (idx <= 0) continue;
    const Pose& p = w.vehicles()[idx].pose;
    const CosSin heading = w.vehicles()[idx].heading;
    const Vec2 xi(p.x + b * heading.c, p.y + b * heading.s);
    xhat_[idx] = xi - (target + R * slot.dir);
    has_[idx] = 1;
  }
  double sum = 0.0;
  for (const Row& r : rows_) {
    if (!has_[r.self]) return 0.0;
    Vec2 acc(0, 0);
    for (std::size_t n = r.first; n < r.first + r.count; ++n) {
      const int jj = from_[n];
      if (has_[jj]) acc += xhat_[r.self] - xhat_[jj];
    }
    sum += acc.squaredNorm();
  }
  return s.controller.w_p * s.controller.w_p * sum * s.dt_s;
}

void TickHasher::add(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  add(static_cast<std::int64_t>(bits));
}

void TickHasher::add(std::int64_t v) {
  auto u = static_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) {
    h_ = (h_ ^ (u & 0xff)) * 0x100000001b3ULL;
    u >>= 8;
  }
}

std::uint64_t TickHasher::of_tick(std::int64_t k, const std::vector<world::Vehicle>& vs,
                                  const std::vector<const WheelCommand*>& cmds) {
  TickHasher h;
  h.add(k);
  for (std::size_t i = 0; i < vs.size(); ++i) {
    h.add(vs[i].pose.x);
    h.add(vs[i].pose.y);
    h.add(vs[i].pose.theta);
    h.add(vs[i].heading.c);  // carried state too (MODEL-CHOICES.md, heading direction)
    h.add(vs[i].heading.s);
    if (i < cmds.size() && cmds[i]) {
      h.add(cmds[i]->v_r_mps);
      h.add(cmds[i]->v_l_mps);
    }
  }
  return h.value();
}

Referee::Referee(const Scenario& s, std::ostream* csv)
    : s_(s), world_(s_), topo_(s_), tracker_(s_) {
  if (csv) csv_.emplace(*csv);
}

// The world's live flags and the topology's follow the same kills and revives.
void Referee::apply(const EventSpec& e, std::int64_t k) {
  topo_.apply(e, k);
  consensus_.reset();
  world_.apply_event(e);
}

void Referee::rows(std::int64_t k, const std::vector<const WheelCommand*>* cmd,
                   decision::Stage stage) {
  if (!csv_) return;
  const auto& vs = world_.vehicles();
  const double t = static_cast<double>(k) * s_.dt_s;
  for (std::size_t i = 0; i < vs.size(); ++i)
    csv_->row(k, t, vs[i].id, vs[i].pose, cmd ? (*cmd)[i] : nullptr,
              i == 0 ? "" : decision::to_string(stage));
}

void Referee::end(std::int64_t k, decision::Stage stage, bool interrupted) {
  rows(k, nullptr, stage);
  if (interrupted && !tracker_.done()) {
    tracker_.outcome().interrupted = true;
    tracker_.outcome().end_tick = k;
  }
}

void Referee::commit(std::int64_t k, const std::vector<const WheelCommand*>& cmd,
                     const decision::DecisionOutput& steering) {
  // The hunters' commands in vehicle order: the order the control effort is summed in.
  hunter_cmds_.clear();
  const auto& vs = world_.vehicles();
  for (std::size_t i = 1; i < vs.size(); ++i)
    if (vs[i].live && cmd[i]) hunter_cmds_.push_back(*cmd[i]);  // as topo_.live (apply())
  tracker_.add_commands(hunter_cmds_, static_cast<int>(steering.stage));
  tracker_.add_disagreement(consensus_(world_, topo_, steering, s_));
  rows(k, &cmd, steering.stage);
}

const world::Outcome& Referee::finish() {
  std::vector<int> lost;
  for (int id : topo_.ids())
    if (!topo_.live(id) || topo_.is_cut(id)) lost.push_back(id);
  tracker_.finish(world_, lost);
  if (csv_) csv_->flush();
  return tracker_.outcome();
}

}  // namespace corral::eval
