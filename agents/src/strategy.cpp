// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/strategy.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "corral/agents/apf.h"
#include "corral/common/length_bound.h"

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
/// The baselines of section 9 share the classic repulsion and differ in the goal term
/// (see `goal_baseline`).
/// kBaseline: the goal term of section 9's baselines, chosen at compile time so that the
/// improved APF's path carries no test for them.
template <bool kBaseline>
class ApfStrategy final : public Strategy {
 public:
  ApfStrategy(const Scenario& s, bool improved, StrategyKind kind)
      : kind_(kind),
        c_(s.controller),
        R_u_(s.vehicle.radius_m),
        v_max_(s.vehicle.max_wheel_speed_mps),
        threshold_(improved),
        variable_safety_(improved),
        vortex_(improved && s.controller.vortex) {
    // Squared-norm forms of the clips and of the vehicle-gap test (length_bound.h).
    v_max_sq_ = sq_at_most(v_max_);
    goal_max_sq_ = threshold_ ? sq_at_most(c_.phi * c_.d_goal_m) : sq_at_most(kInf);
    radius_ = s.vehicle.radius_m;
    // No shortcut unless g_safe > 0 (then gap >= g_safe implies gap > 0).
    gap_skip_sq_ = c_.gap_safe_m > 0.0 ? gap_threshold(R_u_, radius_, c_.gap_safe_m) : kNaN;
  }

  StrategyKind kind() const override { return kind_; }

  Vec2 command(const StrategyInput& in, VortexMemory& mem) const override {
    const Observation& obs = *in.obs;
    Vec2 goal;
    double goal_max, goal_max_sq;
    if constexpr (kBaseline) {
      goal = goal_baseline(in);
      goal_max = kInf;
      goal_max_sq = goal_max_sq_;
    } else if (in.mode == Mode::hunt && !in.transit) {
      // Eq 15 with the target as the consensus leader.
      goal = -c_.kappa * (c_.w_p / c_.w_c) * in.consensus + in.target_velocity;
      goal_max = v_max_;
      goal_max_sq = v_max_sq_;
    } else {
      goal = attraction(in.xi, in.goal_point, c_.phi, c_.d_goal_m, threshold_);
      // v_goal_max = phi d_G* with the threshold (0.7 = v_max by default); unbounded
      // for the classic APF.
      goal_max = threshold_ ? c_.phi * c_.d_goal_m : kInf;
      goal_max_sq = goal_max_sq_;
    }
    goal = clip(goal, goal_max, goal_max_sq);

    const Vec2 p = obs.pose.position();
    Vec2 rep(0, 0);
    for (const SensedObstacle& o : obs.obstacles) {
      Vec2 rel = p - o.center;
      double d = rel.norm();
      const Vec2 n = d > 0.0 ? Vec2(rel / d) : Vec2(1.0, 0.0);
      const double base = o.radius_m + R_u_ + c_.delta_m;
      const double R_safe =
          safety_distance(o.radius_m, R_u_, c_.delta_m, c_.k_v_s, c_.k_eta_m, v_max_,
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
      const double q = rel.squaredNorm();
      // Beyond g_safe (no contact) vehicle_repulsion is 0: most pairs. For the usual radius
      // the test is on q, before the square root (length_bound.h).
      if (same_bits(v.radius_m, radius_) && q >= gap_skip_sq_) continue;
      const double d = std::sqrt(q);  // rel.norm()
      const double gap = d - R_u_ - v.radius_m;
      if (!(gap <= 0.0) && gap >= c_.gap_safe_m) continue;
      const double mag = vehicle_repulsion(gap, c_.gap_safe_m, c_.k_vehicle);
      if (mag > 0.0) rep += mag * (d > 0.0 ? Vec2(rel / d) : Vec2(1.0, 0.0));
    }
    return clip(goal + rep, v_max_, v_max_sq_);
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  static bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

  /// The first q with sqrt(q) - R_u - r >= g_safe, as the vehicle loop computes the gap;
  /// the last one is kept per thread, since every hunter of every run asks for the same.
  static double gap_threshold(double R_u, double r, double g_safe) {
    struct Last {
      double R_u = kNaN, r = kNaN, g_safe = kNaN, q = kNaN;
    };
    thread_local Last last;
    if (!(same_bits(R_u, last.R_u) && same_bits(r, last.r) && same_bits(g_safe, last.g_safe))) {
      last.q = first_holding([=](double q) { return std::sqrt(q) - R_u - r >= g_safe; },
                             (g_safe + r + R_u) * (g_safe + r + R_u));
      last.R_u = R_u;
      last.r = r;
      last.g_safe = g_safe;
    }
    return last.q;
  }

  /// clip_norm(v, max_norm), with `max_sq` = sq_at_most(max_norm): the comparison on the
  /// squared norm, the square root only when the vector is clipped.
  static Vec2 clip(const Vec2& v, double max_norm, double max_sq) {
    const double q = v.squaredNorm();
    if (!(q > max_sq)) return v;  // v.norm() <= max_norm (or NaN)
    const double n = std::sqrt(q);
    if (n > 0.0) return v * (max_norm / n);
    return v;
  }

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

  /// The goal term of the baselines (docs/MODEL.md §9; docs/MODEL-CHOICES.md).
  /// parallel_guidance: parallel navigation toward the goal point (the slot point in
  /// hunt, the target estimate in approach, the cell centre in search): the target's
  /// velocity plus a closing velocity along the line of sight, so the bearing to the
  /// goal point stays constant, slowing on arrival: |closing| = min(v_max, k d), k the
  /// hunt gain kappa w_p / w_c in hunt, phi otherwise. contract_net: classic APF to the
  /// awarded slot point, phi (slot - xi), plus the target's velocity (without it the
  /// lag v_T / phi exceeds the capture tolerance); classic APF to the estimate or cell
  /// otherwise.
  Vec2 goal_baseline(const StrategyInput& in) const {
    const bool moving = in.mode != Mode::search;
    const Vec2 v_T = moving ? in.target_velocity : Vec2(0, 0);
    if (kind_ == StrategyKind::parallel_guidance) {
      const Vec2 e = in.goal_point - in.xi;
      const double d = e.norm();
      const double k = in.mode == Mode::hunt ? c_.kappa * c_.w_p / c_.w_c : c_.phi;
      const double closing = std::min(v_max_, k * d);
      return v_T + (d > 0.0 ? Vec2(e * (closing / d)) : Vec2(0, 0));
    }
    const Vec2 a = attraction(in.xi, in.goal_point, c_.phi, c_.d_goal_m, false);
    return in.mode == Mode::hunt ? Vec2(a + v_T) : a;
  }

  StrategyKind kind_;
  ControllerSpec c_;
  double R_u_;
  double v_max_;
  bool threshold_;
  bool variable_safety_;
  bool vortex_;
  double v_max_sq_ = 0.0;     // sq_at_most(v_max)
  double goal_max_sq_ = 0.0;  // sq_at_most of the goal clip outside hunt
  double radius_ = 0.0;       // the scenario's vehicle radius, for which:
  double gap_skip_sq_ = 0.0;  // q >= this <=> sqrt(q) - R_u - radius >= g_safe
};

}  // namespace

std::unique_ptr<Strategy> make_strategy(const Scenario& s) {
  switch (s.strategy) {
    case StrategyKind::improved_apf:
      return std::make_unique<ApfStrategy<false>>(s, true, s.strategy);
    case StrategyKind::classic_apf:
      return std::make_unique<ApfStrategy<false>>(s, false, s.strategy);
    case StrategyKind::parallel_guidance:
    case StrategyKind::contract_net:
      return std::make_unique<ApfStrategy<true>>(s, false, s.strategy);
  }
  throw std::invalid_argument(std::string("unknown strategy '") + to_string(s.strategy) + "'");
}

}  // namespace corral::agents
