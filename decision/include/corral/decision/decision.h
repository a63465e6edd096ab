// SPDX-License-Identifier: Apache-2.0
/// @file decision.h
/// The decision: stage, strengths and slots for every tick (docs/MODEL.md §3).
/// Pure: the oracle and the decision process call the same `step`.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "corral/common/id_index.h"
#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/decision/fuzzy.h"
#include "corral/decision/slots.h"

namespace corral::decision {

/// What the decision publishes at tick k (it steers tick k+1), with its explanation.
struct DecisionOutput {
  std::int64_t tick = -1;  ///< -1: no output yet (search, no slots)
  Stage stage = Stage::search;
  std::array<double, kStageCount> strength{0, 0, 0};
  std::array<int, kStageCount> strongest_rule{-1, -1, -1};
  std::vector<int> ids;            ///< live hunters, id order
  std::vector<double> distance_m;  ///< L_im per hunter (inf: no estimate)
  std::vector<Memberships> mu;     ///< memberships per hunter
  std::vector<Slot> slots;         ///< in hunt: one per live hunter, by id
  std::optional<TargetEstimate> team_estimate;

  /// The slot angle of a hunter, if it has one.
  std::optional<double> slot_of(int id) const {
    for (const auto& s : slots)
      if (s.id == id) return s.phi_rad;
    return std::nullopt;
  }
  /// The slot of a hunter, or null.
  const Slot* find_slot(int id) const {
    for (const auto& s : slots)
      if (s.id == id) return &s;
    return nullptr;
  }
};

class Decision {
 public:
  explicit Decision(const Scenario& s);

  /// A hunter's shared state, as sent at its tick (the d_dec delay is applied in step).
  void receive(const SharedState& st) { receive_at(slot_index(st.id), st); }
  /// The same for a caller that knows the hunter's slot: its place among the hunter ids
  /// in ascending order (decision::Link's), -1 for none.
  void receive_at(int slot, const SharedState& st);
  /// Forgets everything of a hunter (kill).
  void forget(int id);

  /// Tick k (section 8 step 3): for each live hunter the newest state sent at or before
  /// k - d_dec; returns the stage and slots of tick k.
  const DecisionOutput& step(std::int64_t k, const std::vector<int>& live_ids);

  /// The output of the last step (tick -1 before the first).
  const DecisionOutput& last() const { return out_; }
  /// Ticks of the hunters -> decision link.
  std::int64_t delay_ticks() const { return d_dec_; }

 private:
  Scenario s_;
  RuleTable table_;
  std::int64_t d_dec_;
  std::vector<int> ids_;  // all hunter ids, id order
  IdIndex index_of_;      // id -> slot in ids_, -1 when none
  /// What the decision reads of a shared state (section 3: the reported position and
  /// target estimate), held without std::optional so that queueing and taking it are
  /// plain copies (they run for every hunter and tick).
  struct Reported {
    std::int64_t tick = 0;
    Vec2 position{0, 0};
    bool valid = false;         // false: no state of this hunter yet
    bool has_estimate = false;  // false: `estimate` is unset
    TargetEstimate estimate;
  };
  /// States in flight on one hunter's link, oldest first: a ring that doubles when full,
  /// so a steady run neither allocates nor shifts states (it holds one or two).
  class Pending {
   public:
    bool empty() const { return size_ == 0; }
    const Reported& front() const { return buf_[head_]; }
    void pop() {
      head_ = (head_ + 1) & (buf_.size() - 1);
      --size_;
    }
    void push(const Reported& r);
    void clear() { head_ = size_ = 0; }

   private:
    std::vector<Reported> buf_;  // size 0 or a power of two
    std::size_t head_ = 0, size_ = 0;
  };
  std::vector<Pending> pending_;   // by hunter slot
  std::vector<Reported> current_;  // newest usable (valid: one is)
  SlotPlanner planner_;
  DecisionOutput out_;
  std::vector<SlotHunter> hunters_scratch_;
  Evaluation ev_;
  int slot_index(int id) const;
};

}  // namespace corral::decision
