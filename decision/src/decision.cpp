// SPDX-License-Identifier: Apache-2.0
#include "corral/decision/decision.h"

#include <algorithm>

namespace corral::decision {

Decision::Decision(const Scenario& s)
    : s_(s),
      table_(RuleTable::parse(s.decision.rules_text.empty() ? default_rules_text() : s.decision.rules_text,
                              s.hunter_ids())),
      d_dec_(corral::delay_ticks(s.topology.decision_delay_s, s.dt_s)),
      planner_(s) {
  ids_ = s.hunter_ids();
  std::sort(ids_.begin(), ids_.end());
  pending_.resize(ids_.size());
  current_.resize(ids_.size());
}

int Decision::slot_index(int id) const {
  auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  return (it != ids_.end() && *it == id) ? static_cast<int>(it - ids_.begin()) : -1;
}

void Decision::receive(const SharedState& st) {
  const int k = slot_index(st.id);
  if (k < 0) return;
  pending_[k].push_back(st);
}

void Decision::forget(int id) {
  const int k = slot_index(id);
  if (k < 0) return;
  pending_[k].clear();
  current_[k].reset();
}

const DecisionOutput& Decision::step(std::int64_t k, const std::vector<int>& live_ids) {
  const std::int64_t usable = k - d_dec_;
  for (std::size_t h = 0; h < ids_.size(); ++h) {
    auto& q = pending_[h];
    while (!q.empty() && q.front().tick <= usable) {
      if (!current_[h] || q.front().tick > current_[h]->tick) current_[h] = q.front();
      q.pop_front();
    }
  }

  const Stage previous = out_.tick >= 0 ? out_.stage : Stage::search;
  out_.tick = k;
  out_.ids = live_ids;
  out_.distance_m.clear();
  out_.mu.clear();
  out_.team_estimate.reset();
  std::vector<SlotHunter>& hunters = hunters_scratch_;
  hunters.clear();
  for (int id : live_ids) {
    const auto& cur = current_[slot_index(id)];
    double d = kInf;  // no state or no estimate: "far" (section 3)
    if (cur && cur->estimate) {
      d = (cur->pose.position() - cur->estimate->position).norm();
      if (!out_.team_estimate || newer(*cur->estimate, *out_.team_estimate)) out_.team_estimate = cur->estimate;
    }
    out_.distance_m.push_back(d);
    out_.mu.push_back(fuzzify(s_.decision, d));
    hunters.push_back({id, cur.has_value(), cur ? cur->pose.position() : Vec2(0, 0)});
  }

  table_.evaluate(live_ids, out_.mu, ev_);
  const Evaluation& ev = ev_;
  out_.strength = ev.strength;
  out_.strongest_rule = ev.strongest_rule;
  out_.stage = choose_stage(ev.strength, previous, s_.decision.hunt_hold);

  // Slots are the decision's (one owner): assigned on entering hunt and whenever the set
  // of live hunters changes, re-checked against the obstacles every tick.
  if (out_.stage == Stage::hunt && out_.team_estimate) {
    const Vec2 target = out_.team_estimate->position;
    if (previous != Stage::hunt || !planner_.assigned() || !planner_.same_members(live_ids))
      planner_.assign(target, hunters, k);
    else
      planner_.recheck(target, k);
    out_.slots = planner_.slots_ref();
  } else {
    planner_.clear();
    out_.slots.clear();
  }
  return out_;
}

}  // namespace corral::decision
