// SPDX-License-Identifier: Apache-2.0
/// @file view.h
/// `corral view`: a live view of a run (or a replay) in a browser, over HTTP + WebSocket.
#pragma once

#include <atomic>
#include <string>

#include "corral/bus/bus.h"

namespace corral::view {

struct ViewArgs {
  bus::BusOptions bus;
  std::string bind = "127.0.0.1";  ///< listen address (localhost only by default)
  int port = 8765;                 ///< 0: any free port (printed)
  int frame_ms = 33;               ///< at most one frame per this many ms to each browser
  const std::atomic<bool>* stop = nullptr;
};

/// Serves the page and pushes frames until stopped (SIGINT / SIGTERM): returns 130.
/// @throws bus::BusError (bad_input: the port cannot be used)
int run_view(const ViewArgs& a);

}  // namespace corral::view
