// SPDX-License-Identifier: Apache-2.0
/// @file topics.h
/// ROS 2 topics as DDS and MCAP see them: names, types, QoS, and the QoS as rosbag2 writes
/// it into an MCAP channel's `offered_qos_profiles`. No DDS here: the process shells turn
/// a Qos into Fast DDS QoS, the MCAP writer into channel metadata.
#pragma once

#include <string>

namespace corral::ros2 {

enum class Reliability { reliable, best_effort };
enum class Durability { volatile_, transient_local };

/// The QoS a ROS 2 publisher offers; history is always keep-last.
struct Qos {
  Reliability reliability = Reliability::reliable;
  Durability durability = Durability::volatile_;
  int depth = 10;  ///< keep-last depth, samples
};

/// ROS 2's defaults (rclcpp's QoS(10)): reliable, volatile, keep-last 10.
inline Qos default_qos() {
  return {};
}

struct TopicSpec {
  std::string name;  ///< ROS 2 name, e.g. "/corral/hunter_1/pose"
  std::string type;  ///< ROS 2 type, "pkg/msg/Type", e.g. "geometry_msgs/msg/PoseStamped"
  Qos qos;
};

/// The DDS topic of a ROS 2 topic: "/a/b" is "rt/a/b".
std::string dds_topic_name(const std::string& ros_name);
/// The DDS type of a ROS 2 type: "pkg/msg/Type" is "pkg::msg::dds_::Type_".
std::string dds_type_name(const std::string& ros_type);

/// One offered profile in rosbag2's YAML (a list of one), as a Humble recording writes
/// it: enums as integers (history 1 keep-last; reliability 1 reliable, 2 best effort;
/// durability 1 transient local, 2 volatile; liveliness 1 automatic), infinite deadline,
/// lifespan and lease as RMW_DURATION_INFINITE {9223372036, 854775807}. A bag without a
/// rosbag2 metadata record is read as version 2, whose reader takes these integers
/// (Humble and Jazzy alike).
std::string offered_qos_profiles_yaml(const Qos& q);

}  // namespace corral::ros2
