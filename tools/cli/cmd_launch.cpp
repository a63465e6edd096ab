// SPDX-License-Identifier: Apache-2.0
// corral launch: world, decision, target and every hunter as separate processes on this
// host, each `corral ROLE ...` (so `ps` shows which is which), one log file each and
// prefixed live output; stops everything on Ctrl-C or when any child dies.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common.h"

namespace corral::cli {

namespace fs = std::filesystem;
using namespace std::chrono;

namespace {

struct LaunchArgs {
  std::string scenario;
  std::string clock;
  double rate = 1.0;
  int domain = -1;
  std::string out;
  bool json = false;
  std::vector<std::string> sets;
  std::string profile;
  std::string discovery_server;
  int startup_s = 60;
  bool quiet = false;
  bool record = false;
};

struct Child {
  std::string name;  // "world", "decision", "target", "vehicle 3"
  std::vector<std::string> argv;
  pid_t pid = -1;
  int out_fd = -1;
  bool exited = false;
  int status = 0;
  std::thread pump;
};

std::mutex g_out_mu;

std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("corral") : p.string();
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" + (strsignal(sig) ? strsignal(sig) : "?") + ")";
  }
  return "ended";
}

/// The first domain id in [1, 232] whose lock file this launcher can hold.
int pick_domain(int& lock_fd) {
  const int start = 1 + static_cast<int>(::getpid() % 200);
  for (int n = 0; n < 232; ++n) {
    const int d = 1 + (start - 1 + n) % 232;
    const std::string path = "/tmp/corral-domain-" + std::to_string(d) + ".lock";
    int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      lock_fd = fd;
      return d;
    }
    ::close(fd);
  }
  throw BadInput("no free DDS domain id (every /tmp/corral-domain-*.lock is held)");
}

std::set<std::string> shm_entries() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fastrtps_", 0) == 0 || n.rfind("fast_datasharing", 0) == 0 || n.rfind("sem.fastrtps_", 0) == 0)
      out.insert(n);
  }
  return out;
}

void spawn(Child& c, const std::string& exe, const fs::path& log_path, bool quiet) {
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // The child: its own process group (Ctrl-C reaches the launcher, which stops the
    // children in order), and it dies with the launcher.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(130);
    ::dup2(pipefd[1], 1);
    ::dup2(pipefd[1], 2);
    std::vector<char*> av;
    for (auto& s : c.argv) av.push_back(const_cast<char*>(s.c_str()));
    av.push_back(nullptr);
    ::execv(exe.c_str(), av.data());
    std::perror("exec");
    ::_exit(127);
  }
  ::close(pipefd[1]);
  c.pid = pid;
  c.out_fd = pipefd[0];
  c.pump = std::thread([fd = c.out_fd, name = c.name, log_path, quiet] {
    std::ofstream log(log_path, std::ios::app);
    std::string buf;
    char tmp[4096];
    for (;;) {
      const ssize_t n = ::read(fd, tmp, sizeof tmp);
      if (n <= 0) break;
      buf.append(tmp, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = buf.find('\n')) != std::string::npos) {
        const std::string line = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        log << line << '\n';
        log.flush();
        if (!quiet) {
          std::lock_guard<std::mutex> l(g_out_mu);
          std::fprintf(stderr, "[%s] %s\n", name.c_str(), line.c_str());
        }
      }
    }
    if (!buf.empty()) log << buf << '\n';
    ::close(fd);
  });
}

int launch(LaunchArgs& a) {
  install_signal_handlers();
  // Bad input is found here, before any process starts or anything is written.
  const Scenario s = load_scenario(a.scenario, a.sets);
  if (!a.clock.empty() && !clock_from_string(a.clock)) throw BadInput("--clock " + a.clock + ": expected realtime or lockstep");
  int lock_fd = -1;
  const int domain = a.domain >= 0 ? a.domain : pick_domain(lock_fd);
  const std::string dir = make_out_dir(a.out, s.name);
  fs::create_directories(fs::path(dir) / "logs");
  const std::string exe = self_exe();
  const auto shm_before = shm_entries();

  std::vector<std::string> common = {"--domain", std::to_string(domain), "--startup-timeout", std::to_string(a.startup_s)};
  if (!a.profile.empty()) common.insert(common.end(), {"--profile", a.profile});
  if (!a.discovery_server.empty()) common.insert(common.end(), {"--discovery-server", a.discovery_server});
  std::vector<std::unique_ptr<Child>> kids;
  auto add = [&](const std::string& name, std::vector<std::string> args) {
    auto c = std::make_unique<Child>();
    c->name = name;
    c->argv = {"corral"};
    c->argv.insert(c->argv.end(), args.begin(), args.end());
    c->argv.insert(c->argv.end(), common.begin(), common.end());
    kids.push_back(std::move(c));
  };
  std::vector<std::string> world = {"world", "--out", dir};
  if (!a.scenario.empty()) world.insert(world.end(), {"--scenario", a.scenario});
  if (!a.clock.empty()) world.insert(world.end(), {"--clock", a.clock});
  world.insert(world.end(), {"--rate", std::to_string(a.rate)});
  for (const auto& x : a.sets) world.insert(world.end(), {"--set", x});
  if (a.record) {
    // The recorder first; the world waits for it before tick 0 (docs/RECORDING.md).
    world.push_back("--wait-recorder");
    add("recorder", {"record", "--nice", "10", "--out", (fs::path(dir) / "run.db").string()});
  }
  add("world", world);
  add("decision", {"decision"});
  add("target", {"target"});
  for (int id : s.hunter_ids()) add("vehicle " + std::to_string(id), {"vehicle", "--id", std::to_string(id)});

  {
    std::lock_guard<std::mutex> l(g_out_mu);
    std::fprintf(stderr, "corral launch: %s, %zu processes on domain %d, output %s\n", s.name.c_str(), kids.size(),
                 domain, dir.c_str());
  }
  for (auto& c : kids) {
    std::string file = c->name;
    std::replace(file.begin(), file.end(), ' ', '-');
    spawn(*c, exe, fs::path(dir) / "logs" / (file + ".log"), a.quiet);
  }

  auto signal_all = [&](int sig, bool world_too) {
    for (auto& c : kids)
      if (!c->exited && (world_too || c->name != "world")) ::kill(c->pid, sig);
  };
  auto reap = [&] {
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return;
      for (auto& c : kids)
        if (c->pid == pid) {
          c->exited = true;
          c->status = status;
        }
    }
  };
  auto all_exited = [&] {
    for (auto& c : kids)
      if (!c->exited) return false;
    return true;
  };
  auto wait_all = [&](milliseconds limit) {
    const auto until = steady_clock::now() + limit;
    while (!all_exited() && steady_clock::now() < until) {
      reap();
      std::this_thread::sleep_for(milliseconds(10));
    }
  };

  int rc = kOk;
  std::string failure;
  bool stopping = false;
  Child* world_c = nullptr;
  for (auto& c : kids)
    if (c->name == "world") world_c = c.get();
  for (;;) {
    reap();
    if (g_stop.load() && !stopping) {
      stopping = true;
      std::fprintf(stderr, "corral launch: interrupted; stopping every process\n");
      ::kill(world_c->pid, SIGTERM);  // the world marks the result interrupted and says finish
    }
    if (world_c->exited) break;
    for (auto& c : kids) {
      if (c.get() == world_c || !c->exited || stopping) continue;
      // Status 0: it finished on the world's word (the world may still be writing).
      if (WIFEXITED(c->status) && WEXITSTATUS(c->status) == 0) continue;
      // A child that ends before the world is a fault (the world has not said finish).
      failure = c->name + " (pid " + std::to_string(c->pid) + ") " + describe(c->status);
      break;
    }
    if (!failure.empty()) break;
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (!failure.empty()) {
    std::fprintf(stderr, "corral launch: %s before the run ended; stopping the rest\n", failure.c_str());
    signal_all(SIGTERM, true);
    wait_all(seconds(5));
    signal_all(SIGKILL, true);
    wait_all(seconds(2));
    rc = kFault;
  } else {
    wait_all(seconds(5));  // the others finish on the world's word
    if (!all_exited()) {
      signal_all(SIGTERM, true);
      wait_all(seconds(3));
      signal_all(SIGKILL, true);
      wait_all(seconds(2));
    }
    const int ws = world_c->status;
    rc = WIFEXITED(ws) ? WEXITSTATUS(ws) : kFault;
    if (stopping) rc = kInterrupted;
    for (auto& c : kids)
      if (c.get() != world_c && c->exited && !(WIFEXITED(c->status) && (WEXITSTATUS(c->status) == 0 || stopping)))
        std::fprintf(stderr, "corral launch: %s %s\n", c->name.c_str(), describe(c->status).c_str());
  }
  for (auto& c : kids)
    if (c->pump.joinable()) c->pump.join();
  // Shared-memory segments our children left (none with the default UDP profile).
  for (const auto& n : shm_entries())
    if (!shm_before.count(n)) {
      std::error_code ec;
      fs::remove(fs::path("/dev/shm") / n, ec);
    }
  if (lock_fd >= 0) ::close(lock_fd);
  if (a.json) {
    std::ifstream f(fs::path(dir) / "result.json");
    if (f) {
      std::stringstream ss;
      ss << f.rdbuf();
      std::string t = ss.str();
      // One line, as the contract wants it last on standard output.
      auto j = nlohmann::json::parse(t, nullptr, false);
      if (!j.is_discarded()) std::printf("%s\n", j.dump().c_str());
    }
  }
  std::fflush(stdout);
  return rc;
}

}  // namespace

void add_launch(CLI::App& app) {
  auto a = std::make_shared<LaunchArgs>();
  auto* cmd = app.add_subcommand(
      "launch",
      "Start world, decision, target and every hunter as separate processes on this host\n"
      "(each `corral ROLE ...`), one log file per process under OUT/logs and prefixed live\n"
      "output; wait for the outcome; stop everything on Ctrl-C or when any child dies.\n"
      "With no SCENARIO, the compiled-in default (paper-5.2). Exit: the world's (0 captured\n"
      "without collision, 1 not), 2 bad input, 3 a process died, 130 interrupted.");
  cmd->add_option("SCENARIO", a->scenario, "scenario YAML file")->check(CLI::ExistingFile);
  cmd->add_option("--clock", a->clock, "lockstep | realtime (default: the scenario's clock:)");
  cmd->add_option("--rate", a->rate, "realtime: times real time (default 1)")->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--domain", a->domain, "DDS domain id (default: a free one)")->check(CLI::Range(0, 232));
  cmd->add_option("--out", a->out, "output folder (default: a new folder under runs/)");
  cmd->add_option("--set", a->sets, "override a scenario key, KEY=VALUE (repeatable; the world's)");
  cmd->add_option("--profile", a->profile, "Fast DDS XML profiles file for every process")->check(CLI::ExistingFile);
  cmd->add_option("--discovery-server", a->discovery_server,
                  "HOST:PORT of a Fast DDS discovery server for every process\n"
                  "(`fastdds discovery -i 0 -l HOST -p PORT`; see docs/DEPLOY.md)");
  cmd->add_option("--startup-timeout", a->startup_s, "seconds for every process to match (default 60)");
  cmd->add_flag("--json", a->json, "print result.json's object last");
  cmd->add_flag("--record", a->record,
                "record every topic into OUT/run.db (a `corral record` child; docs/RECORDING.md)");
  cmd->add_flag("-q,--quiet", a->quiet, "do not echo the processes' output (it is still in the logs)");
  cmd->callback([a] { g_exit = launch(*a); });
}

}  // namespace corral::cli
