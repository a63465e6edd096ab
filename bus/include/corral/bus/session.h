// SPDX-License-Identifier: Apache-2.0
/// @file session.h
/// What every corral process does around its loop: take the run's settings from the
/// world (the resolved scenario on a transient-local topic), announce readiness, follow
/// the world's control (finish), and report its counters at the end.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "corral.h"
#include "corral/bus/bus.h"
#include "corral/common/scenario.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

/// The settings of a run, as the world resolved them (overrides included).
struct RunSettings {
  Scenario scenario;
  ClockMode clock = ClockMode::lockstep;
  double rate = 1.0;
  int max_missed = 5;
  std::string run_id;
};

/// FNV-1a 64 of a text, as 16 hex digits (the scenario file's digest).
std::string digest(const std::string& text);

enum StatusState : int { kReady = 1, kFinished = 2, kFailed = 3 };
enum ControlKind : int { kFinish = 1, kAbort = 2 };

class Session {
 public:
  Session(const BusOptions& opt, const std::string& role, int vid);
  ~Session();

  Participant& participant() { return *p_; }
  Signal& signal() { return p_->signal(); }

  /// World: publishes the settings (the resolved scenario as YAML, durable).
  void publish_settings(const RunSettings& rs, const std::string& source_name,
                        const std::string& source_text);

  /// Others: waits for the world's settings. With `local_path` (a --scenario file) its
  /// text must be the one the world loaded. @throws BusError (bad_input) on a mismatch,
  /// on timeout or a stop.
  RunSettings await_settings(const std::string& local_path, std::chrono::seconds timeout,
                             const std::atomic<bool>& stop);

  void status(int state, const std::string& detail = {});
  /// With security on: throws BusError (bad_input) unless a peer was authenticated;
  /// logs the security state once. Called by status(kReady); the world calls it itself.
  void verify_security();
  /// {"secure", "guid_prefix", "samples_by_sender", "participant_names", ...}: added to
  /// every report as "dds", and by the world under run.dds.
  nlohmann::json security_json() const;
  std::string participant_prefix() const;
  void report(const std::string& json);

  /// True once the world said finish (or abort); its tick and code.
  bool finished();
  std::int64_t finish_tick() const { return finish_tick_; }
  int finish_code() const { return finish_code_; }

  /// The world side: control and status topics.
  void send_finish(std::int64_t tick, int code, const std::string& reason);
  /// The world side: any control message (run-time events in force, rejections).
  void send_control(msg::ControlMsg& m) { control_w_->write(m); }
  /// The world side: run-time event requests (`corral inject`) received so far.
  void take_requests(std::vector<msg::ControlMsg>& out) {
    if (inject_r_) inject_r_->drain(out);
  }

  /// Others: the run-time events in force (control kind 3) and rejected requests (kind
  /// 5) received since the last call (finished() reads the control topic and keeps them).
  void take_events(std::vector<msg::ControlMsg>& out) {
    (void)finished();
    for (auto& m : events_) out.push_back(std::move(m));
    events_.clear();
  }

  Reader<msg::StatusMsg>& status_reader() { return *status_r_; }
  /// The control reader's bit (a wait that must notice `finish` includes it).
  std::uint64_t control_bit() const { return control_r_ ? control_r_->bit() : Signal::kAll; }
  Reader<msg::ReportMsg>& report_reader() { return *report_r_; }

 private:
  std::unique_ptr<Participant> p_;
  std::string role_;
  int vid_;
  std::unique_ptr<Writer<msg::ScenarioMsg>> scenario_w_;
  std::unique_ptr<Reader<msg::ScenarioMsg>> scenario_r_;
  std::unique_ptr<Writer<msg::StatusMsg>> status_w_;
  std::unique_ptr<Reader<msg::StatusMsg>> status_r_;
  std::unique_ptr<Writer<msg::ControlMsg>> control_w_;
  std::unique_ptr<Reader<msg::ControlMsg>> control_r_;
  std::unique_ptr<Writer<msg::ReportMsg>> report_w_;
  std::unique_ptr<Reader<msg::ReportMsg>> report_r_;
  bool security_logged_ = false;
  std::unique_ptr<Reader<msg::ControlMsg>> inject_r_;
  std::vector<msg::ControlMsg> events_;
  bool finished_ = false;
  std::int64_t finish_tick_ = -1;
  int finish_code_ = 0;
};

}  // namespace corral::bus
