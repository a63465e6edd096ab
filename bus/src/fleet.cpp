// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/fleet.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "corral/bus/bus.h"
#include "corral/bus/process.h"
#include "corral/bus/supervisor.h"

namespace corral::bus {

double topic_deadline_s(const RunSettings& rs) {
  if (rs.clock == ClockMode::lockstep) return 0.0;
  const double period = rs.scenario.dt_s / (rs.rate > 0 ? rs.rate : 1.0);
  return std::max(0.25, 5.0 * period);
}

TopicQos tick_topic_qos(const RunSettings& rs, int depth) {
  return {true, depth, topic_deadline_s(rs), rs.clock != ClockMode::lockstep};
}

bool process_gone(int pid, const std::string& host) {
  if (pid <= 0) return false;
  char me[256] = {0};
  ::gethostname(me, sizeof me - 1);
  if (host != me) return false;
  if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
  // A zombie (killed, not yet reaped by its parent) is gone too.
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  if (!f) return true;
  std::string line;
  std::getline(f, line);
  const auto paren = line.rfind(')');
  return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z';
}

bool SupervisorLink::send(const std::string& line) {
  if (fd_ < 0) return false;  // `line` ends in "\n" (supervisor.h encode)
  return ::write(fd_, line.data(), line.size()) == static_cast<ssize_t>(line.size());
}

bool SupervisorLink::kill_vehicle(int id) {
  return send(encode({SupervisorRequest::kill, id, -1}));
}

bool SupervisorLink::start_vehicle(int id, std::int64_t rejoin_tick) {
  return send(encode({SupervisorRequest::start, id, rejoin_tick}));
}

bool SilenceLog::update(int sender, long gone, std::int64_t gone_at_steady_ns, double* noticed_ms) {
  long& seen = seen_[sender];
  if (gone == seen) return false;
  seen = gone;
  const std::int64_t ago_ns = std::max<std::int64_t>(0, steady_ns() - gone_at_steady_ns);
  at_wall_ms_[sender].push_back(static_cast<double>(wall_ns() - ago_ns) * 1e-6);
  if (noticed_ms) *noticed_ms = static_cast<double>(ago_ns) * 1e-6;
  return true;
}

void SilenceLog::log_silent(const std::string& who, const std::string& name, double noticed_ms) {
  log_line(who, name + " went silent (liveliness lost or lease expired, noticed " +
                    std::to_string(static_cast<int>(noticed_ms)) + " ms ago)");
}

std::string SilenceLog::json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [id, v] : at_wall_ms_) j[std::to_string(id)] = v;
  return j.dump();
}

}  // namespace corral::bus
