// SPDX-License-Identifier: Apache-2.0
/// @file trajectory.h
/// The trajectory CSV (docs/MODEL.md §5): a row per tick and vehicle,
///   tick,t,id,x,y,theta,v_r,v_l,u_x,u_y,stage
/// with the pose at that tick, the commands computed at that tick (empty on the last
/// tick) and the stage that steered it. Numbers in shortest round-trip form.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "corral/common/messages.h"

namespace corral::world {

/// Appends the shortest decimal text that reads back as exactly `v`.
void append_number(std::string& out, double v);

class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(std::ostream& os);
  ~TrajectoryWriter();
  static const char* header();
  /// One row; `cmd` null on the last tick; `stage` empty for the target.
  void row(std::int64_t tick, double t_s, int id, const Pose& pose, const WheelCommand* cmd,
           const char* stage);
  void flush();

 private:
  std::ostream& os_;
  std::string buf_;
};

}  // namespace corral::world
