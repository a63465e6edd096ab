// SPDX-License-Identifier: Apache-2.0
#include "corral/decision/decision.h"

#include <algorithm>

namespace corral::decision {

namespace {

/// a == b for the few ids of a team, inline (std::vector's == calls memcmp).
bool same_ids(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

/// Every run of a batch builds a Decision from the same rule text and hunters, and
/// parsing is a pure function of the two: the last table parsed on this thread is reused.
RuleTable parse_rules(const std::string& text, const std::vector<int>& hunter_ids) {
  struct Last {
    std::string text;
    std::vector<int> ids;
    std::optional<RuleTable> table;
  };
  thread_local Last last;
  if (!last.table || last.text != text || last.ids != hunter_ids) {
    last.table.reset();
    last.table = RuleTable::parse(text, hunter_ids);  // a RuleError leaves nothing cached
    last.text = text;
    last.ids = hunter_ids;
  }
  return *last.table;
}

}  // namespace

Decision::Decision(const Scenario& s)
    : s_(s),
      table_(
          parse_rules(s.decision.rules_text.empty() ? default_rules_text() : s.decision.rules_text,
                      s.hunter_ids())),
      d_dec_(corral::delay_ticks(s.topology.decision_delay_s, s.dt_s)),
      planner_(s) {
  ids_ = s.hunter_ids();
  std::sort(ids_.begin(), ids_.end());
  pending_.resize(ids_.size());
  current_.resize(ids_.size());
  index_of_ = IdIndex(ids_);
}

void Decision::Pending::push(const Reported& r) {
  if (size_ == buf_.size()) {
    std::vector<Reported> grown(std::max<std::size_t>(4, 2 * buf_.size()));
    for (std::size_t i = 0; i < size_; ++i) grown[i] = buf_[(head_ + i) & (buf_.size() - 1)];
    buf_.swap(grown);
    head_ = 0;
  }
  buf_[(head_ + size_) & (buf_.size() - 1)] = r;
  ++size_;
}

int Decision::slot_index(int id) const {
  return index_of_.find(id);
}

void Decision::receive_at(int k, const SharedState& st) {
  if (k < 0) return;
  Reported r;
  r.tick = st.tick;
  r.position = st.pose.position();
  r.valid = true;
  r.has_estimate = st.estimate.has_value();
  if (r.has_estimate) r.estimate = *st.estimate;
  pending_[k].push(r);
}

void Decision::forget(int id) {
  const int k = slot_index(id);
  if (k < 0) return;
  pending_[k].clear();
  current_[k] = Reported{};
}

const DecisionOutput& Decision::step(std::int64_t k, const std::vector<int>& live_ids) {
  const std::int64_t usable = k - d_dec_;
  for (std::size_t h = 0; h < ids_.size(); ++h) {
    Pending& q = pending_[h];
    while (!q.empty() && q.front().tick <= usable) {
      if (!current_[h].valid || q.front().tick > current_[h].tick) current_[h] = q.front();
      q.pop();
    }
  }

  const Stage previous = out_.tick >= 0 ? out_.stage : Stage::search;
  out_.tick = k;
  if (!same_ids(out_.ids, live_ids)) out_.ids = live_ids;  // the same hunters tick after tick
  out_.distance_m.clear();
  out_.mu.clear();
  const TargetEstimate* team = nullptr;  // the newest estimate, copied once below
  for (int id : live_ids) {
    const Reported& cur = current_[slot_index(id)];
    double d = kInf;  // no state or no estimate: "far" (section 3)
    if (cur.valid && cur.has_estimate) {
      d = (cur.position - cur.estimate.position).norm();
      if (!team || newer(cur.estimate, *team)) team = &cur.estimate;
    }
    out_.distance_m.push_back(d);
  }
  if (team)
    out_.team_estimate = *team;
  else
    out_.team_estimate.reset();
  // In a loop of their own, so that the distances' square roots overlap; written in place
  // (a returned array copied in would be read back before its stores land).
  out_.mu.resize(out_.distance_m.size());
  for (std::size_t i = 0; i < out_.mu.size(); ++i)
    fuzzify(s_.decision, out_.distance_m[i], out_.mu[i]);

  table_.evaluate(live_ids, out_.mu, ev_);
  const Evaluation& ev = ev_;
  out_.strength = ev.strength;
  out_.strongest_rule = ev.strongest_rule;
  out_.stage = choose_stage(ev.strength, previous, s_.decision.hunt_hold);

  // Slots are the decision's (one owner): assigned on entering hunt and whenever the set
  // of live hunters changes, re-checked against the obstacles every tick.
  if (out_.stage == Stage::hunt && out_.team_estimate) {
    const Vec2 target = out_.team_estimate->position;
    if (previous != Stage::hunt || !planner_.assigned() || !planner_.same_members(live_ids)) {
      // Where the hunters are, for the assignment only (it is rare).
      std::vector<SlotHunter>& hunters = hunters_scratch_;
      hunters.clear();
      for (int id : live_ids) {
        const Reported& cur = current_[slot_index(id)];
        hunters.push_back({id, cur.valid, cur.valid ? cur.position : Vec2(0, 0)});
      }
      planner_.assign(target, hunters, k);
    } else {
      planner_.recheck(target, k);
    }
    out_.slots = planner_.slots_ref();
  } else {
    planner_.clear();
    out_.slots.clear();
  }
  return out_;
}

}  // namespace corral::decision
