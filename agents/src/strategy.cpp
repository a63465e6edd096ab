// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/strategy.h"

#include <cmath>
#include <stdexcept>

#include "corral/agents/apf.h"

namespace corral::agents {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::search: return "search";
    case Mode::approach: return "approach";
    case Mode::hunt: return "hunt";
  }
  return "?";
}

Mode mode_for(int stage, bool has_estimate, bool has_slot) {
  if (!has_estimate) return Mode::search;
  if (stage == 2 && has_slot) return Mode::hunt;
  return Mode::approach;
}

namespace {

/// The APF family: goal term by mode, obstacle and vehicle repulsion (sections 4.2-4.4).
class ApfStrategy final : public Strategy {
 public:
  ApfStrategy(const Scenario& s, bool improved)
      : kind_(improved ? StrategyKind::improved_apf : StrategyKind::classic_apf),
        c_(s.controller),
        R_u_(s.vehicle.radius_m),
        v_max_(s.vehicle.max_wheel_speed_mps),
        threshold_(improved),
        variable_safety_(improved),
        vortex_(improved && s.controller.vortex) {}

  StrategyKind kind() const override { return kind_; }

  Vec2 command(const StrategyInput& in, VortexMemory& mem) const override {
    const Observation& obs = *in.obs;
    Vec2 goal;
    double goal_max;
    if (in.mode == Mode::hunt) {
      // Eq 15 with the target as the consensus leader.
      goal = -c_.kappa * (c_.w_p / c_.w_c) * in.consensus + in.target_velocity;
      goal_max = v_max_;
    } else {
      goal = attraction(in.xi, in.goal_point, c_.phi, c_.d_goal_m, threshold_);
      // v_goal_max = phi d_G* with the threshold (0.7 = v_max by default); unbounded
      // for the classic APF.
      goal_max = threshold_ ? c_.phi * c_.d_goal_m : kInf;
    }
    goal = clip_norm(goal, goal_max);

    const Vec2 p = obs.pose.position();
    Vec2 rep(0, 0);
    for (const SensedObstacle& o : obs.obstacles) {
      Vec2 rel = p - o.center;
      double d = rel.norm();
      const Vec2 n = d > 0.0 ? Vec2(rel / d) : Vec2(1.0, 0.0);
      const double base = o.radius_m + R_u_ + c_.delta_m;
      const double R_safe = safety_distance(o.radius_m, R_u_, c_.delta_m, c_.k_v_s, c_.k_eta_m, v_max_,
                                            obs.velocity_mps - o.velocity_mps, -n, variable_safety_);
      const double mag = obstacle_repulsion(d, o.radius_m + R_u_, R_safe, c_.mu, c_.c_m);
      rep += mag * n;
      if (!vortex_) continue;
      if (static_cast<std::size_t>(o.index) >= mem.side.size()) mem.side.resize(o.index + 1, 0);
      signed char& side = mem.side[o.index];
      const double zone = base + c_.k_v_s * v_max_ + c_.k_eta_m;
      if (d >= zone) {
        side = 0;
        continue;
      }
      if (side == 0) {
        // The side toward which the goal term turns; a tie: counter-clockwise for odd ids.
        const double cr = cross2(n, goal);
        side = std::fabs(cr) <= 1e-12 ? ((in.id % 2) ? 1 : -1) : (cr > 0.0 ? 1 : -1);
      }
      if (mag > 0.0) rep += (mag * side) * Vec2(-n.y(), n.x());
    }
    // Obstacles no longer sensed: their side is forgotten (outside the zone).
    forget_unsensed(obs, mem);

    for (const SensedVehicle& v : obs.vehicles) {
      const Vec2 rel = p - v.pose.position();
      const double d = rel.norm();
      const double gap = d - R_u_ - v.radius_m;
      // vehicle_repulsion is 0 here (no contact, beyond g_safe), the case of most pairs.
      if (!(gap <= 0.0) && gap >= c_.gap_safe_m) continue;
      const double mag = vehicle_repulsion(gap, c_.gap_safe_m, c_.k_vehicle);
      if (mag > 0.0) rep += mag * (d > 0.0 ? Vec2(rel / d) : Vec2(1.0, 0.0));
    }
    return clip_norm(goal + rep, v_max_);
  }

 private:
  static void forget_unsensed(const Observation& obs, VortexMemory& mem) {
    std::size_t next = 0;  // obstacles are listed in scenario order
    for (std::size_t i = 0; i < mem.side.size(); ++i) {
      if (next < obs.obstacles.size() && obs.obstacles[next].index == static_cast<int>(i)) {
        ++next;
        continue;
      }
      mem.side[i] = 0;
    }
  }

  StrategyKind kind_;
  ControllerSpec c_;
  double R_u_;
  double v_max_;
  bool threshold_;
  bool variable_safety_;
  bool vortex_;
};

}  // namespace

std::unique_ptr<Strategy> make_strategy(const Scenario& s) {
  switch (s.strategy) {
    case StrategyKind::improved_apf: return std::make_unique<ApfStrategy>(s, true);
    case StrategyKind::classic_apf: return std::make_unique<ApfStrategy>(s, false);
    case StrategyKind::parallel_guidance:
    case StrategyKind::contract_net:
      break;
  }
  throw std::invalid_argument(std::string("strategy '") + to_string(s.strategy) +
                              "' is not implemented yet (issue: baselines)");
}

}  // namespace corral::agents
