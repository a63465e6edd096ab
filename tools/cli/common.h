// SPDX-License-Identifier: Apache-2.0
/// @file common.h
/// Shared pieces of the `corral` subcommands: exit codes, signals, scenario loading.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "corral/common/scenario.h"
#include "corral/scenario/loader.h"

namespace corral::cli {

/// Exit status (scenario-format.md "Exit status").
enum Exit : int { kOk = 0, kNotCaptured = 1, kBadInput = 2, kFault = 3, kInterrupted = 130 };

/// The subcommand's exit status, set by its callback.
extern int g_exit;

/// Bad input or set-up found by a command: printed as one line, exit 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Set by SIGINT / SIGTERM.
extern std::atomic<bool> g_stop;
void install_signal_handlers();

/// The command line as typed, for run.json.
extern std::vector<std::string> g_argv;
std::string command_line();

/// Loads SCENARIO (or the compiled-in default when empty) with the --set overrides. Its
/// warnings (docs/SCENARIO.md "Warnings") go to `warnings` when given, else to stderr.
/// @throws scenario::ScenarioError
Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets,
                       std::vector<std::string>* warnings = nullptr);

/// A fresh output folder: `out` when given (created), else runs/NAME-YYYYmmdd-HHMMSS.
std::string make_out_dir(const std::string& out, const std::string& name);

/// Every identity a launch of `s` starts, and the tools' identities named in `tools`
/// (`inject`, the operator's; `observer`, of record and view), checked in the key store
/// DIR (cmd_security.cpp).
/// @throws BadInput naming the file and what is wrong.
void check_key_store(const std::string& dir, const Scenario& s,
                     const std::vector<std::string>& tools = {});

/// True when standard error is a terminal (progress bars).
bool stderr_is_tty();

/// A progress bar for long work, on a terminal only (quiet when not a terminal).
class Progress {
 public:
  explicit Progress(bool on) : on_(on), t0_(std::chrono::steady_clock::now()) {}
  /// Prints "[=====     ] done/total WHAT  elapsed" on standard error (when `on`).
  void update(int done, int total, const char* what = "trials") {
    if (!on_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const int width = 30;
    const int fill = total ? done * width / total : width;
    std::fprintf(stderr, "\r[%.*s%*s] %d/%d %s  %.1f s", fill,
                 "==============================", width - fill, "", done, total, what, el);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace corral::cli
