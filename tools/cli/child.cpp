// SPDX-License-Identifier: Apache-2.0
#include "child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace corral::cli {

namespace {

/// Copies the lines of `fd` into `log_path` and to `sink` until the child closes it.
void pump(int fd, const ChildSpec& spec, std::string log_path, LineSink sink) {
  std::ofstream log(log_path, std::ios::app);
  std::string buf;
  char tmp[4096];
  for (;;) {
    const ssize_t n = ::read(fd, tmp, sizeof tmp);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    buf.append(tmp, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = buf.find('\n')) != std::string::npos) {
      const std::string line = buf.substr(0, nl);
      buf.erase(0, nl + 1);
      log << line << '\n';
      log.flush();
      if (sink) sink(spec, line);
    }
  }
  if (!buf.empty()) {
    log << buf << '\n';
    if (sink) sink(spec, buf);
  }
  ::close(fd);
  log.close();
  // A log that could not be written whole (a full disk) never passes for whole: it is
  // kept under LOG.incomplete (the launcher lists it in result.json's missing outputs).
  if (log.fail()) {
    std::error_code ec;
    std::filesystem::rename(log_path, log_path + ".incomplete", ec);
  }
}

/// After fork(), in the child: only async-signal-safe calls (the parent's threads may hold
/// any lock), everything it needs prepared before the fork.
[[noreturn]] void exec_child(const char* prog, char* const* argv, int out_fd, int pass_fd, int nice,
                             pid_t parent) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(130);
  if (nice != 0 && ::setpriority(PRIO_PROCESS, 0, nice) != 0) {
    static const char msg[] =
        "corral launch: --nice: cannot set the priority (needs root or CAP_SYS_NICE); running "
        "at the inherited one\n";
    (void)!::write(out_fd, msg, sizeof msg - 1);
  }
  ::dup2(out_fd, 1);
  ::dup2(out_fd, 2);
  if (pass_fd >= 0) ::dup2(pass_fd, kSupervisorFd);  // dup2 clears close-on-exec
  ::execv(prog, argv);
  static const char fail[] = "corral launch: exec failed\n";
  (void)!::write(2, fail, sizeof fail - 1);
  ::_exit(127);
}

}  // namespace

Child::Child(ChildSpec spec, const std::string& exe, const std::string& log_path, LineSink sink,
             int pass_fd, int nice)
    : spec_(std::move(spec)) {
  const std::string prog = spec_.program.empty() ? exe : spec_.program;
  std::vector<char*> argv;  // built before fork(): the child must not allocate
  for (auto& s : spec_.argv) argv.push_back(s.data());
  argv.push_back(nullptr);
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0)
    throw std::runtime_error("cannot start " + spec_.name + ": pipe: " + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    throw std::runtime_error("cannot start " + spec_.name + ": fork: " + std::strerror(err));
  }
  if (pid == 0) exec_child(prog.c_str(), argv.data(), pipefd[1], pass_fd, nice, parent);
  ::close(pipefd[1]);
  pid_ = pid;
  try {
    pump_ = std::thread(pump, pipefd[0], spec_, log_path, std::move(sink));
  } catch (const std::exception& e) {  // no thread left (a pids limit): stop the child
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    exited_ = true;
    ::close(pipefd[0]);
    throw std::runtime_error("cannot start " + spec_.name + ": " + e.what());
  }
}

void Child::signal(int sig) const {
  if (!exited_ && pid_ > 0) ::kill(pid_, sig);
}

void Child::reap(bool kill) {
  if (!exited_ && pid_ > 0) {
    if (kill) ::kill(pid_, SIGKILL);
    int st = 0;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    ended(st);
  }
  if (pump_.joinable()) pump_.join();
}

Child::~Child() {
  reap(true);
}

}  // namespace corral::cli
