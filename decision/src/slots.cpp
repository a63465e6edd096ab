// SPDX-License-Identifier: Apache-2.0
#include "corral/decision/slots.h"

#include <algorithm>
#include <cmath>

#include "corral/common/length_bound.h"

namespace corral::decision {

namespace {
constexpr double kStepRad = 5.0 * kPi / 180.0;  // offset search step (section 3)
constexpr int kMaxSteps = 36;                   // +-36 steps of 5 degrees
constexpr int kCandidates = 1 + 2 * kMaxSteps;  // the best fit, then +1, -1, ..., +36, -36
}  // namespace

SlotPlanner::SlotPlanner(const Scenario& s) : s_(s) {
  keep_m_.reserve(s_.obstacles.size());
  for (const auto& o : s_.obstacles) {
    keep_m_.push_back(o.radius_m + s_.vehicle.radius_m + s_.controller.delta_m +
                      s_.controller.k_eta_m);
    keep_sq_.push_back(sq_at_least(keep_m_.back()));  // |p - c| < keep  <=>  squared < this
  }
  centre_.resize(s_.obstacles.size());
  forget_candidates();
}

std::vector<int> SlotPlanner::members() const {
  return members_;
}

std::vector<Slot> SlotPlanner::slots() const {
  return slots_;
}

void SlotPlanner::set_offset(double offset, const Vec2* dirs) {
  // The search settles on the same offset tick after tick; the slots are a function of
  // (offset, order) only, so they are kept (the same bits, the sign of zero included).
  if (slots_valid_ && offset == offset_ && std::signbit(offset) == std::signbit(offset_)) return;
  offset_ = offset;
  slots_valid_ = true;
  slots_.clear();
  const std::size_t n = order_.size();
  for (std::size_t q = 0; q < n; ++q) {
    const double raw = offset_ + 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n);
    const double phi = wrap_angle(raw);  // raw itself (the same bits) when within (-pi, pi]
    // A candidate's direction is slot_direction(raw): the same value when phi is raw.
    const bool same = dirs && phi == raw && std::signbit(phi) == std::signbit(raw);
    slots_.push_back({order_[q], phi, same ? dirs[q] : slot_direction(phi)});
  }
  std::sort(slots_.begin(), slots_.end(), [](const Slot& a, const Slot& b) { return a.id < b.id; });
}

bool SlotPlanner::clears(const Vec2& target, double phi, std::int64_t k) const {
  const double R = s_.capture.radius_m;
  return point_clear(target + R * slot_direction(phi), k);
}

bool SlotPlanner::point_clear(const Vec2& p, std::int64_t k) const {
  const double t = static_cast<double>(k) * s_.dt_s;
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
    const auto& o = s_.obstacles[i];
    const Vec2 c(o.center.x() + t * o.velocity_mps.x(), o.center.y() + t * o.velocity_mps.y());
    if ((p - c).squaredNorm() < keep_sq_[i]) return false;
  }
  return true;
}

void SlotPlanner::obstacles_at(std::int64_t k) {
  if (centre_tick_ == k) return;
  // The same expression as point_clear, once per tick instead of once per point.
  const double t = static_cast<double>(k) * s_.dt_s;
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
    const auto& o = s_.obstacles[i];
    centre_[i] = Vec2(o.center.x() + t * o.velocity_mps.x(), o.center.y() + t * o.velocity_mps.y());
  }
  centre_tick_ = k;
}

void SlotPlanner::forget_candidates() {
  slots_valid_ = false;
  cand_ready_.assign(kCandidates, 0);
  cand_dir_.resize(static_cast<std::size_t>(kCandidates) * order_.size());
}

double SlotPlanner::candidate_offset(int c) const {
  // Candidate 0 is the best fit; 2m - 1 and 2m are m steps up and down (section 3 order).
  if (c == 0) return best_fit_;
  const int m = (c + 1) / 2;
  const int sign = (c % 2 == 1) ? +1 : -1;
  return wrap_angle(best_fit_ + sign * m * kStepRad);
}

void SlotPlanner::fill_candidate(int c, Vec2* dirs) {
  const std::size_t n = order_.size();
  const double off = candidate_offset(c);
  for (std::size_t q = 0; q < n; ++q)
    dirs[q] = slot_direction(off + 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n));
  cand_ready_[c] = 1;
}

const Vec2* SlotPlanner::candidate_dirs(int c) {
  Vec2* dirs = cand_dir_.data() + static_cast<std::size_t>(c) * order_.size();
  if (!cand_ready_[c]) fill_candidate(c, dirs);
  return dirs;
}

void SlotPlanner::search_offset(const Vec2& target, std::int64_t k) {
  // The best fit first, then +1, -1, +2, -2, ... steps of 5 degrees up to +-36; none
  // clears: the best fit stays.
  obstacles_at(k);
  const std::size_t n = order_.size(), no = centre_.size();
  const double R = s_.capture.radius_m;
  // A candidate clears when none of its (slot, obstacle) pairs blocks: an AND of
  // independent checks, so their order only decides how soon a blocked candidate is
  // rejected. Near an obstacle most candidates are blocked, and turning the offset by one
  // step moves every point by 5 degrees, so the pair that blocked the previous candidate
  // on the same side of the best fit is tried first.
  struct Blocker {
    std::size_t slot = 0, obstacle = 0;
    bool known = false;
  } hint[2];
  for (int c = 0; c < kCandidates; ++c) {
    const Vec2* dirs = candidate_dirs(c);
    const auto blocked = [&](std::size_t q, std::size_t i) {
      const Vec2 p = target + R * dirs[q];
      return (p - centre_[i]).squaredNorm() < keep_sq_[i];
    };
    Blocker& h = hint[c % 2];
    bool clear = !(h.known && blocked(h.slot, h.obstacle));
    for (std::size_t q = 0; clear && q < n; ++q) {
      for (std::size_t i = 0; i < no; ++i) {
        if (blocked(q, i)) {
          h = {q, i, true};
          clear = false;
          break;
        }
      }
    }
    if (clear) {
      set_offset(candidate_offset(c), dirs);
      return;
    }
  }
  set_offset(best_fit_, candidate_dirs(0));
}

void SlotPlanner::assign(const Vec2& target, const std::vector<SlotHunter>& hunters,
                         std::int64_t k) {
  struct Entry {
    int id;
    bool known;
    double bearing;
  };
  std::vector<Entry> e;
  e.reserve(hunters.size());
  for (const auto& h : hunters)
    e.push_back(
        {h.id, h.known,
         h.known ? std::atan2(h.position.y() - target.y(), h.position.x() - target.x()) : 0.0});
  // By bearing in (-pi, pi], ties by id; hunters with no state yet last, by id.
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    if (a.known != b.known) return a.known;
    if (a.known && a.bearing != b.bearing) return a.bearing < b.bearing;
    return a.id < b.id;
  });
  order_.clear();
  for (const auto& x : e) order_.push_back(x.id);
  members_ = order_;
  std::sort(members_.begin(), members_.end());
  const std::size_t n = e.size();
  // Circular mean of bearing - 2 pi q / n over the hunters with a known bearing.
  double sx = 0.0, sy = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    if (!e[q].known) continue;
    const double a = e[q].bearing - 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n);
    sx += std::cos(a);
    sy += std::sin(a);
  }
  best_fit_ = (sx == 0.0 && sy == 0.0) ? 0.0 : std::atan2(sy, sx);
  forget_candidates();  // new order and best fit: new candidates
  search_offset(target, k);
}

void SlotPlanner::recheck(const Vec2& target, std::int64_t k) {
  if (order_.empty()) return;
  const double R = s_.capture.radius_m;
  obstacles_at(k);
  for (const Slot& sl : slots_) {
    const Vec2 p = target + R * sl.dir;
    for (std::size_t i = 0; i < centre_.size(); ++i) {
      if ((p - centre_[i]).squaredNorm() < keep_sq_[i]) {
        search_offset(target, k);  // one no longer clears
        return;
      }
    }
  }
}

}  // namespace corral::decision
