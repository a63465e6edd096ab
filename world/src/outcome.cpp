// SPDX-License-Identifier: Apache-2.0
#include "corral/world/outcome.h"

#include <algorithm>
#include <cmath>

#include "corral/common/heading.h"
#include "corral/common/length_bound.h"

namespace corral::world {

double largest_angular_gap(const Vec2& centre, const std::vector<Vec2>& points) {
  std::vector<double> a;
  a.reserve(points.size());
  for (const auto& p : points) a.push_back(std::atan2(p.y() - centre.y(), p.x() - centre.x()));
  if (a.empty()) return 2.0 * kPi;
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2.0 * kPi - a.back();
  for (std::size_t k = 1; k < a.size(); ++k) gap = std::max(gap, a[k] - a[k - 1]);
  return gap;
}

bool capture_condition(const Vec2& target, const std::vector<Vec2>& hunters, double radius_m,
                       double tolerance_m) {
  if (hunters.size() < 3) return false;
  for (const auto& h : hunters) {
    const double d = (h - target).norm();
    if (d < radius_m - tolerance_m || d > radius_m + tolerance_m) return false;
  }
  return largest_angular_gap(target, hunters) < kPi;
}

OutcomeTracker::OutcomeTracker(const Scenario& s)
    : s_(s),
      hold_ticks_(std::max<std::int64_t>(1, ticks(s.capture.hold_s, s.dt_s))),
      last_tick_(ticks(s.duration_s, s.dt_s)) {
  for (const auto& h : s.hunters) out_.path_length_m[h.id] = 0.0;
  path_m_.assign(s.hunters.size() + 1, 0.0);
  capture_lo_sq_ = sq_at_least(s.capture.radius_m - s.capture.tolerance_m);
  capture_hi_sq_ = sq_at_most(s.capture.radius_m + s.capture.tolerance_m);
}

bool OutcomeTracker::capture_now(const Vec2& target, const std::vector<Vec2>& hunters) const {
  // capture_condition() with its distance band tested on squared distances.
  if (hunters.size() < 3) return false;
  for (const auto& h : hunters) {
    const double q = (h - target).squaredNorm();
    if (q < capture_lo_sq_ || q > capture_hi_sq_) return false;
  }
  return largest_angular_gap(target, hunters) < kPi;
}

bool OutcomeTracker::evaluate(const World& w) {
  const std::int64_t k = w.tick();
  const auto& vs = w.vehicles();
  const std::size_t nv = vs.size();
  const std::size_t no = s_.obstacles.size();
  // Pair slots: hunter x (vehicle or obstacle).
  if (contact_.empty()) contact_.assign(nv * (nv + no), 0);
  // Per vehicle pair, |p_j - p_i| < r_i + r_j as a test on the squared distance
  // (length_bound.h); the radii are the world's, fixed for the run.
  if (contact_sq_.size() != nv * nv) {
    contact_sq_.resize(nv * nv);
    for (std::size_t i = 0; i < nv; ++i)
      for (std::size_t j = 0; j < nv; ++j)
        contact_sq_[i * nv + j] = sq_at_least(vs[i].radius_m + vs[j].radius_m);
  }

  if (!out_.first_sighting_tick && w.target_sighted()) out_.first_sighting_tick = k;

  // Path length: distance moved from the tick before.
  if (k > 0)
    for (std::size_t i = 1; i < nv; ++i)
      path_m_[i] += (vs[i].pose.position() - vs[i].prev.position()).norm();

  // Collisions: a hunter's body overlapping an obstacle, another hunter (killed ones
  // included) or the target; an event is a pair entering contact.
  centres_.resize(no);
  for (std::size_t o = 0; o < no; ++o) centres_[o] = w.obstacle_center(o, k);
  for (std::size_t i = 1; i < nv; ++i) {
    const Vec2 p = vs[i].pose.position();
    const auto pair = [&](std::size_t j) {
      const bool touch =
          (vs[j].pose.position() - p).squaredNorm() < contact_sq_[i * nv + j];  // norm < r_i + r_j
      char& c = contact_[i * (nv + no) + j];
      if (touch && !c) {
        ++out_.collisions;
        out_.collision_events.push_back({k, vs[i].id, vs[j].id, false});
      }
      c = touch;
    };
    // The target, then the hunters after i: each hunter pair once, the target always.
    pair(0);
    for (std::size_t j = i + 1; j < nv; ++j) pair(j);
    for (std::size_t o = 0; o < no; ++o) {
      const double d = (centres_[o] - p).norm();
      const double clearance = d - s_.obstacles[o].radius_m - vs[i].radius_m;
      if (!out_.min_clearance_m || clearance < *out_.min_clearance_m)
        out_.min_clearance_m = clearance;
      const bool touch = clearance < 0.0;
      char& c = contact_[i * (nv + no) + nv + o];
      if (touch && !c) {
        ++out_.collisions;
        out_.collision_events.push_back({k, vs[i].id, static_cast<int>(o), true});
      }
      c = touch;
    }
  }

  // Capture condition over live hunters.
  scratch_.clear();
  for (std::size_t i = 1; i < nv; ++i)
    if (vs[i].live) scratch_.push_back(vs[i].pose.position());
  const bool cond = capture_now(vs[0].pose.position(), scratch_);
  held_ = cond ? held_ + 1 : 0;
  if (held_ >= hold_ticks_) {
    out_.captured = true;
    out_.capture_tick = k - held_ + 1;
    out_.end_tick = k;
    done_ = true;
  } else if (k >= last_tick_) {
    out_.end_tick = k;
    done_ = true;
  }
  return done_;
}

void OutcomeTracker::add_commands(const std::vector<WheelCommand>& hunter_cmds, int stage) {
  for (const auto& c : hunter_cmds) out_.control_effort += c.u.squaredNorm() * s_.dt_s;
  // Counted in ticks and multiplied, so the time is k dt exactly (section 0). Ticks 0 ..
  // k_end - 1 each count to the stage that steered them; the final tick k_end, whose
  // commands are never made, to none: the three sum to k_end dt (docs/RECORDING.md).
  if (stage >= 0 && stage < 3)
    out_.stage_time_s[stage] = static_cast<double>(++stage_ticks_[stage]) * s_.dt_s;
}

void OutcomeTracker::finish(const World& w, const std::vector<int>& lost) {
  out_.lost = lost;
  for (std::size_t i = 1; i < w.vehicles().size() && i < path_m_.size(); ++i)
    out_.path_length_m[w.vehicles()[i].id] = path_m_[i];
}

}  // namespace corral::world
