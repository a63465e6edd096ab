// SPDX-License-Identifier: Apache-2.0
/// @file mcap_record.h
/// Live MCAP recording (`corral record --format mcap|both`, `corral launch --record
/// --format ...`): the run's truth and decision samples written into an MCAP file as they
/// arrive, giving the messages `corral export RUN.db --mcap` gives of a SQLite recording
/// of the same samples (mcap_export.h, the same McapRunFile).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/record/mcap_export.h"
#include "corral/record/record.h"

namespace corral::record {

/// The samples of one run in arrival order into McapRunFile in the export's order. Pure
/// (no DDS): the recorder hands it what it drained.
///
/// The export writes, per truth tick k in order, the views of k with the slots of the
/// decision of the truth tick before, the truth of k, then the first decision of tick k;
/// decisions of ticks without truth are not written. Live, truth and decision come on two
/// topics from two processes in any interleaving, so a truth waits until the decision of
/// the tick written before is settled: written, or known never to come (a decision of a
/// later tick arrived: one writer's samples arrive in order), or the recording ends.
class LiveMcap {
 public:
  /// `path` is written as PATH.part until close(); `fallback_start_ns` is tick 0's wall
  /// time when the first truth carries none (the export's fallback: the scenario's arrival).
  LiveMcap(std::string path, Scenario s, std::uint64_t fallback_start_ns);
  /// A truth sample as it arrived (a tick already written or pending is ignored).
  void truth(const msg::TruthMsg& m);
  /// A decision sample as it arrived (only the first of a tick counts).
  void decision(const msg::DecisionMsg& m);
  /// Writes what is pending and closes the file. @throws mcap::McapError
  McapExportResult close();
  /// Ticks written so far.
  std::int64_t ticks() const { return ticks_; }

 private:
  void pump(bool closing);
  void write_tick(const msg::TruthMsg& m);

  std::string path_;
  Scenario s_;
  std::uint64_t fallback_start_ns_;
  std::unique_ptr<McapRunFile> file_;  // opened at the first tick written (its wall time)
  std::map<std::int64_t, msg::TruthMsg> truths_;        // pending, by tick
  std::map<std::int64_t, msg::DecisionMsg> decisions_;  // pending, by tick, the first
  std::optional<std::int64_t> last_;                    // the truth tick written last
  bool settled_ = true;                                 // its decision: written or never coming
  std::vector<msg::SlotMsg> slots_;                     // of that decision (empty: none)
  std::int64_t last_decision_ = -1;                     // the decision tick written last
  std::int64_t ticks_ = 0;
};

/// The CPU time this process has used so far (user + system), as "12.34 s CPU": the
/// recorders log it at the end, for the recording's cost (docs/RECORDING.md).
std::string cpu_time_text();

/// `corral record --format mcap`: one run into an MCAP file only (a.mcap), subscribed to
/// the world's truth, the decision, control, status and the result (no observations,
/// commands or shared states: the MCAP file holds none). Same protocol as run_record:
/// waits for the scenario, says `ready`, ends once the result and the last tick are in,
/// or on a signal (the file is closed with what arrived). Returns an exit status.
/// @throws bus::BusError, mcap::McapError
int run_record_mcap(const RecordArgs& a);

}  // namespace corral::record
