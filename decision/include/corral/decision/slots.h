// SPDX-License-Identifier: Apache-2.0
/// @file slots.h
/// Slot assignment around the target (docs/MODEL.md §3, "Slots").
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/common/types.h"

namespace corral::decision {

struct Slot {
  int id = 0;
  double phi_rad = 0.0;  ///< slot angle around the target
  Vec2 dir{1, 0};        ///< slot_direction(phi_rad)
};

/// [cos phi, sin phi] of a slot angle: the one place it is computed, so that every
/// process that receives phi gets the same bits.
inline Vec2 slot_direction(double phi_rad) {
  return Vec2(std::cos(phi_rad), std::sin(phi_rad));
}

/// One hunter's place in the assignment: its id and its reported position.
struct SlotHunter {
  int id = 0;
  bool known = false;  ///< false: no state yet (ordered last, by id)
  Vec2 position{0, 0};
};

/// Keeps the assignment between ticks: the order of hunters around the target and the
/// best-fit offset, and the offset actually used after the obstacle search.
class SlotPlanner {
 public:
  explicit SlotPlanner(const Scenario& s);

  /// Orders `hunters` by bearing around `target` (ties by id), fits the offset (circular
  /// mean of bearing - 2 pi q / n) and runs the obstacle search at tick k.
  void assign(const Vec2& target, const std::vector<SlotHunter>& hunters, std::int64_t k);

  /// Re-checks the slots at tick k against the obstacles and `target`; re-runs the
  /// offset search (same order, same best fit) when one no longer clears.
  void recheck(const Vec2& target, std::int64_t k);

  void clear() {
    order_.clear();
    members_.clear();
    forget_candidates();
  }
  bool assigned() const { return !order_.empty(); }
  /// Hunter ids the assignment was made over, sorted.
  std::vector<int> members() const;
  /// True when the assignment was made over exactly `sorted_ids`.
  bool same_members(const std::vector<int>& sorted_ids) const { return members_ == sorted_ids; }
  /// Slots by id.
  std::vector<Slot> slots() const;
  const std::vector<Slot>& slots_ref() const { return slots_; }
  double offset_rad() const { return offset_; }
  double best_fit_rad() const { return best_fit_; }

  /// True when a slot point at `phi` around `target` clears every obstacle at tick k:
  /// farther than R_o + R_u + delta + k_eta from its centre.
  bool clears(const Vec2& target, double phi, std::int64_t k) const;

 private:
  bool point_clear(const Vec2& p, std::int64_t k) const;
  // `dirs`: the directions of the candidate with this offset, by slot order (the same
  // angle expression before wrapping), reused where wrapping leaves an angle unchanged.
  void set_offset(double offset, const Vec2* dirs = nullptr);
  void search_offset(const Vec2& target, std::int64_t k);
  // The search's candidate c (0: the best fit, then +1, -1, +2, ... steps): its offset, and
  // the directions of its n slot points, computed on first use after an assignment.
  double candidate_offset(int c) const;
  const Vec2* candidate_dirs(int c);
  void fill_candidate(int c, Vec2* dirs);
  void forget_candidates();
  // Obstacle centres and keep-out distances at tick k, for the points checked at k.
  void obstacles_at(std::int64_t k);

  Scenario s_;
  std::vector<int> order_;    // ids in slot order q = 0..n-1
  std::vector<int> members_;  // the same ids, sorted
  double best_fit_ = 0.0;
  double offset_ = 0.0;
  std::vector<Slot> slots_;   // for offset_, by id
  bool slots_valid_ = false;  // slots_ were made for offset_ and the current order_

  // The offset search tries the same candidates tick after tick (best_fit_ and order_ only
  // change on assign), so their slot directions are computed once per assignment.
  std::vector<Vec2> cand_dir_;    // per candidate, n directions
  std::vector<char> cand_ready_;  // per candidate: cand_dir_ filled
  std::vector<double> keep_m_;    // per obstacle: R_o + R_u + delta + k_eta
  std::vector<double> keep_sq_;   // per obstacle: sq_at_least(keep_m_), length_bound.h
  std::vector<Vec2> centre_;      // per obstacle, at centre_tick_
  std::int64_t centre_tick_ = -1;
};

}  // namespace corral::decision
