// SPDX-License-Identifier: Apache-2.0
// corral bench-lockstep: lockstep ticks per second of `corral launch` on a scenario,
// beside a minimal Fast DDS ping-pong round trip between two processes with the same
// participant and QoS, both measured in the same run (median of N).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <type_traits>

#include "common.h"
#include "corral.h"
#include "corral/bus/bus.h"
#include "corralPubSubTypes.h"

namespace corral::cli {

using namespace std::chrono;
namespace fs = std::filesystem;

namespace {

constexpr int kPingPongRounds = 2000;
constexpr int kBareResponders = 6;  // the reference: a bare 6-responder lockstep loop

/// The QoS of a lockstep run's per-tick topics (fleet.h tick_topic_qos in lockstep:
/// reliable, durable, no deadline, no liveliness), so that the round trip is the one a
/// tick is made of.
const bus::TopicQos kPingPongQos{true, 64, 0.0, false};

/// The pong side: echoes every sample from corral/ping on corral/pong.
template <class T, class P>
int pong(int domain, const std::string& profile) {
  bus::BusOptions o;
  o.domain = domain;
  o.profile = profile;
  o.name = "corral pong";
  bus::Participant p(o);
  auto r = p.reader<T, P>("corral/ping", kPingPongQos);
  auto w = p.writer<T, P>("corral/pong", kPingPongQos);
  bus::CloseGuard guard{p};
  std::vector<T> in;
  const auto until = steady_clock::now() + seconds(60);
  for (;;) {
    p.signal().wait_until(until, [&] { return !r->empty(); });
    if (steady_clock::now() >= until) return 3;
    in.clear();
    r->drain(in);
    for (auto& m : in) {
      if (m.tick_k() < 0) return 0;
      w->write(m);
    }
  }
}

/// Median round (s) of kPingPongRounds pings to `responders` pong processes: one sample
/// on corral/ping (read by every pong), the round ends when each has echoed it on
/// corral/pong. One responder is the classic ping-pong round trip; six is a bare lockstep
/// loop (a world and six vehicles: 12 deliveries a round) with nothing else in it.
template <class T, class P>
double ping_pong(int domain, const std::string& profile, int responders = 1) {
  // The pongs are fresh processes (exec): a fork of a process that already runs Fast DDS
  // threads would inherit a broken participant factory.
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string dom = std::to_string(domain);
  const std::string type = std::is_same<T, msg::ClockMsg>::value         ? "clock"
                           : std::is_same<T, msg::SharedStateMsg>::value ? "state"
                                                                         : "obs";
  std::vector<pid_t> children;
  for (int c = 0; c < responders; ++c) {
    const pid_t child = ::fork();
    if (child == 0) {
      if (profile.empty())
        ::execl(exe.c_str(), "corral", "bench-pong", "--domain", dom.c_str(), "--type",
                type.c_str(), (char*)nullptr);
      else
        ::execl(exe.c_str(), "corral", "bench-pong", "--domain", dom.c_str(), "--type",
                type.c_str(), "--profile", profile.c_str(), (char*)nullptr);
      ::_exit(127);
    }
    if (child > 0) children.push_back(child);
  }
  bus::BusOptions o;
  o.domain = domain;
  o.name = "corral ping";
  o.profile = profile;
  bus::Participant p(o);
  auto w = p.writer<T, P>("corral/ping", kPingPongQos);
  auto r = p.reader<T, P>("corral/pong", kPingPongQos);
  double median = -1;
  {
    bus::CloseGuard guard{p};
    p.signal().wait_until(steady_clock::now() + seconds(30),
                          [&] { return w->matched() >= responders && r->matched() >= responders; });
    std::vector<double> rtt;
    std::vector<T> in;
    T m;
    for (int i = 0; i < kPingPongRounds; ++i) {
      m.tick_k(i);
      const auto t0 = steady_clock::now();
      w->write(m);
      int echoes = 0;
      bool got = p.signal().wait_until(t0 + seconds(5), [&] {
        in.clear();
        r->drain(in);
        for (const auto& x : in) echoes += x.tick_k() == i;
        return echoes >= responders;
      });
      if (!got) break;
      rtt.push_back(duration<double>(steady_clock::now() - t0).count());
    }
    m.tick_k(-1);
    w->write(m);
    std::this_thread::sleep_for(milliseconds(50));
    if (!rtt.empty()) {
      std::sort(rtt.begin(), rtt.end());
      median = rtt[rtt.size() / 2];
    }
  }
  for (const pid_t child : children) {
    int st = 0;
    ::waitpid(child, &st, 0);
  }
  return median;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

void add_bench_lockstep(CLI::App& app) {
  {
    auto domain = std::make_shared<int>(0);
    auto type = std::make_shared<std::string>("clock");
    auto pprofile = std::make_shared<std::string>();
    auto* pong_cmd =
        app.add_subcommand("bench-pong", "(internal) the echo side of bench-lockstep's ping-pong");
    pong_cmd->group("");  // hidden from --help
    pong_cmd->add_option("--domain", *domain);
    pong_cmd->add_option("--type", *type);
    pong_cmd->add_option("--profile", *pprofile);
    pong_cmd->callback([=] {
      if (*type == "state")
        g_exit = pong<msg::SharedStateMsg, msg::SharedStateMsgPubSubType>(*domain, *pprofile);
      else if (*type == "obs")
        g_exit = pong<msg::ObservationMsg, msg::ObservationMsgPubSubType>(*domain, *pprofile);
      else
        g_exit = pong<msg::ClockMsg, msg::ClockMsgPubSubType>(*domain, *pprofile);
    });
  }
  auto scenario = std::make_shared<std::string>();
  auto repeats = std::make_shared<int>(3);
  auto domain = std::make_shared<int>(201);
  auto profile = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "bench-lockstep",
      "Measure lockstep ticks per second of `corral launch --clock lockstep` on SCENARIO\n"
      "(default paper-5.2) beside a raw Fast DDS ping-pong round trip between two processes\n"
      "and a bare lockstep loop of one process and 6 responders (same participant and QoS),\n"
      "each the median of --repeats runs, in the same run.");
  cmd->add_option("SCENARIO", *scenario, "scenario YAML file");
  cmd->add_option("--repeats", *repeats, "runs of each (default 3)")->check(CLI::Range(1, 50));
  cmd->add_option("--domain", *domain, "DDS domain id to use (default 201)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--profile", *profile,
                  "Fast DDS XML profiles file for both the ping-pong and the launch (default:\n"
                  "corral's compiled-in participant, UDP on the loopback), e.g. deploy/dds/shm.xml")
      ->check(CLI::ExistingFile);
  cmd->callback([=] {
    std::vector<double> rtts, bare, tps;
    const std::string exe = fs::read_symlink("/proc/self/exe").string();
    for (int r = 0; r < *repeats; ++r) {
      rtts.push_back(ping_pong<msg::ClockMsg, msg::ClockMsgPubSubType>(*domain, *profile));
      bare.push_back(
          ping_pong<msg::ClockMsg, msg::ClockMsgPubSubType>(*domain, *profile, kBareResponders));
      if (std::getenv("CORRAL_PINGPONG_OBS"))
        std::printf(
            "state-type ping-pong: %.1f us\n",
            1e6 * ping_pong<msg::SharedStateMsg, msg::SharedStateMsgPubSubType>(*domain, *profile));
      if (std::getenv("CORRAL_PINGPONG_OBS"))
        std::printf(
            "observation-type ping-pong: %.1f us\n",
            1e6 * ping_pong<msg::ObservationMsg, msg::ObservationMsgPubSubType>(*domain, *profile));
      const std::string out = "/tmp/corral-bench-lockstep-" + std::to_string(::getpid());
      std::string cmdline =
          "'" + exe + "' launch " + (scenario->empty() ? "" : "'" + *scenario + "' ") +
          "--clock lockstep -q --domain " + std::to_string(*domain) + " --out " + out +
          (profile->empty() ? std::string() : " --profile '" + *profile + "'") +
          " > /dev/null 2>&1";
      const int rc = std::system(cmdline.c_str());
      std::ifstream f(out + "/result.json");
      auto j = nlohmann::json::parse(f, nullptr, false);
      if (j.is_discarded() || rc == -1)
        throw std::runtime_error("the lockstep launch failed: " + cmdline);
      tps.push_back(j["run"]["ticks_per_s"].get<double>());
      fs::remove_all(out);
    }
    const double rtt = median_of(rtts), b = median_of(bare), t = median_of(tps);
    std::printf(
        "bench-lockstep: ping-pong round trip %.1f us (median of %d x %d); bare %d-responder loop "
        "%.1f us "
        "= %.2f round trips; lockstep %.0f ticks/s (median of %d): tick period %.2f round trips\n",
        rtt * 1e6, *repeats, kPingPongRounds, kBareResponders, b * 1e6, rtt > 0 ? b / rtt : 0.0, t,
        *repeats, t > 0 ? (1.0 / t) / rtt : 0.0);
    g_exit = kOk;
  });
}

}  // namespace corral::cli
