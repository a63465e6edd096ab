// SPDX-License-Identifier: Apache-2.0
#include "corral/common/scenario.h"

#include <algorithm>

#include "corral/common/rng.h"

namespace corral {

const char* to_string(ClockMode m) {
  return m == ClockMode::lockstep ? "lockstep" : "realtime";
}

const char* to_string(TargetBehavior b) {
  switch (b) {
    case TargetBehavior::static_target: return "static";
    case TargetBehavior::constant_velocity: return "constant_velocity";
    case TargetBehavior::waypoints: return "waypoints";
    case TargetBehavior::evasive: return "evasive";
  }
  return "?";
}

const char* to_string(StrategyKind s) {
  switch (s) {
    case StrategyKind::improved_apf: return "improved_apf";
    case StrategyKind::classic_apf: return "classic_apf";
    case StrategyKind::parallel_guidance: return "parallel_guidance";
    case StrategyKind::contract_net: return "contract_net";
  }
  return "?";
}

const char* to_string(DelayModel d) {
  return d == DelayModel::full ? "full" : "neighbour";
}

const char* to_string(SearchKind k) {
  return k == SearchKind::cooperative ? "cooperative" : "own_cells";
}

const char* to_string(SafetyKind k) {
  return k == SafetyKind::cbf ? "cbf" : "none";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kill: return "kill";
    case EventKind::revive: return "revive";
    case EventKind::edge: return "edge";
    case EventKind::all_edges: return "all_edges";
    case EventKind::cut: return "cut";
    case EventKind::restore: return "restore";
    case EventKind::miss: return "miss";
  }
  return "?";
}

std::optional<ClockMode> clock_from_string(const std::string& s) {
  if (s == "realtime") return ClockMode::realtime;
  if (s == "lockstep") return ClockMode::lockstep;
  return std::nullopt;
}

std::optional<TargetBehavior> behavior_from_string(const std::string& s) {
  for (auto b : {TargetBehavior::static_target, TargetBehavior::constant_velocity,
                 TargetBehavior::waypoints, TargetBehavior::evasive})
    if (s == to_string(b)) return b;
  return std::nullopt;
}

std::optional<StrategyKind> strategy_from_string(const std::string& s) {
  for (auto k : {StrategyKind::improved_apf, StrategyKind::classic_apf,
                 StrategyKind::parallel_guidance, StrategyKind::contract_net})
    if (s == to_string(k)) return k;
  return std::nullopt;
}

std::optional<DelayModel> delay_model_from_string(const std::string& s) {
  if (s == "neighbour") return DelayModel::neighbour;
  if (s == "full") return DelayModel::full;
  return std::nullopt;
}

std::vector<int> Scenario::hunter_ids() const {
  std::vector<int> ids;
  ids.reserve(hunters.size());
  for (const auto& h : hunters) ids.push_back(h.id);
  return ids;
}

int Scenario::hunter_index(int id) const {
  for (std::size_t i = 0; i < hunters.size(); ++i)
    if (hunters[i].id == id) return static_cast<int>(i);
  return -1;
}

void derive_arena(Scenario& s) {
  if (s.arena.given) return;
  constexpr double kMargin_m = 5.0;  // docs/SCENARIO.md: grown by 5 m on each side
  Vec2 lo(kInf, kInf), hi(-kInf, -kInf);
  auto add = [&](const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& h : s.hunters) add(h.pose.position());
  add(s.target.pose.position());
  for (const auto& o : s.obstacles) add(o.center);
  for (const auto& w : s.target.waypoints) add(w);
  s.arena.min = lo - Vec2(kMargin_m, kMargin_m);
  s.arena.max = hi + Vec2(kMargin_m, kMargin_m);
}

Scenario randomized_trial(const Scenario& base, int trial) {
  Scenario s = base;
  s.seed = base.seed + static_cast<std::uint64_t>(trial);
  const double j = base.randomize.position_jitter_m;
  // Keyed by the trial's seed, the vehicle id and the component.
  auto draw = [&](int id, int component) {
    return rng::uniform(rng::Key(s.seed, rng::kBatchJitter).with(id).with(component));
  };
  auto move = [&](Pose& p, int id, bool heading) {
    p.x += j * (2.0 * draw(id, 0) - 1.0);
    p.y += j * (2.0 * draw(id, 1) - 1.0);
    // Uniform in (-pi, pi]: pi - 2 pi u with u in [0, 1).
    if (heading) p.theta = kPi - 2.0 * kPi * draw(id, 2);
  };
  for (auto& h : s.hunters) move(h.pose, h.id, base.randomize.heading);
  move(s.target.pose, kTargetId, base.randomize.target_heading);
  return s;
}

}  // namespace corral
