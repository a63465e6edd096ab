// SPDX-License-Identifier: Apache-2.0
/// @file supervisor.h
/// The world's requests to `corral launch` (docs/FAULTS.md), one line each on a pipe the
/// launcher gave it (`corral world --supervisor-fd N`): at a scenario kill event, "kill
/// vehicle ID"; at a revive event, "start vehicle ID TICK" (a fresh `corral vehicle --id
/// ID --rejoin-tick TICK`). The encoder (the world's side) and the parser (the launcher's)
/// side by side, pure.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace corral::bus {

struct SupervisorRequest {
  enum Kind { kill, start } kind = kill;
  int vehicle = 0;
  std::int64_t tick = -1;  ///< start: the tick the fresh process rejoins at
};

/// The line for a request, "\n" included.
std::string encode(const SupervisorRequest& r);
/// The request of one line (without its "\n"), or nullopt when it is not one.
std::optional<SupervisorRequest> parse_supervisor_line(const std::string& line);

}  // namespace corral::bus
