// SPDX-License-Identifier: Apache-2.0
/// @file strategy.h
/// Motion strategies behind one interface (docs/MODEL.md §§4 and 9): the
/// improved APF of the paper and its classic ablation now; the baselines plug in beside.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "corral/common/messages.h"
#include "corral/common/scenario.h"

namespace corral::agents {

/// What a hunter does, by the stage that steers it and what it holds (section 4 table).
enum class Mode { search = 0, approach = 1, hunt = 2 };
const char* to_string(Mode m);

/// The table of section 4: no estimate -> search; estimate and (hunt stage and slot)
/// -> hunt; otherwise approach. `stage` is 0 search, 1 approach, 2 hunt.
Mode mode_for(int stage, bool has_estimate, bool has_slot);

/// Per-obstacle vortex side memory of one hunter (section 4.4): 0 outside the zone of
/// influence, +1 counter-clockwise, -1 clockwise.
struct VortexMemory {
  std::vector<signed char> side;
};

/// Everything a strategy reads at tick k, prepared by the hunter.
struct StrategyInput {
  const Observation* obs = nullptr;
  int id = 0;
  Mode mode = Mode::search;
  Vec2 xi{0, 0};          ///< control point (sensed pose + b ahead)
  Vec2 goal_point{0, 0};  ///< search: the cell centre; approach: the target estimate
  /// hunt: the consensus bracket sum_j a_ij (xhat_i - xhat_j) + b_i xhat_i (Eq 15)
  Vec2 consensus{0, 0};
  Vec2 target_velocity{0, 0};  ///< v_T of the estimate
  /// hunt, ring transit (section 4.3): goal_point is the transit point, reached by the
  /// attraction of 4.2 instead of the consensus.
  bool transit = false;
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual StrategyKind kind() const = 0;
  /// The planar command u after the final clip (section 4: u = clip(clip(goal) + rep)).
  virtual Vec2 command(const StrategyInput& in, VortexMemory& mem) const = 0;
};

/// improved_apf (threshold, variable safety distance, vortex as set in the scenario)
/// and classic_apf (none of the three), built from the scenario.
std::unique_ptr<Strategy> make_strategy(const Scenario& s);

}  // namespace corral::agents
