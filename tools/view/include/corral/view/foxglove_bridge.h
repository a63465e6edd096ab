// SPDX-License-Identifier: Apache-2.0
/// @file foxglove_bridge.h
/// `corral view --foxglove PORT`: the run on a DDS domain served over the Foxglove
/// WebSocket protocol (foxglove.h). It reads what the viewer reads (corral/scenario,
/// corral/truth, corral/decision) and serves the standard ROS 2 views of every tick
/// (corral/ros2/views.h: /clock, /tf, /corral/markers, the poses and twists) with their
/// ros2msg schemas, corral's /corral/truth and /corral/decision (omgidl schema), and a
/// `time` message per tick. Times: the run's start wall time + the tick's sim time, as
/// in an MCAP recording. A new run on the domain replaces the channels. A new subscription
/// first gets the channel's recent history (FoxgloveBridgeArgs::history).
#pragma once

#include <atomic>
#include <memory>

#include "corral/bus/bus.h"
#include "corral/view/foxglove.h"

namespace corral::view {

struct FoxgloveBridgeArgs {
  bus::BusOptions bus;
  foxglove::ServerOptions server;
  /// Messages each per-tick channel keeps for a new subscription (foxglove::ChannelSpec::
  /// history): a client that subscribes a little after the run started (or joins late)
  /// still gets the ticks before, up to this many. The markers keep 1 (the latched scene).
  std::size_t history = 200;
  const std::atomic<bool>* stop = nullptr;
};

class FoxgloveBridge {
 public:
  /// Listens (@throws foxglove::ServerError) and joins the domain (@throws bus::BusError).
  explicit FoxgloveBridge(const FoxgloveBridgeArgs& a);
  ~FoxgloveBridge();
  int port() const;
  /// Serves until *stop.
  void run();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace corral::view
