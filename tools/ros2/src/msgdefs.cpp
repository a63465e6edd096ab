// SPDX-License-Identifier: Apache-2.0
// The ROS 2 Humble `.msg` definitions of the standard types corral publishes and records,
// written for corral from the public interface definitions (common_interfaces,
// rcl_interfaces): the same fields, types, order, constants and defaults; the comments are
// corral's own. Humble and Jazzy agree on every field here (Jazzy's Marker adds the
// constant ARROW_STRIP only).
#include "corral/ros2/msgdefs.h"

#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace corral::ros2 {

namespace {

const std::map<std::string, std::string>& texts() {
  static const std::map<std::string, std::string> t = {
      {"builtin_interfaces/msg/Time",
       R"(# A point in time: whole seconds and the nanoseconds past them.
int32 sec
# In [0, 1e9).
uint32 nanosec
)"},
      {"builtin_interfaces/msg/Duration",
       R"(# A span of time: whole seconds and the nanoseconds past them.
int32 sec
# In [0, 1e9).
uint32 nanosec
)"},
      {"std_msgs/msg/Header",
       R"(# Stamp and coordinate frame of the data that follows it.
builtin_interfaces/Time stamp
string frame_id
)"},
      {"std_msgs/msg/ColorRGBA",
       R"(# A colour, each channel in [0, 1]; a is the opacity.
float32 r
float32 g
float32 b
float32 a
)"},
      {"geometry_msgs/msg/Point",
       R"(# A position in space.
float64 x
float64 y
float64 z
)"},
      {"geometry_msgs/msg/Quaternion",
       R"(# An orientation as a unit quaternion (x, y, z, w); the default is the identity.
float64 x 0
float64 y 0
float64 z 0
float64 w 1
)"},
      {"geometry_msgs/msg/Pose",
       R"(# A position and an orientation.
Point position
Quaternion orientation
)"},
      {"geometry_msgs/msg/PoseStamped",
       R"(# A pose with its stamp and frame.
std_msgs/Header header
Pose pose
)"},
      {"geometry_msgs/msg/Vector3",
       R"(# A free vector in space.
float64 x
float64 y
float64 z
)"},
      {"geometry_msgs/msg/Twist",
       R"(# Velocity: linear part and angular part.
Vector3 linear
Vector3 angular
)"},
      {"geometry_msgs/msg/Transform",
       R"(# The transform from one frame to another: translation, then rotation.
Vector3 translation
Quaternion rotation
)"},
      {"geometry_msgs/msg/TransformStamped",
       R"(# The transform from header.frame_id to child_frame_id at header.stamp.
std_msgs/Header header
string child_frame_id
Transform transform
)"},
      {"tf2_msgs/msg/TFMessage",
       R"(# A set of transforms, as /tf carries them.
geometry_msgs/TransformStamped[] transforms
)"},
      {"sensor_msgs/msg/CompressedImage",
       R"(# An image in a compressed format (format names it, e.g. png).
std_msgs/Header header
string format
uint8[] data
)"},
      {"visualization_msgs/msg/UVCoordinate",
       R"(# A texture coordinate.
float32 u
float32 v
)"},
      {"visualization_msgs/msg/MeshFile",
       R"(# A mesh given inline: its file name and its bytes.
string filename
uint8[] data
)"},
      {"visualization_msgs/msg/Marker",
       R"(# A shape for a 3-D view (rviz2, Foxglove).

int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11

int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3

std_msgs/Header header
# Namespace and id name the marker; a later marker with both replaces it.
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
# Zero: until replaced or deleted.
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
UVCoordinate[] uv_coordinates
string text
string mesh_resource
MeshFile mesh_file
bool mesh_use_embedded_materials
)"},
      {"visualization_msgs/msg/MarkerArray",
       R"(# Markers published together.
Marker[] markers
)"},
      {"rosgraph_msgs/msg/Clock",
       R"(# The time of a simulated clock, as /clock carries it (use_sim_time).
builtin_interfaces/Time clock
)"},
  };
  return t;
}

bool is_primitive(const std::string& t) {
  static const std::set<std::string> p = {"bool",   "byte",  "char",   "float32", "float64",
                                          "int8",   "uint8", "int16",  "uint16",  "int32",
                                          "uint32", "int64", "uint64", "string",  "wstring"};
  return p.count(t) != 0;
}

std::string package_of(const std::string& type) {
  return type.substr(0, type.find('/'));
}

/// The field types of a `.msg` text that are messages, as the fields spell them with the
/// package filled in ("Point" in geometry_msgs: "geometry_msgs/Point"), sorted (rosbag2
/// keeps them in a std::set).
std::set<std::string> dependencies(const std::string& text, const std::string& package) {
  std::set<std::string> deps;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string type, name;
    if (!(words >> type >> name)) continue;
    const std::size_t bracket = type.find('[');
    if (bracket != std::string::npos) type.erase(bracket);
    if (is_primitive(type)) continue;
    deps.insert(type.find('/') == std::string::npos ? package + "/" + type : type);
  }
  return deps;
}

void append_recursive(const std::string& type, std::set<std::string>& seen, std::string& out) {
  const std::string& text = msg_text(type);
  out += text;
  for (const auto& dep : dependencies(text, package_of(type))) {
    if (!seen.insert(dep).second) continue;
    out += "\n";
    out += std::string(80, '=');
    out += "\nMSG: " + dep + "\n";
    append_recursive(dep, seen, out);
  }
}

}  // namespace

std::string full_name(const std::string& type) {
  const std::size_t a = type.find('/');
  if (a == std::string::npos) return type;
  const std::size_t b = type.find('/', a + 1);
  if (b != std::string::npos) return type;
  return type.substr(0, a) + "/msg/" + type.substr(a + 1);
}

const std::string& msg_text(const std::string& type) {
  const auto it = texts().find(full_name(type));
  if (it == texts().end()) throw std::out_of_range("no .msg definition for " + type);
  return it->second;
}

std::vector<std::string> known_types() {
  std::vector<std::string> out;
  for (const auto& [name, text] : texts()) out.push_back(name);
  return out;
}

std::string ros2msg_definition(const std::string& type) {
  std::set<std::string> seen;
  std::string out;
  append_recursive(type, seen, out);
  return out;
}

}  // namespace corral::ros2
