// SPDX-License-Identifier: Apache-2.0
// corral launch: world, decision, target and every hunter as separate processes on this
// host, each `corral ROLE ...` (so `ps` shows which is which), one log file each and
// prefixed live output; stops everything on Ctrl-C or when any child dies.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "common.h"
#include "corral/bus/bus.h"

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
  std::string strategy;          // --strategy X: --set strategy=X
  std::string discovery_server;  // HOST:PORT for every child, or "auto": start one
  double lease_s = 0;            // the children's --lease (0: 3 s in lockstep, their default else)
  std::string profile;
  std::string security;
  int startup_s = 60;
  bool quiet = false;
  bool record = false;
  int nice = 0;
  std::string on_failure = "stop";   // stop | continue | restart (docs/FAULTS.md)
  int max_missed = -1;               // the world's --max-missed (-1: its default)
  std::vector<std::string> cut_obs;  // hidden test hook, passed to the world
};

/// The fd number the world finds the launcher's request pipe on (--supervisor-fd).
constexpr int kSupervisorFd = 100;

struct Child {
  std::string name;     // "world", "decision", "target", "vehicle 3"
  std::string program;  // what to exec; empty: this corral binary
  std::vector<std::string> argv;
  pid_t pid = -1;
  int out_fd = -1;
  bool exited = false;
  int status = 0;
  std::thread pump;
  int pass_fd = -1;      // inherited by the child as kSupervisorFd (the world only)
  bool handled = false;  // its end was expected (a kill event) or dealt with (continue / restart)
  int restarts = 0;
};

std::mutex g_out_mu;
int g_child_nice = 0;  // --nice: the children's niceness (0: inherited)

std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("corral") : p.string();
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" +
           (strsignal(sig) ? strsignal(sig) : "?") + ")";
  }
  return "ended";
}

/// The first domain id in [1, 232] whose lock file this launcher can hold.
int pick_domain(int& lock_fd) {
  const int start = 1 + static_cast<int>(::getpid() % 200);
  for (int n = 0; n < 232; ++n) {
    const int d = 1 + (start - 1 + n) % 232;
    const std::string path = bus::domain_lock_path(d);  // held shared by every participant on d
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
    if (n.rfind("fastrtps_", 0) == 0 || n.rfind("fast_datasharing", 0) == 0 ||
        n.rfind("sem.fastrtps_", 0) == 0)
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
    if (g_child_nice != 0 && ::setpriority(PRIO_PROCESS, 0, g_child_nice) != 0) {
      const char msg[] =
          "corral launch: --nice: cannot set the priority (needs root or CAP_SYS_NICE); running at "
          "the inherited one\n";
      (void)!::write(pipefd[1], msg, sizeof msg - 1);
    }
    ::dup2(pipefd[1], 1);
    ::dup2(pipefd[1], 2);
    if (c.pass_fd >= 0) ::dup2(c.pass_fd, kSupervisorFd);  // dup2 clears close-on-exec
    std::vector<char*> av;
    for (auto& s : c.argv) av.push_back(const_cast<char*>(s.c_str()));
    av.push_back(nullptr);
    ::execv(c.program.empty() ? exe.c_str() : c.program.c_str(), av.data());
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
  g_child_nice = a.nice;
  {
    // Two pipes and a log per child, and each child's sockets: the soft limit of open
    // files up to the hard one (children inherit it), so that 64 hunters never meet 1024.
    struct rlimit rl {};
    if (::getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
      rl.rlim_cur = rl.rlim_max;
      (void)::setrlimit(RLIMIT_NOFILE, &rl);
    }
  }
  // Bad input is found here, before any process starts or anything is written.
  const Scenario s = load_scenario(a.scenario, a.sets);
  if (!a.clock.empty() && !clock_from_string(a.clock))
    throw BadInput("--clock " + a.clock + ": expected realtime or lockstep");
  if (!a.security.empty())  // before anything starts
    check_key_store(a.security, s,
                    a.record ? std::vector<std::string>{"observer"} : std::vector<std::string>{});
  if (a.discovery_server == "auto" && !fs::exists("/usr/bin/fast-discovery-server"))
    throw BadInput(
        "--discovery-server auto: /usr/bin/fast-discovery-server is missing (Debian package "
        "fastdds-tools)");
  if (a.on_failure != "stop" && a.on_failure != "continue" && a.on_failure != "restart")
    throw BadInput("--on-failure " + a.on_failure + ": expected stop, continue or restart");
  int lock_fd = -1;
  const int domain = a.domain >= 0 ? a.domain : pick_domain(lock_fd);
  const std::string dir = make_out_dir(a.out, s.name);
  fs::create_directories(fs::path(dir) / "logs");
  const std::string exe = self_exe();
  const auto shm_before = shm_entries();

  std::vector<std::string> common = {"--domain", std::to_string(domain), "--startup-timeout",
                                     std::to_string(a.startup_s)};
  // The participants' lease. Fast DDS 2.9.1 asserts now and then in its remote-lease
  // timer (PDP.cpp:1140, `GUID_t::unknown() != remote_participant->m_guid`) when a
  // participant goes away, and a short lease runs that timer five times as often. In
  // lockstep nothing waits on the lease (a vehicle killed by an event is the world's to
  // declare; a silent one stalls the run), so lockstep runs take 3 s unless --lease says
  // otherwise; realtime keeps the short default (a dead hunter noticed within 1 s).
  const bool lockstep_run =
      (a.clock.empty() ? s.clock : *clock_from_string(a.clock)) == ClockMode::lockstep;
  const double lease = a.lease_s > 0 ? a.lease_s : lockstep_run ? 3.0 : 0.0;
  if (lease > 0) common.insert(common.end(), {"--lease", std::to_string(lease)});
  if (!a.profile.empty()) common.insert(common.end(), {"--profile", a.profile});
  if (!a.security.empty()) common.insert(common.end(), {"--security", a.security});
  // A discovery server: with many processes simple discovery floods every participant
  // with every endpoint; a server sends each client only the endpoints it matches.
  std::unique_ptr<Child> server;
  if (a.discovery_server == "auto") {
    const int port = 21000 + domain;  // one per domain, so that launches side by side do not meet
    server = std::make_unique<Child>();
    server->name = "discovery server";
    server->program = "/usr/bin/fast-discovery-server";
    server->argv = {"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
                    std::to_string(port)};
    // UDP only, no shared memory (deploy/dds/discovery-server-host.xml; -l and -p win).
    const fs::path server_profile =
        fs::path(CORRAL_SOURCE_DIR) / "deploy" / "dds" / "discovery-server-host.xml";
    if (fs::exists(server_profile))
      server->argv.insert(server->argv.end(), {"-x", server_profile.string()});
    common.insert(common.end(), {"--discovery-server", "127.0.0.1:" + std::to_string(port)});
  } else if (!a.discovery_server.empty()) {
    common.insert(common.end(), {"--discovery-server", a.discovery_server});
  }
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
  if (a.max_missed >= 0) world.insert(world.end(), {"--max-missed", std::to_string(a.max_missed)});
  for (const auto& x : a.cut_obs) world.insert(world.end(), {"--cut-obs", x});
  // The world asks for kills and starts at scenario events on this pipe (fleet.h).
  int sup[2] = {-1, -1};
  if (::pipe2(sup, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  ::fcntl(sup[0], F_SETFL, O_NONBLOCK);
  world.insert(world.end(), {"--supervisor-fd", std::to_string(kSupervisorFd)});
  add("world", world);
  kids.back()->pass_fd = sup[1];
  add("decision", {"decision"});
  add("target", {"target"});
  for (int id : s.hunter_ids())
    add("vehicle " + std::to_string(id), {"vehicle", "--id", std::to_string(id)});

  {
    std::lock_guard<std::mutex> l(g_out_mu);
    std::fprintf(stderr, "corral launch: %s, %zu processes on domain %d, output %s\n",
                 s.name.c_str(), kids.size(), domain, dir.c_str());
  }
  if (server) spawn(*server, exe, fs::path(dir) / "logs" / "discovery-server.log", true);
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
      if (server && server->pid == pid) server->exited = true;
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

  ::close(sup[1]);  // the world holds the write end now
  auto log_path = [&](const std::string& name) {
    std::string file = name;
    std::replace(file.begin(), file.end(), ' ', '-');
    return fs::path(dir) / "logs" / (file + ".log");
  };
  auto say = [&](const std::string& text) {
    std::lock_guard<std::mutex> l(g_out_mu);
    std::fprintf(stderr, "corral launch: %s\n", text.c_str());
  };
  // A fresh process in place of `old` (same role and arguments, plus `extra`).
  auto respawn = [&](const Child& old, const std::vector<std::string>& extra) {
    auto c = std::make_unique<Child>();
    c->name = old.name;
    c->argv = old.argv;
    c->argv.insert(c->argv.end(), extra.begin(), extra.end());
    c->restarts = old.restarts + 1;
    spawn(*c, exe, log_path(c->name), a.quiet);
    kids.push_back(std::move(c));
  };
  std::string sup_buf;
  auto serve_world = [&] {
    char tmp[512];
    for (;;) {
      const ssize_t n = ::read(sup[0], tmp, sizeof tmp);
      if (n <= 0) break;
      sup_buf.append(tmp, static_cast<std::size_t>(n));
    }
    std::size_t nl;
    while ((nl = sup_buf.find('\n')) != std::string::npos) {
      std::istringstream line(sup_buf.substr(0, nl));
      sup_buf.erase(0, nl + 1);
      std::string verb, role;
      int id = 0;
      long long tick = -1;
      line >> verb >> role >> id >> tick;
      const std::string name = "vehicle " + std::to_string(id);
      Child* cur = nullptr;
      for (auto& c : kids)
        if (c->name == name) cur = c.get();  // the newest of that name
      if (!cur || role != "vehicle") continue;
      if (verb == "kill" && !cur->exited) {
        cur->handled = true;
        ::kill(cur->pid, SIGKILL);
        say(name + " (pid " + std::to_string(cur->pid) +
            ") killed at the world's request (scenario kill event)");
      } else if (verb == "start") {
        if (!cur->exited) {  // not reaped yet: it was SIGKILLed, wait for it
          cur->handled = true;
          ::waitpid(cur->pid, &cur->status, 0);
          cur->exited = true;
        }
        Child base = {};
        base.name = cur->name;
        base.argv = cur->argv;
        // Drop a previous --rejoin-tick: the new one is appended.
        for (std::size_t i = 0; i + 1 < base.argv.size(); ++i)
          if (base.argv[i] == "--rejoin-tick") {
            base.argv.erase(base.argv.begin() + static_cast<long>(i),
                            base.argv.begin() + static_cast<long>(i) + 2);
            break;
          }
        base.restarts = cur->restarts;
        respawn(base, {"--rejoin-tick", std::to_string(tick)});
        say(name + " started again at the world's request (scenario revive event at tick " +
            std::to_string(tick) + ")");
      }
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
    serve_world();
    if (g_stop.load() && !stopping) {
      stopping = true;
      std::fprintf(stderr, "corral launch: interrupted; stopping every process\n");
      ::kill(world_c->pid, SIGTERM);  // the world marks the result interrupted and says finish
    }
    if (world_c->exited) break;
    std::vector<Child*> to_restart;
    for (auto& c : kids) {
      if (c.get() == world_c || !c->exited || stopping || c->handled) continue;
      // Status 0: it finished on the world's word (the world may still be writing).
      if (WIFEXITED(c->status) && WEXITSTATUS(c->status) == 0) continue;
      // A child that ends before the world is a fault (the world has not said finish).
      const std::string what =
          c->name + " (pid " + std::to_string(c->pid) + ") " + describe(c->status);
      if (a.on_failure == "continue") {
        c->handled = true;
        say(what + "; the run goes on without it (--on-failure continue)");
        continue;
      }
      if (a.on_failure == "restart" && c->restarts < 3) {
        c->handled = true;
        say(what + "; starting it again (--on-failure restart)");
        to_restart.push_back(c.get());
        continue;
      }
      failure = what;
      break;
    }
    for (Child* c : to_restart) respawn(*c, {});
    if (!failure.empty()) break;
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (!failure.empty()) {
    std::fprintf(stderr, "corral launch: %s before the run ended; stopping the rest\n",
                 failure.c_str());
    signal_all(SIGTERM, true);
    wait_all(seconds(5));
    signal_all(SIGKILL, true);
    wait_all(seconds(2));
    rc = kFault;
    // A process that refused to start on bad input (a bad key store, security not
    // active) makes the launch bad input too.
    for (auto& c : kids)
      if (c->exited && WIFEXITED(c->status) && WEXITSTATUS(c->status) == kBadInput &&
          failure.find(c->name) == 0)
        rc = kBadInput;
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
      if (c.get() != world_c && c->exited && !c->handled &&
          !(WIFEXITED(c->status) && (WEXITSTATUS(c->status) == 0 || stopping)))
        std::fprintf(stderr, "corral launch: %s %s\n", c->name.c_str(),
                     describe(c->status).c_str());
  }
  if (server) {  // last: everyone else has gone
    if (!server->exited) ::kill(server->pid, SIGTERM);
    for (int n = 0; n < 300 && !server->exited; ++n) {
      if (::waitpid(server->pid, nullptr, WNOHANG) == server->pid)
        server->exited = true;
      else
        std::this_thread::sleep_for(milliseconds(10));
    }
    if (!server->exited) {
      ::kill(server->pid, SIGKILL);
      ::waitpid(server->pid, nullptr, 0);
    }
    if (server->pump.joinable()) server->pump.join();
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
  ::close(sup[0]);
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
  cmd->add_option("SCENARIO", a->scenario, "scenario YAML file");
  cmd->add_option("--clock", a->clock, "lockstep | realtime (default: the scenario's clock:)");
  cmd->add_option("--lease", a->lease_s,
                  "every process's DDS lease (s; default: 3 in lockstep, 0.6 in realtime, where a\n"
                  "dead hunter must be noticed within 1 s)")
      ->check(CLI::Range(0.2, 600.0));
  cmd->add_option("--rate", a->rate, "realtime: times real time (default 1)")
      ->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--domain", a->domain, "DDS domain id (default: a free one)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--out", a->out, "output folder (default: a new folder under runs/)");
  cmd->add_option("--set", a->sets, "override a scenario key, KEY=VALUE (repeatable; the world's)");
  cmd->add_option("--strategy", a->strategy,
                  "improved_apf | classic_apf | parallel_guidance | contract_net (shorthand for "
                  "--set strategy=...)");
  cmd->add_option(
      "--security", a->security,
      "DDS Security key store (`corral security init DIR`), passed to every process as\n"
      "--security DIR; every identity's files are checked before anything starts");
  cmd->add_option(
      "--discovery-server", a->discovery_server,
      "HOST:PORT of a Fast DDS discovery server for every process (`fastdds discovery\n"
      "-i 0 -l HOST -p PORT`; see docs/DEPLOY.md), or `auto`: start one\n"
      "(fast-discovery-server on 127.0.0.1, port 21000 + domain) and stop it at the end;\n"
      "for many processes (64 hunters), where simple discovery floods every participant");
  cmd->add_option("--nice", a->nice,
                  "niceness of every process (-20..19; negative raises the priority, needs root):\n"
                  "realtime runs of many processes on a loaded machine keep their 10 Hz loop")
      ->check(CLI::Range(-20, 19));
  cmd->add_option("--profile", a->profile, "Fast DDS XML profiles file for every process")
      ->check(CLI::ExistingFile);
  cmd->add_option("--startup-timeout", a->startup_s,
                  "seconds for every process to match (default 60)");
  cmd->add_flag("--json", a->json, "print result.json's object last");
  cmd->add_flag("--record", a->record,
                "record every topic into OUT/run.db (a `corral record` child; docs/RECORDING.md)");
  cmd->add_flag("-q,--quiet", a->quiet,
                "do not echo the processes' output (it is still in the logs)");
  cmd->add_option(
         "--on-failure", a->on_failure,
         "when a process other than the world dies before the end: stop (everything, exit 3;\n"
         "the default), continue (without it: the world declares a hunter lost and the\n"
         "hunt goes on), restart (start it again, up to 3 times: it rejoins)")
      ->check(CLI::IsMember({"stop", "continue", "restart"}));
  cmd->add_option("--max-missed", a->max_missed, "realtime: the world's --max-missed (default 5)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--cut-obs", a->cut_obs,
                  "test hook: the world stops observing vehicle ID from TICK")
      ->group("");
  cmd->callback([a] {
    if (!a->strategy.empty()) a->sets.push_back("strategy=" + a->strategy);
    g_exit = launch(*a);
  });
}

}  // namespace corral::cli
