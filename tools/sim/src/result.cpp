// SPDX-License-Identifier: Apache-2.0
#include "corral/sim/result.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace corral::sim {

using nlohmann::json;

json outcome_json(const Scenario& s, const world::Outcome& o) {
  json j;
  j["scenario"] = s.name;
  j["strategy"] = to_string(s.strategy);
  j["captured"] = o.captured;
  j["capture_time"] =
      o.capture_tick ? json(static_cast<double>(*o.capture_tick) * s.dt_s) : json(nullptr);
  j["cycles"] = o.capture_tick ? json(*o.capture_tick) : json(nullptr);
  j["ticks"] = o.ticks();
  j["collisions"] = o.collisions;
  j["min_clearance"] = o.min_clearance_m ? json(*o.min_clearance_m) : json(nullptr);
  json pl = json::object();
  for (const auto& [id, m] : o.path_length_m) pl[std::to_string(id)] = m;
  j["path_length"] = pl;
  j["control_effort"] = o.control_effort;
  j["stage_time"] = {
      {"search", o.stage_time_s[0]}, {"approach", o.stage_time_s[1]}, {"hunt", o.stage_time_s[2]}};
  j["consensus_disagreement"] = o.consensus_disagreement;
  j["lost"] = o.lost;
  j["interrupted"] = o.interrupted;
  return j;
}

std::pair<double, double> wilson_interval(long successes, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / static_cast<double>(n);
  const double nn = static_cast<double>(n);
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

json batch_summary(const std::vector<world::Outcome>& trials, double dt_s) {
  long successes = 0, collisions = 0;
  double sum_time = 0.0, sum_cycles = 0.0;
  for (const auto& o : trials) {
    collisions += o.collisions;
    if (succeeded(o)) {
      ++successes;
      sum_time += static_cast<double>(*o.capture_tick) * dt_s;
      sum_cycles += static_cast<double>(*o.capture_tick);
    }
  }
  json j;
  j["trials"] = trials.size();
  j["successes"] = successes;
  j["collisions"] = collisions;
  j["mean_capture_time"] =
      successes ? json(sum_time / static_cast<double>(successes)) : json(nullptr);
  j["mean_cycles"] = successes ? json(sum_cycles / static_cast<double>(successes)) : json(nullptr);
  const auto [lo, hi] = wilson_interval(successes, static_cast<long>(trials.size()));
  j["success_rate"] =
      trials.empty() ? 0.0 : static_cast<double>(successes) / static_cast<double>(trials.size());
  j["success_rate_wilson95"] = {lo, hi};
  return j;
}

std::string batch_table(const Scenario& s, const std::vector<world::Outcome>& trials) {
  const json j = batch_summary(trials, s.dt_s);
  const auto [lo, hi] =
      wilson_interval(j["successes"].get<long>(), static_cast<long>(trials.size()));
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-28s | %-22s | %-14s | %-14s | %s\n", "Hunting strategy",
                "Successful hunts", "Mean cycles", "Mean time (s)", "Collisions");
  os << line;
  os << std::string(28, '-') << "-+-" << std::string(22, '-') << "-+-" << std::string(14, '-')
     << "-+-" << std::string(14, '-') << "-+-" << std::string(10, '-') << "\n";
  char succ[64];
  std::snprintf(succ, sizeof succ, "%ld/%zu [%.1f-%.1f %%]", j["successes"].get<long>(),
                trials.size(), 100 * lo, 100 * hi);
  char cyc[32] = "-", tim[32] = "-";
  if (!j["mean_cycles"].is_null()) {
    std::snprintf(cyc, sizeof cyc, "%.2f", j["mean_cycles"].get<double>());
    std::snprintf(tim, sizeof tim, "%.2f", j["mean_capture_time"].get<double>());
  }
  std::snprintf(line, sizeof line, "%-28s | %-22s | %-14s | %-14s | %ld\n", to_string(s.strategy),
                succ, cyc, tim, j["collisions"].get<long>());
  os << line;
  os << "(success = captured with no collision; the interval is the 95 % Wilson interval)\n";
  return os.str();
}

void write_atomic(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw std::runtime_error("cannot write " + tmp.string());
    os.write(text.data(), static_cast<std::streamsize>(text.size()));
    os.flush();
    if (!os) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

std::string dump_line(const json& j) {
  return j.dump();
}

}  // namespace corral::sim

namespace corral::sim {

void print_summary(std::FILE* f, const Scenario& s, const world::Outcome& o,
                   const std::string& dir) {
  std::fprintf(f, "%s (%s, seed %llu): %s", s.name.c_str(), to_string(s.strategy),
               static_cast<unsigned long long>(s.seed),
               o.interrupted ? "INTERRUPTED"
               : o.captured  ? "CAPTURED"
                             : "NOT CAPTURED");
  if (o.captured)
    std::fprintf(f, " at t = %.2f s (%lld cycles)", static_cast<double>(*o.capture_tick) * s.dt_s,
                 static_cast<long long>(*o.capture_tick));
  std::fprintf(f, ", %lld collision%s, %lld ticks", static_cast<long long>(o.collisions),
               o.collisions == 1 ? "" : "s", static_cast<long long>(o.ticks()));
  if (o.min_clearance_m) std::fprintf(f, ", min clearance %.3f m", *o.min_clearance_m);
  std::fprintf(f,
               "\n  stage time: search %.2f s, approach %.2f s, hunt %.2f s; control effort %.3f\n",
               o.stage_time_s[0], o.stage_time_s[1], o.stage_time_s[2], o.control_effort);
  if (!o.lost.empty()) {
    std::fprintf(f, "  lost hunters:");
    for (int id : o.lost) std::fprintf(f, " %d", id);
    std::fprintf(f, "\n");
  }
  std::fprintf(f, "  output: %s\n", dir.c_str());
}

}  // namespace corral::sim
