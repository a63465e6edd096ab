// SPDX-License-Identifier: Apache-2.0
/// @file mcap_export.h
/// `corral export RUN.db --mcap OUT.mcap`: a recording as an MCAP file that Foxglove,
/// Lichtblick and rosbag2 open (layout: corral/mcap/run_writer.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/mcap/run_writer.h"
#include "corral/ros2/views.h"
#include "corral/world/world.h"

namespace corral::record {

struct McapExportResult {
  std::int64_t ticks = 0;  ///< ticks written
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;  ///< size of the file
  std::uint32_t channels = 0;
};

/// One run's MCAP file as corral writes it, from a recording (export_mcap) or live
/// (`corral record --format mcap|both`, mcap_record.h): both give the same messages in
/// the same order for the same samples. Per tick k: the standard ROS 2 views, then
/// /corral/truth (the world's TruthMsg), then /corral/decision of tick k if there is one.
class McapRunFile {
 public:
  /// Opens `path` (as PATH.part until close()) for a run of `s` whose tick 0 is at
  /// `start_wall_ns` (ns since the epoch). @throws mcap::McapError
  McapRunFile(const std::string& path, const Scenario& s, std::uint64_t start_wall_ns);
  /// Tick m.tick_k(): its views, with the slots of the decision that steers it (the
  /// decision of the tick written before; empty when none), and its truth sample.
  void tick(const msg::TruthMsg& m, const std::vector<msg::SlotMsg>& slots);
  /// The decision of the tick written last, as the sample that went on the wire.
  void decision(const msg::DecisionMsg& m);
  /// Summary, footer, PATH.part renamed to PATH. @throws mcap::McapError
  McapExportResult close();

 private:
  std::string path_;
  world::World w_;
  mcap::RunWriter rw_;
  std::uint16_t truth_ch_, dec_ch_;
  std::int64_t ticks_ = 0;
  std::vector<std::uint8_t> cdr_;
};

/// Writes OUT from the recording RUN (a .db of `corral record` / `corral launch --record`):
/// for every tick of the truth table, the standard ROS 2 views (/clock, /tf,
/// /corral/markers, /corral/target/pose, /corral/hunter_<id>/pose and cmd_vel), and
/// corral's own /corral/truth and /corral/decision rebuilt from their tables as the
/// samples that went on the wire (CDR of corral.idl's TruthMsg and DecisionMsg, schema
/// encoding omgidl with corral.idl's text). log_time = publish_time = the world's wall
/// time at tick 0 (truth.src_wall_ns) + the tick's sim time. OUT is written through
/// OUT.part, renamed at the end. @throws DbError, std::runtime_error (bad input: not a
/// recording, no scenario YAML), mcap::McapError (cannot write)
McapExportResult export_mcap(const std::string& run, const std::string& out);

/// corral.idl's text, compiled in: the `omgidl` schema of corral's own topics in an MCAP
/// file or on a Foxglove channel (schema name: the PubSubType's getName()).
const std::string& corral_idl_text();

/// The standard views of one tick from the world's TruthMsg (poses, commands, stage),
/// the slots of the decision that steers it (the decision of the tick before; empty when
/// not hunting), and the obstacles where `w` (the run's scenario) puts them at that tick.
/// For live recording as for export: the recorder has the same samples.
ros2::TickView truth_view(const msg::TruthMsg& m, const std::vector<msg::SlotMsg>& slots,
                          const world::World& w);

}  // namespace corral::record
