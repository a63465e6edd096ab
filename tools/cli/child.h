// SPDX-License-Identifier: Apache-2.0
/// @file child.h
/// One process `corral launch` started: its own process group (Ctrl-C reaches the launcher
/// only, which stops the children in order), dies with the launcher (PR_SET_PDEATHSIG), its
/// output line by line into its log file and, prefixed with its name, to the terminal. RAII:
/// a Child that goes out of scope still running is killed and reaped, its output drained.
#pragma once

#include <sys/types.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "launch_plan.h"

namespace corral::cli {

/// Where a child's output lines go besides its log: `line` is one line, without "\n".
using LineSink = std::function<void(const ChildSpec& c, const std::string& line)>;

class Child {
 public:
  /// Starts `spec` (program: `exe` when the spec has none) with output to `log_path`.
  /// `pass_fd` >= 0 becomes the child's kSupervisorFd. `nice` != 0: its niceness.
  /// @throws std::runtime_error (naming the child and the cause) when it cannot start:
  ///   the caller stops what it started and exits 3.
  Child(ChildSpec spec, const std::string& exe, const std::string& log_path, LineSink sink,
        int pass_fd, int nice);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  const ChildSpec& spec() const { return spec_; }
  pid_t pid() const { return pid_; }
  bool exited() const { return exited_; }
  int status() const { return status_; }
  /// Marks it ended with `status` (the launcher reaps every child with waitpid(-1)).
  void ended(int status) {
    exited_ = true;
    status_ = status;
  }
  void signal(int sig) const;
  /// Waits for its end (SIGKILL first when `kill`) and for its output to drain.
  void reap(bool kill);

 private:
  ChildSpec spec_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::thread pump_;
};

}  // namespace corral::cli
