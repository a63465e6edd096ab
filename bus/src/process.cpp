// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/process.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>

#include "corral/common/events.h"
#include "corral/common/topology.h"

namespace corral::bus {

namespace {
std::map<int, std::int64_t> potential(const Scenario& s, int id, bool incoming) {
  std::map<int, std::int64_t> out;
  Topology t(s);
  for (const auto& e : t.edges()) {
    if (incoming && e.to == id) out.emplace(e.from, 0);
    if (!incoming && e.from == id) out.emplace(e.to, 0);
  }
  for (const auto& ev : s.events) {
    if (ev.kind != EventKind::edge) continue;
    const std::int64_t k = EventSchedule::tick_of(ev, s.dt_s);
    const int other = incoming ? ev.edge.from : ev.edge.to;
    if ((incoming ? ev.edge.to : ev.edge.from) != id) continue;
    auto it = out.find(other);
    if (it == out.end())
      out.emplace(other, k);
    else if (k < it->second)
      it->second = k;
  }
  return out;
}
}  // namespace

std::map<int, std::int64_t> potential_in_edges(const Scenario& s, int id) {
  return potential(s, id, true);
}
std::map<int, std::int64_t> potential_out_edges(const Scenario& s, int id) {
  return potential(s, id, false);
}

void log_line(const std::string& who, const std::string& text) {
  std::fprintf(stderr, "corral %s: %s\n", who.c_str(), text.c_str());
  std::fflush(stderr);
}

namespace {

std::atomic<int> g_run_over_code{-1};
char g_run_over_line[256];  // the whole stderr line, written by the handler as is
std::atomic<std::size_t> g_run_over_len{0};

extern "C" void abort_after_run_over(int) {
  // Async-signal-safe only: write(2) and _exit(2).
  const std::size_t n = g_run_over_len.load();
  if (n > 0) (void)!::write(2, g_run_over_line, n);
  ::_exit(g_run_over_code.load());
}

}  // namespace

void mark_run_over(const std::string& who, int code) {
  if (code < 0 || code > 255) code = kExitFault;
  const std::string line =
      "corral " + who +
      ": aborted after its run was over (SIGABRT; Fast DDS 2.9.1's lease-timer race as "
      "participants leave, docs/FAULTS.md); exit status " +
      std::to_string(code) + ", the run's\n";
  g_run_over_len.store(0);
  const std::size_t n = std::min(line.size(), sizeof g_run_over_line);
  std::memcpy(g_run_over_line, line.data(), n);
  g_run_over_code.store(code);
  g_run_over_len.store(n);
  struct sigaction sa {};
  sa.sa_handler = abort_after_run_over;
  sigemptyset(&sa.sa_mask);
  (void)sigaction(SIGABRT, &sa, nullptr);
}

}  // namespace corral::bus
