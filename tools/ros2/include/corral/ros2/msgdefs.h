// SPDX-License-Identifier: Apache-2.0
/// @file msgdefs.h
/// The `.msg` definitions (ROS 2 Humble layouts) of the standard types corral's views use,
/// compiled in, and their complete definitions in rosbag2's `ros2msg` form: what an MCAP
/// schema or a Foxglove WebSocket channel carries so that a reader needs no ROS 2.
#pragma once

#include <string>
#include <vector>

namespace corral::ros2 {

/// The `.msg` text of one type, `pkg/msg/Type` or `pkg/Type` (e.g.
/// "geometry_msgs/msg/Pose"), as a ROS 2 package's `msg/Type.msg` holds it: field lines
/// (types within the same package unqualified, as ROS 2 writes them), constants,
/// defaults. @throws std::out_of_range for a type corral does not carry.
const std::string& msg_text(const std::string& type);

/// Every type msg_text knows, as `pkg/msg/Type`, sorted.
std::vector<std::string> known_types();

/// The complete definition of `type` in the `ros2msg` encoding, built the way rosbag2's
/// MCAP storage builds it: the root text, then for each dependency not yet written (the
/// field types of each text in sorted order, depth first) a newline, a line of 80 `=`,
/// `MSG: pkg/Type` (the name as the field spells it, package filled in) and its text.
/// @throws std::out_of_range for a type (or a dependency) corral does not carry.
std::string ros2msg_definition(const std::string& type);

/// `pkg/msg/Type` from `pkg/Type` or `pkg/msg/Type`.
std::string full_name(const std::string& type);

}  // namespace corral::ros2
