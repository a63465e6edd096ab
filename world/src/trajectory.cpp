// SPDX-License-Identifier: Apache-2.0
#include "corral/world/trajectory.h"

#include <charconv>

namespace corral::world {

void append_number(std::string& out, double v) {
  char tmp[32];
  // std::to_chars without a precision gives the shortest representation that
  // round-trips (the "round-trip precision" of section 8).
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  out.append(tmp, r.ptr);
}

static void append_int(std::string& out, std::int64_t v) {
  char tmp[24];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  out.append(tmp, r.ptr);
}

TrajectoryWriter::TrajectoryWriter(std::ostream& os) : os_(os) {
  buf_.reserve(1 << 16);
  buf_ += header();
  buf_ += '\n';
}

TrajectoryWriter::~TrajectoryWriter() {
  flush();
}

const char* TrajectoryWriter::header() {
  return "tick,t,id,x,y,theta,v_r,v_l,u_x,u_y,stage";
}

void TrajectoryWriter::row(std::int64_t tick, double t_s, int id, const Pose& pose,
                           const WheelCommand* cmd, const char* stage) {
  append_int(buf_, tick);
  buf_ += ',';
  append_number(buf_, t_s);
  buf_ += ',';
  append_int(buf_, id);
  buf_ += ',';
  append_number(buf_, pose.x);
  buf_ += ',';
  append_number(buf_, pose.y);
  buf_ += ',';
  append_number(buf_, pose.theta);
  buf_ += ',';
  if (cmd) {
    append_number(buf_, cmd->v_r_mps);
    buf_ += ',';
    append_number(buf_, cmd->v_l_mps);
    buf_ += ',';
    append_number(buf_, cmd->u.x());
    buf_ += ',';
    append_number(buf_, cmd->u.y());
    buf_ += ',';
  } else {
    buf_ += ",,,,";
  }
  buf_ += stage;
  buf_ += '\n';
  if (buf_.size() > (1 << 16) - 256) flush();
}

void TrajectoryWriter::flush() {
  if (!buf_.empty()) os_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
  buf_.clear();
}

}  // namespace corral::world
