// SPDX-License-Identifier: Apache-2.0
#include "corral/decision/slots.h"

#include <algorithm>
#include <cmath>

namespace corral::decision {

namespace {
constexpr double kStepRad = 5.0 * kPi / 180.0;  // offset search step (section 3)
constexpr int kMaxSteps = 36;                    // +-36 steps of 5 degrees
}  // namespace

SlotPlanner::SlotPlanner(const Scenario& s) : s_(s) {}

std::vector<int> SlotPlanner::members() const { return members_; }

std::vector<Slot> SlotPlanner::slots() const { return slots_; }

void SlotPlanner::set_offset(double offset) {
  offset_ = offset;
  slots_.clear();
  const std::size_t n = order_.size();
  for (std::size_t q = 0; q < n; ++q) {
    const double phi = wrap_angle(offset_ + 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n));
    slots_.push_back({order_[q], phi, slot_direction(phi)});
  }
  std::sort(slots_.begin(), slots_.end(), [](const Slot& a, const Slot& b) { return a.id < b.id; });
}

bool SlotPlanner::clears(const Vec2& target, double phi, std::int64_t k) const {
  const double R = s_.capture.radius_m;
  return point_clear(target + R * slot_direction(phi), k);
}

bool SlotPlanner::point_clear(const Vec2& p, std::int64_t k) const {
  const double t = static_cast<double>(k) * s_.dt_s;
  for (const auto& o : s_.obstacles) {
    const Vec2 c(o.center.x() + t * o.velocity_mps.x(), o.center.y() + t * o.velocity_mps.y());
    const double keep = o.radius_m + s_.vehicle.radius_m + s_.controller.delta_m + s_.controller.k_eta_m;
    if ((p - c).norm() < keep) return false;
  }
  return true;
}

bool SlotPlanner::all_clear(const Vec2& target, double offset, std::int64_t k) const {
  const std::size_t n = order_.size();
  for (std::size_t q = 0; q < n; ++q)
    if (!clears(target, offset + 2.0 * kPi * static_cast<double>(q) / static_cast<double>(n), k)) return false;
  return true;
}

void SlotPlanner::search_offset(const Vec2& target, std::int64_t k) {
  // The best fit first, then +1, -1, +2, -2, ... steps of 5 degrees up to +-36; none
  // clears: the best fit stays.
  if (!all_clear(target, best_fit_, k)) {
    for (int m = 1; m <= kMaxSteps; ++m) {
      for (int sign : {+1, -1}) {
        const double off = wrap_angle(best_fit_ + sign * m * kStepRad);
        if (all_clear(target, off, k)) {
          set_offset(off);
          return;
        }
      }
    }
  }
  set_offset(best_fit_);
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
    e.push_back({h.id, h.known,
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
  search_offset(target, k);
}

void SlotPlanner::recheck(const Vec2& target, std::int64_t k) {
  if (order_.empty()) return;
  const double R = s_.capture.radius_m;
  bool clear = true;
  for (const Slot& sl : slots_) clear = clear && point_clear(target + R * sl.dir, k);
  if (clear) return;
  search_offset(target, k);
}

}  // namespace corral::decision
