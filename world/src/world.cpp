// SPDX-License-Identifier: Apache-2.0
#include "corral/world/world.h"

#include <algorithm>
#include <cmath>

#include "corral/common/length_bound.h"
#include "corral/common/rng.h"
#include "corral/world/kinematics.h"

namespace corral::world {

World::World(const Scenario& s) : s_(s) {
  Vehicle t;
  t.id = kTargetId;
  t.pose = s.target.pose;
  t.pose.theta = wrap_angle(t.pose.theta);
  t.prev = t.pose;
  t.heading = cos_sin(t.pose.theta);  // libm once; carried from here (Vehicle::heading)
  t.radius_m = s.vehicle.radius_m;
  vehicles_.push_back(t);
  std::vector<HunterSpec> hs = s.hunters;
  std::sort(hs.begin(), hs.end(),
            [](const HunterSpec& a, const HunterSpec& b) { return a.id < b.id; });
  for (const auto& h : hs) {
    Vehicle v;
    v.id = h.id;
    v.pose = h.pose;
    v.pose.theta = wrap_angle(v.pose.theta);
    v.prev = v.pose;
    v.heading = cos_sin(v.pose.theta);
    v.radius_m = s.vehicle.radius_m;
    vehicles_.push_back(v);
  }
  std::vector<int> ids;
  for (const Vehicle& v : vehicles_) ids.push_back(v.id);
  index_of_ = IdIndex(ids);
  inv_dt_ = 1.0 / s.dt_s;
  update_centres();
  range_sq_ = sq_at_most(s.vehicle.sensing_range_m);
  for (const auto& o : s.obstacles) detect_sq_.push_back(sq_at_most(o.detection_radius_m));
}

void World::update_centres() {
  centres_.resize(s_.obstacles.size());
  for (std::size_t i = 0; i < centres_.size(); ++i) centres_[i] = obstacle_center(i, tick_);
}

Vec2 World::obstacle_center(std::size_t i, std::int64_t k) const {
  const auto& o = s_.obstacles[i];
  const double t = static_cast<double>(k) * s_.dt_s;
  return Vec2(o.center.x() + t * o.velocity_mps.x(), o.center.y() + t * o.velocity_mps.y());
}

void World::apply_event(const EventSpec& e) {
  const int i = index_of(e.hunter);
  if (i <= 0) return;
  if (e.kind == EventKind::kill) vehicles_[i].live = false;
  if (e.kind == EventKind::revive) vehicles_[i].live = true;
}

double World::noise(int observer, int subject, int component, double sigma) const {
  if (sigma <= 0.0) return 0.0;
  return sigma * rng::normal(rng::Key(s_.seed, rng::kNoise)
                                 .with(observer)
                                 .with(subject)
                                 .with(tick_)
                                 .with(component));
}

bool World::line_of_sight(const Vec2& a, const Vec2& b) const {
  // Blocked when the segment a-b passes through an obstacle's body.
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
    const Vec2& c = centres_[i];
    double t = len2 > 0.0 ? (c - a).dot(ab) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const Vec2 closest = a + t * ab;
    if ((closest - c).norm() < s_.obstacles[i].radius_m) return false;
  }
  return true;
}

// Noise components of one (observer, subject) pair.
enum : int { kNoiseX = 0, kNoiseY = 1, kNoiseTheta = 2, kNoiseSightX = 3, kNoiseSightY = 4 };

// Inlined into observe(), which runs once per hunter and tick.
[[gnu::always_inline]] inline void World::observe_own(const Vehicle& me, Observation& out) const {
  const int id = me.id;
  const NoiseSpec& nz = s_.noise;
  const double inv_dt = inv_dt_;
  out.tick = tick_;
  out.id = id;
  out.pose = me.pose;
  out.pose.x += noise(id, id, kNoiseX, nz.position_m);
  out.pose.y += noise(id, id, kNoiseY, nz.position_m);
  out.heading = me.heading;
  if (nz.heading_rad > 0.0) {
    // A sensed heading has its own pair: libm's (docs/MODEL-CHOICES.md, heading direction).
    out.pose.theta = wrap_angle(out.pose.theta + noise(id, id, kNoiseTheta, nz.heading_rad));
    out.heading = cos_sin(out.pose.theta);
  }
  out.velocity_mps = tick_ == 0
                         ? Vec2(0, 0)
                         : Vec2((me.pose.x - me.prev.x) * inv_dt, (me.pose.y - me.prev.y) * inv_dt);
}

void World::observe_self(int id, Observation& out) const {
  observe_own(vehicles_[index_of(id)], out);
  out.target.reset();
  out.vehicles.clear();
  out.obstacles.clear();
}

bool World::target_sighted() const {
  const Vec2 q = vehicles_[index_of(kTargetId)].pose.position();
  for (const Vehicle& v : vehicles_) {
    if (v.id == kTargetId || !v.live) continue;
    const Vec2 p = v.pose.position();
    if ((q - p).squaredNorm() > range_sq_) continue;
    if (s_.vehicle.line_of_sight && !line_of_sight(p, q)) continue;
    return true;
  }
  return false;
}

void World::observe(int id, Observation& out) const {
  const int self = index_of(id);
  const Vehicle& me = vehicles_[self];
  const NoiseSpec& nz = s_.noise;
  const double inv_dt = inv_dt_;
  observe_own(me, out);
  const Vec2 p = me.pose.position();
  const double range_sq = range_sq_;
  const bool los = s_.vehicle.line_of_sight;

  out.target.reset();
  out.vehicles.clear();
  // Without noise (the usual case) noise() is 0 and each sensed position is the true one
  // + 0.0 (kept: it turns -0 into +0, as the noisy path does).
  if (nz.position_m <= 0.0 && nz.sighting_m <= 0.0 && !(nz.heading_rad > 0.0)) {
    for (const Vehicle& v : vehicles_) {
      if (v.id == id) continue;
      const Vec2 q = v.pose.position();
      if ((q - p).squaredNorm() > range_sq) continue;  // (q - p).norm() > range
      if (los && !line_of_sight(p, q)) continue;
      if (v.id == kTargetId) {
        Sighting sg;
        sg.position = Vec2(q.x() + 0.0, q.y() + 0.0);
        sg.velocity_mps =
            tick_ == 0 ? Vec2(0, 0)
                       : Vec2((v.pose.x - v.prev.x) * inv_dt, (v.pose.y - v.prev.y) * inv_dt);
        out.target = sg;
      }
      // Written in place: a temporary copied in would be read back before its stores land.
      SensedVehicle& sv = out.vehicles.emplace_back();
      sv.id = v.id;
      sv.pose.x = v.pose.x + 0.0;
      sv.pose.y = v.pose.y + 0.0;
      sv.pose.theta = v.pose.theta;
      sv.radius_m = v.radius_m;
    }
  } else {
    observe_vehicles_noisy(me, out);
  }

  observe_obstacles(me, out);
}

void World::observe_vehicles_noisy(const Vehicle& me, Observation& out) const {
  const int id = me.id;
  const NoiseSpec& nz = s_.noise;
  const double inv_dt = inv_dt_;
  const Vec2 p = me.pose.position();
  const double range_sq = range_sq_;
  const bool los = s_.vehicle.line_of_sight;
  for (const Vehicle& v : vehicles_) {
    if (v.id == id) continue;
    const Vec2 q = v.pose.position();
    if ((q - p).squaredNorm() > range_sq) continue;  // (q - p).norm() > range
    if (los && !line_of_sight(p, q)) continue;
    if (v.id == kTargetId) {
      Sighting sg;
      sg.position = Vec2(q.x() + noise(id, 0, kNoiseSightX, nz.sighting_m),
                         q.y() + noise(id, 0, kNoiseSightY, nz.sighting_m));
      sg.velocity_mps = tick_ == 0
                            ? Vec2(0, 0)
                            : Vec2((v.pose.x - v.prev.x) * inv_dt, (v.pose.y - v.prev.y) * inv_dt);
      out.target = sg;
    }
    SensedVehicle& sv = out.vehicles.emplace_back();
    sv.id = v.id;
    sv.pose = v.pose;
    sv.pose.x += noise(id, v.id, kNoiseX, nz.position_m);
    sv.pose.y += noise(id, v.id, kNoiseY, nz.position_m);
    if (nz.heading_rad > 0.0)
      sv.pose.theta = wrap_angle(sv.pose.theta + noise(id, v.id, kNoiseTheta, nz.heading_rad));
    sv.radius_m = v.radius_m;
  }
}

void World::observe_obstacles(const Vehicle& me, Observation& out) const {
  const int id = me.id;
  const NoiseSpec& nz = s_.noise;
  const Vec2 p = me.pose.position();
  out.obstacles.clear();
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
    const auto& o = s_.obstacles[i];
    const Vec2& c = centres_[i];
    if ((p - c).squaredNorm() > detect_sq_[i]) continue;  // (p - c).norm() > detection radius
    SensedObstacle& so = out.obstacles.emplace_back();
    so.index = static_cast<int>(i);
    so.center = c;
    if (nz.position_m > 0.0) {
      // A sensed position like any other (section 2); subject -(index + 2) keeps the key
      // apart from the vehicles (ids >= 0) and the wheels (-1).
      const int subject = -(static_cast<int>(i) + 2);
      so.center.x() += noise(id, subject, kNoiseX, nz.position_m);
      so.center.y() += noise(id, subject, kNoiseY, nz.position_m);
    }
    so.radius_m = o.radius_m;
    so.velocity_mps = o.velocity_mps;
  }
}

void World::step(const std::vector<const WheelCommand*>& cmds) {
  const double wheel_max = s_.vehicle.max_wheel_speed_mps;
  const double sigma = s_.noise.wheel_mps;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    v.prev = v.pose;
    const WheelCommand* c = i < cmds.size() ? cmds[i] : nullptr;
    if (!v.live || !c) continue;
    double vr = c->v_r_mps, vl = c->v_l_mps;
    limit_wheels(vr, vl, wheel_max);
    if (sigma > 0.0) {
      const rng::Key k = rng::Key(s_.seed, rng::kNoise).with(v.id).with(-1).with(tick_);
      vr += sigma * rng::normal(rng::Key(k).with(0));
      vl += sigma * rng::normal(rng::Key(k).with(1));
    }
    v.pose = integrate_arc(v.pose, v.heading, vr, vl, s_.vehicle.wheel_base_m, s_.dt_s);
  }
  ++tick_;
  update_centres();
}

bool all_finite(const World& w) {
  auto finite = [](const Pose& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
  };
  for (const Vehicle& v : w.vehicles()) {
    if (!finite(v.pose) || !finite(v.prev) || !std::isfinite(v.heading.c) ||
        !std::isfinite(v.heading.s))
      return false;
  }
  for (std::size_t i = 0; i < w.scenario().obstacles.size(); ++i) {
    const Vec2 c = w.obstacle_center(i, w.tick());
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) return false;
  }
  return true;
}

}  // namespace corral::world
