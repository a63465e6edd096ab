// SPDX-License-Identifier: Apache-2.0
#include "corral/ros2/topics.h"

namespace corral::ros2 {

std::string dds_topic_name(const std::string& ros_name) {
  if (!ros_name.empty() && ros_name[0] == '/') return "rt" + ros_name;
  return "rt/" + ros_name;
}

std::string dds_type_name(const std::string& ros_type) {
  // "pkg/msg/Type" -> "pkg::msg::dds_::Type_"
  const std::size_t a = ros_type.find('/');
  const std::size_t b = ros_type.rfind('/');
  if (a == std::string::npos) return ros_type;
  const std::string pkg = ros_type.substr(0, a);
  const std::string ns = a == b ? std::string("msg") : ros_type.substr(a + 1, b - a - 1);
  return pkg + "::" + ns + "::dds_::" + ros_type.substr(b + 1) + "_";
}

std::string offered_qos_profiles_yaml(const Qos& q) {
  // RMW_DURATION_INFINITE of Humble's rmw: {INT64_MAX / 1e9 s, the remainder ns}.
  const char* infinite = "\n    sec: 9223372036\n    nsec: 854775807";
  std::string y = "- history: 1\n  depth: " + std::to_string(q.depth);
  y += "\n  reliability: ";
  y += q.reliability == Reliability::reliable ? "1" : "2";
  y += "\n  durability: ";
  y += q.durability == Durability::transient_local ? "1" : "2";
  y += std::string("\n  deadline:") + infinite;
  y += std::string("\n  lifespan:") + infinite;
  y += "\n  liveliness: 1";
  y += std::string("\n  liveliness_lease_duration:") + infinite;
  y += "\n  avoid_ros_namespace_conventions: false";
  return y;
}

}  // namespace corral::ros2
