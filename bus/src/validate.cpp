// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace corral::bus {

const char* to_string(Drop d) {
  switch (d) {
    case Drop::ok: return "ok";
    case Drop::non_finite: return "non_finite";
    case Drop::unknown_id: return "unknown_id";
    case Drop::wrong_sender: return "wrong_sender";
    case Drop::bad_tick: return "bad_tick";
    case Drop::old_tick: return "old_tick";
    case Drop::out_of_range: return "out_of_range";
    case Drop::malformed: return "malformed";
  }
  return "?";
}

SampleRules::SampleRules(const Scenario& s) {
  hunters_ = s.hunter_ids();
  std::sort(hunters_.begin(), hunters_.end());
  max_tick_ = ticks(s.duration_s, s.dt_s) + 1;
  obstacles_ = static_cast<int>(s.obstacles.size());
  // Bounds are generous on purpose: they reject what no run of this scenario can
  // produce (a pose a kilometre off, a speed of Mach 3), never a legitimate sample,
  // which would stall a lockstep run. Noise adds Gaussian tails: 1000 sigma.
  double speed = s.vehicle.max_wheel_speed_mps + s.target.speed_mps;
  for (const auto& o : s.obstacles) speed = std::max(speed, o.velocity_mps.norm());
  const double dt = s.dt_s > 0 ? s.dt_s : 1.0;
  const double noise = s.noise.position_m + s.noise.sighting_m + s.noise.wheel_mps;
  max_speed_ = 10.0 * speed + 1000.0 * noise / dt + 10.0;
  double extent = 0;
  for (const Vec2& c : {s.arena.min, s.arena.max})
    extent = std::max({extent, std::fabs(c.x()), std::fabs(c.y())});
  for (const auto& o : s.obstacles)
    extent = std::max({extent, std::fabs(o.center.x()), std::fabs(o.center.y())});
  const double duration = std::isfinite(s.duration_s) ? s.duration_s : 0.0;
  max_coord_ = extent + 10.0 * speed * duration + 1000.0 * noise + 100.0;
  max_radius_ = s.vehicle.radius_m;
  for (const auto& o : s.obstacles) max_radius_ = std::max(max_radius_, o.radius_m);
  max_radius_ = 10.0 * max_radius_ + 1.0;
}

bool SampleRules::is_hunter(int id) const {
  return std::binary_search(hunters_.begin(), hunters_.end(), id);
}

bool SampleRules::pose_ok(const Pose& p) const {
  return std::fabs(p.x) <= max_coord_ && std::fabs(p.y) <= max_coord_ &&
         std::fabs(p.theta) <= 8.0 * kPi;
}

bool SampleRules::vec_ok(const Vec2& v, double bound) const {
  return std::fabs(v.x()) <= bound && std::fabs(v.y()) <= bound;
}

bool SampleRules::heading_matches(double theta, const CosSin& h) {
  // The carried pair drifts from libm's cos and sin of theta by rounding only (at most
  // about 1e-16 a tick: 1.1e-10 after 10^6 ticks of one constant turn, kinematics_test);
  // 1e-6 leaves the longest run (3600 s at dt = 0.001) room and still refuses a pair that
  // belongs to another heading.
  constexpr double kTolerance = 1e-6;
  const CosSin ref = cos_sin(theta);
  return std::fabs(h.c - ref.c) <= kTolerance && std::fabs(h.s - ref.s) <= kTolerance;
}

Drop SampleRules::tick_ok(std::int64_t k) const {
  return k < 0 || k > max_tick_ ? Drop::bad_tick : Drop::ok;
}

namespace {
bool finite(double x) {
  return std::isfinite(x);
}
bool finite(const Vec2& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}
bool finite(const Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}
}  // namespace

Drop SampleRules::observation(const Observation& o, int topic_id) const {
  if (!is_vehicle(o.id)) return Drop::unknown_id;
  if (o.id != topic_id) return Drop::wrong_sender;
  if (Drop d = tick_ok(o.tick); d != Drop::ok) return d;
  if (!finite(o.pose) || !finite(o.velocity_mps) || !finite(o.heading.c) || !finite(o.heading.s))
    return Drop::non_finite;
  if (!pose_ok(o.pose) || !vec_ok(o.velocity_mps, max_speed_)) return Drop::out_of_range;
  if (!heading_matches(o.pose.theta, o.heading)) return Drop::malformed;
  if (o.target) {
    if (!finite(o.target->position) || !finite(o.target->velocity_mps)) return Drop::non_finite;
    if (!vec_ok(o.target->position, max_coord_) || !vec_ok(o.target->velocity_mps, max_speed_))
      return Drop::out_of_range;
  }
  int last_index = -1;
  for (const auto& ob : o.obstacles) {
    if (ob.index < 0 || ob.index >= obstacles_) return Drop::unknown_id;
    if (ob.index <= last_index) return Drop::malformed;  // scenario order, each once
    last_index = ob.index;
    if (!finite(ob.center) || !finite(ob.radius_m) || !finite(ob.velocity_mps))
      return Drop::non_finite;
    if (!vec_ok(ob.center, max_coord_) || !vec_ok(ob.velocity_mps, max_speed_) ||
        !(ob.radius_m > 0) || ob.radius_m > max_radius_)
      return Drop::out_of_range;
  }
  int last_id = -1;
  for (const auto& v : o.vehicles) {
    if (!is_vehicle(v.id)) return Drop::unknown_id;
    if (v.id == o.id || v.id <= last_id) return Drop::malformed;  // id order, never itself
    last_id = v.id;
    if (!finite(v.pose) || !finite(v.radius_m)) return Drop::non_finite;
    if (!pose_ok(v.pose) || !(v.radius_m > 0) || v.radius_m > max_radius_)
      return Drop::out_of_range;
  }
  return Drop::ok;
}

Drop SampleRules::command(const WheelCommand& c, int topic_id) const {
  if (!is_vehicle(c.id)) return Drop::unknown_id;
  if (c.id != topic_id) return Drop::wrong_sender;
  if (Drop d = tick_ok(c.tick); d != Drop::ok) return d;
  if (!finite(c.v_r_mps) || !finite(c.v_l_mps) || !finite(c.u)) return Drop::non_finite;
  if (std::fabs(c.v_r_mps) > max_speed_ || std::fabs(c.v_l_mps) > max_speed_ ||
      !vec_ok(c.u, max_speed_))
    return Drop::out_of_range;
  return Drop::ok;
}

Drop SampleRules::state(const SharedState& st, int topic_id) const {
  if (!is_hunter(st.id)) return Drop::unknown_id;
  if (st.id != topic_id) return Drop::wrong_sender;
  if (Drop d = tick_ok(st.tick); d != Drop::ok) return d;
  if (!finite(st.pose)) return Drop::non_finite;
  if (!pose_ok(st.pose)) return Drop::out_of_range;
  if (st.estimate) {
    const auto& e = *st.estimate;
    if (!finite(e.position) || !finite(e.velocity_mps)) return Drop::non_finite;
    if (!is_hunter(e.origin_id)) return Drop::unknown_id;
    if (e.source_tick < 0 || e.source_tick > st.tick) return Drop::bad_tick;
    if (!vec_ok(e.position, max_coord_) || !vec_ok(e.velocity_mps, max_speed_))
      return Drop::out_of_range;
  }
  if (st.xhat) {
    if (!finite(*st.xhat)) return Drop::non_finite;
    if (!vec_ok(*st.xhat, 2.0 * max_coord_ + 100.0)) return Drop::out_of_range;
  }
  // The coverage map: at most 64 words (a 64 x 64 grid), an epoch a run can reach (one
  // per tick at most).
  if (st.cover.words.size() > 64) return Drop::malformed;
  if (st.cover.epoch < 0 || st.cover.epoch > max_tick_ + 1) return Drop::out_of_range;
  return Drop::ok;
}

Drop SampleRules::decision(const decision::DecisionOutput& d, int raw_stage) const {
  if (raw_stage < 0 || raw_stage > 2) return Drop::malformed;
  if (Drop t = tick_ok(d.tick); t != Drop::ok) return t;
  for (double s : d.strength) {
    if (!finite(s)) return Drop::non_finite;
    if (s < 0.0 || s > 1.0) return Drop::out_of_range;
  }
  if (d.distance_m.size() != d.ids.size() || d.mu.size() != d.ids.size()) return Drop::malformed;
  int last = 0;
  for (std::size_t i = 0; i < d.ids.size(); ++i) {
    if (!is_hunter(d.ids[i])) return Drop::unknown_id;
    if (d.ids[i] <= last) return Drop::malformed;  // id order, each once
    last = d.ids[i];
    const double L = d.distance_m[i];
    if (std::isnan(L) || L < 0.0) return Drop::non_finite;  // +inf: no estimate (allowed)
    for (double m : d.mu[i]) {
      if (!finite(m)) return Drop::non_finite;
      if (m < 0.0 || m > 1.0) return Drop::out_of_range;
    }
  }
  last = 0;
  for (const auto& s : d.slots) {
    if (!is_hunter(s.id)) return Drop::unknown_id;
    if (s.id <= last || !std::binary_search(d.ids.begin(), d.ids.end(), s.id))
      return Drop::malformed;
    last = s.id;
    if (!finite(s.phi_rad)) return Drop::non_finite;
    if (std::fabs(s.phi_rad) > 1000.0) return Drop::out_of_range;
  }
  return Drop::ok;
}

bool TickGate::accept(int sender, std::int64_t tick) {
  auto it = last_.find(sender);
  if (it != last_.end() && tick <= it->second) return false;
  last_[sender] = tick;
  return true;
}

void DropCounts::add(const std::string& source, Drop why) {
  if (why == Drop::ok) return;
  auto& a = by_source_[source];  // value-initialised: zeros
  ++a[static_cast<std::size_t>(why)];
  ++total_;
}

namespace {
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
}  // namespace

std::string DropCounts::json() const {
  std::array<long, kDropKinds> by_reason{};
  std::string src = "{";
  bool first_src = true;
  for (const auto& [name, a] : by_source_) {
    src += (first_src ? "" : ",") + quoted(name) + ":{";
    first_src = false;
    bool first = true;
    for (int i = 1; i < kDropKinds; ++i) {
      by_reason[static_cast<std::size_t>(i)] += a[static_cast<std::size_t>(i)];
      if (!a[static_cast<std::size_t>(i)]) continue;
      src += (first ? "" : ",") + quoted(to_string(static_cast<Drop>(i))) + ":" +
             std::to_string(a[static_cast<std::size_t>(i)]);
      first = false;
    }
    src += "}";
  }
  src += "}";
  std::string reasons = "{";
  bool first = true;
  for (int i = 1; i < kDropKinds; ++i) {
    if (!by_reason[static_cast<std::size_t>(i)]) continue;
    reasons += (first ? "" : ",") + quoted(to_string(static_cast<Drop>(i))) + ":" +
               std::to_string(by_reason[static_cast<std::size_t>(i)]);
    first = false;
  }
  reasons += "}";
  return "{\"total\":" + std::to_string(total_) + ",\"by_reason\":" + reasons +
         ",\"by_source\":" + src + "}";
}

}  // namespace corral::bus
