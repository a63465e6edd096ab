// SPDX-License-Identifier: Apache-2.0
/// @file run_writer.h
/// A run as an MCAP file in rosbag2's layout (profile ros2): the standard ROS 2 views of
/// every tick (corral/ros2/views.h) on their topics, schemas `ros2msg` with the complete
/// definitions, channels `cdr` with rosbag2's `offered_qos_profiles`, and any further
/// topic the caller adds (corral's own). Times: log_time = publish_time = the run's start
/// wall time + the tick's sim time, so a player replays the run at its own pace whatever
/// the clock mode was.
///
/// Used by `corral export RUN.db --mcap` and meant for live recording: build it once the
/// scenario is known, call write_tick() per tick, close() at the end.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "corral/mcap/writer.h"
#include "corral/ros2/topics.h"
#include "corral/ros2/views.h"

namespace corral::mcap {

class RunWriter {
 public:
  /// Opens `path` (written as PATH.part until close()), adds a schema per view type and a
  /// channel per view topic of `params`. `start_wall_ns`: ns since the Unix epoch of tick 0.
  /// @throws McapError
  RunWriter(const std::string& path, ros2::ViewParams params, std::uint64_t start_wall_ns,
            WriterOptions options = {});

  /// Every view of one tick, at log time start + tick * dt_ns.
  void write_tick(const ros2::TickView& t);

  /// A further topic: `schema_name` / `schema_encoding` / `schema_text` (a schema shared by
  /// topics with the same name is written once), message encoding cdr. Returns its channel.
  std::uint16_t add_topic(const std::string& topic, const std::string& schema_name,
                          const std::string& schema_encoding, const std::string& schema_text,
                          const ros2::Qos& qos);
  /// One message of a further topic, stamped like tick `tick`'s views.
  void write(std::uint16_t channel, std::int64_t tick, const std::vector<std::uint8_t>& cdr);

  /// The log time of tick k, ns since the epoch.
  std::uint64_t log_time_ns(std::int64_t tick) const;

  void close() { w_.close(); }
  const Writer& writer() const { return w_; }
  const ros2::ViewEncoder& encoder() const { return enc_; }

 private:
  Writer w_;
  ros2::ViewEncoder enc_;
  std::uint64_t start_ns_;
  std::map<std::string, std::uint16_t> schemas_;  // schema name -> id
  std::vector<std::uint16_t> view_channels_;      // by view topic index
  std::vector<ros2::ViewMessage> scratch_;
};

}  // namespace corral::mcap
