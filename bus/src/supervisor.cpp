// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/supervisor.h"

#include <sstream>

namespace corral::bus {

std::string encode(const SupervisorRequest& r) {
  if (r.kind == SupervisorRequest::kill) return "kill vehicle " + std::to_string(r.vehicle) + "\n";
  return "start vehicle " + std::to_string(r.vehicle) + " " + std::to_string(r.tick) + "\n";
}

std::optional<SupervisorRequest> parse_supervisor_line(const std::string& line) {
  std::istringstream in(line);
  std::string verb, role, rest;
  SupervisorRequest r;
  if (!(in >> verb >> role >> r.vehicle) || role != "vehicle" || r.vehicle <= 0)
    return std::nullopt;
  if (verb == "kill") {
    r.kind = SupervisorRequest::kill;
  } else if (verb == "start" && (in >> r.tick) && r.tick >= 0) {
    r.kind = SupervisorRequest::start;
  } else {
    return std::nullopt;
  }
  if (in >> rest) return std::nullopt;  // nothing may follow
  return r;
}

}  // namespace corral::bus
