// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/convert.h"

namespace corral::bus {

namespace {
msg::PoseMsg pose(const Pose& p) {
  msg::PoseMsg m;
  m.x(p.x);
  m.y(p.y);
  m.theta(p.theta);
  return m;
}
Pose pose(const msg::PoseMsg& m) {
  return Pose{m.x(), m.y(), m.theta()};
}
msg::Vec2Msg vec(const Vec2& v) {
  msg::Vec2Msg m;
  m.x(v.x());
  m.y(v.y());
  return m;
}
Vec2 vec(const msg::Vec2Msg& m) {
  return Vec2(m.x(), m.y());
}
}  // namespace

void to_msg(const Observation& o, msg::ObservationMsg& m) {
  m.tick_k(o.tick);
  m.vid(o.id);
  m.pose(pose(o.pose));
  m.heading_dir(vec(Vec2(o.heading.c, o.heading.s)));
  m.velocity(vec(o.velocity_mps));
  m.target_seen(o.target.has_value());
  m.target_position(vec(o.target ? o.target->position : Vec2(0, 0)));
  m.target_velocity(vec(o.target ? o.target->velocity_mps : Vec2(0, 0)));
  m.obstacles().clear();
  for (const auto& s : o.obstacles) {
    msg::SensedObstacleMsg x;
    x.index(s.index);
    x.center(vec(s.center));
    x.radius(s.radius_m);
    x.velocity(vec(s.velocity_mps));
    m.obstacles().push_back(x);
  }
  m.vehicles().clear();
  for (const auto& v : o.vehicles) {
    msg::SensedVehicleMsg x;
    x.vid(v.id);
    x.pose(pose(v.pose));
    x.radius(v.radius_m);
    m.vehicles().push_back(x);
  }
}

void from_msg(const msg::ObservationMsg& m, Observation& o) {
  o.tick = m.tick_k();
  o.id = m.vid();
  o.pose = pose(m.pose());
  o.heading = CosSin{m.heading_dir().x(), m.heading_dir().y()};
  o.velocity_mps = vec(m.velocity());
  if (m.target_seen())
    o.target = Sighting{vec(m.target_position()), vec(m.target_velocity())};
  else
    o.target.reset();
  o.obstacles.clear();
  for (const auto& x : m.obstacles())
    o.obstacles.push_back(
        SensedObstacle{x.index(), vec(x.center()), x.radius(), vec(x.velocity())});
  o.vehicles.clear();
  for (const auto& x : m.vehicles())
    o.vehicles.push_back(SensedVehicle{x.vid(), pose(x.pose()), x.radius()});
}

void to_msg(const WheelCommand& c, msg::WheelCommandMsg& m) {
  m.tick_k(c.tick);
  m.vid(c.id);
  m.v_r(c.v_r_mps);
  m.v_l(c.v_l_mps);
  m.u(vec(c.u));
}

WheelCommand from_msg(const msg::WheelCommandMsg& m) {
  return WheelCommand{m.tick_k(), m.vid(), m.v_r(), m.v_l(), vec(m.u())};
}

void to_msg(const SharedState& s, msg::SharedStateMsg& m) {
  m.tick_k(s.tick);
  m.vid(s.id);
  m.pose(pose(s.pose));
  m.has_estimate(s.estimate.has_value());
  if (s.estimate) {
    m.est_position(vec(s.estimate->position));
    m.est_velocity(vec(s.estimate->velocity_mps));
    m.est_source_tick(s.estimate->source_tick);
    m.est_origin(s.estimate->origin_id);
  }
  m.has_xhat(s.xhat.has_value());
  if (s.xhat) m.xhat(vec(*s.xhat));
  m.cover_epoch(s.cover.epoch);
  m.covered().assign(s.cover.words.begin(), s.cover.words.end());
}

SharedState from_msg(const msg::SharedStateMsg& m) {
  SharedState s;
  s.tick = m.tick_k();
  s.id = m.vid();
  s.pose = pose(m.pose());
  if (m.has_estimate())
    s.estimate = TargetEstimate{vec(m.est_position()), vec(m.est_velocity()), m.est_source_tick(),
                                m.est_origin()};
  if (m.has_xhat()) s.xhat = vec(m.xhat());
  s.cover.epoch = m.cover_epoch();
  s.cover.words.assign(m.covered().begin(), m.covered().end());
  return s;
}

void to_msg(const decision::DecisionOutput& d, msg::DecisionMsg& m) {
  m.tick_k(d.tick);
  m.stage(static_cast<std::uint8_t>(d.stage));
  m.strength_search(d.strength[0]);
  m.strength_approach(d.strength[1]);
  m.strength_hunt(d.strength[2]);
  m.ids(std::vector<int32_t>(d.ids.begin(), d.ids.end()));
  m.distance(d.distance_m);
  m.mu().clear();
  for (const auto& mu : d.mu)
    for (double x : mu) m.mu().push_back(x);
  m.slots().clear();
  for (const auto& s : d.slots) {
    msg::SlotMsg x;
    x.vid(s.id);
    x.phi(s.phi_rad);
    m.slots().push_back(x);
  }
}

decision::DecisionOutput from_msg(const msg::DecisionMsg& m) {
  decision::DecisionOutput d;
  d.tick = m.tick_k();
  d.stage = static_cast<decision::Stage>(m.stage() <= 2 ? m.stage() : 0);
  d.strength = {m.strength_search(), m.strength_approach(), m.strength_hunt()};
  d.ids.assign(m.ids().begin(), m.ids().end());
  d.distance_m = m.distance();
  for (std::size_t i = 0; i + 2 < m.mu().size(); i += 3)
    d.mu.push_back({m.mu()[i], m.mu()[i + 1], m.mu()[i + 2]});
  for (const auto& x : m.slots())
    d.slots.push_back({x.vid(), x.phi(), decision::slot_direction(x.phi())});
  return d;
}

agents::Steering to_steering(const msg::DecisionMsg& m, int id) {
  agents::Steering steer;
  steer.stage = m.stage() <= 2 ? m.stage() : 0;
  for (const auto& sl : m.slots())
    if (sl.vid() == id) {
      steer.slot_rad = sl.phi();
      steer.slot_dir = decision::slot_direction(sl.phi());
    }
  return steer;
}

}  // namespace corral::bus
