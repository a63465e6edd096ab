// SPDX-License-Identifier: Apache-2.0
#include "corral/sim/sweep.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "corral/common/topology.h"
#include "corral/sim/result.h"

namespace corral::sim {

using nlohmann::json;

namespace {
bool parse_double(const std::string& t, double& v) {
  try {
    std::size_t n = 0;
    v = std::stod(t, &n);
    return n == t.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace

SweepParam parse_sweep_param(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    throw std::invalid_argument("--param " + arg + ": expected KEY=START:STOP:STEP or KEY=A,B,...");
  SweepParam p;
  p.key = arg.substr(0, eq);
  const std::string rhs = arg.substr(eq + 1);
  if (rhs.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::size_t b = 0;
    for (std::size_t e; (e = rhs.find(':', b)) != std::string::npos; b = e + 1)
      parts.push_back(rhs.substr(b, e - b));
    parts.push_back(rhs.substr(b));
    double start = 0, stop = 0, step = 0;
    if (parts.size() != 3 || !parse_double(parts[0], start) || !parse_double(parts[1], stop) ||
        !parse_double(parts[2], step))
      throw std::invalid_argument("--param " + arg + ": START:STOP:STEP must be three numbers");
    if (!(step > 0)) throw std::invalid_argument("--param " + arg + ": STEP must be > 0");
    if (stop < start) throw std::invalid_argument("--param " + arg + ": STOP is below START");
    const double count = std::floor((stop - start) / step + 1e-9) + 1;
    if (count > 10000) throw std::invalid_argument("--param " + arg + ": more than 10000 values");
    p.numeric = true;
    for (long i = 0; i < static_cast<long>(count); ++i) {
      // start + i step, printed short (0.3, not 0.30000000000000004): the value the
      // scenario gets is the one the table shows.
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.12g", start + static_cast<double>(i) * step);
      p.values.push_back(buf);
    }
  } else {
    std::size_t b = 0;
    for (std::size_t e; (e = rhs.find(',', b)) != std::string::npos; b = e + 1)
      p.values.push_back(rhs.substr(b, e - b));
    p.values.push_back(rhs.substr(b));
    for (const auto& v : p.values)
      if (v.empty()) throw std::invalid_argument("--param " + arg + ": an empty value");
    double d;
    p.numeric = std::all_of(p.values.begin(), p.values.end(),
                            [&](const std::string& v) { return parse_double(v, d); });
  }
  return p;
}

std::vector<std::vector<std::string>> sweep_grid(const std::vector<SweepParam>& params) {
  std::vector<std::vector<std::string>> grid{{}};
  for (const auto& p : params) {
    std::vector<std::vector<std::string>> next;
    for (const auto& g : grid)
      for (const auto& v : p.values) {
        auto h = g;
        h.push_back(p.key + "=" + v);
        next.push_back(std::move(h));
      }
    grid = std::move(next);
  }
  return grid;
}

PointStats point_stats(const std::vector<json>& outcomes) {
  PointStats st;
  std::vector<double> times;
  for (const auto& o : outcomes) {
    ++st.trials;
    const bool cap = o.value("captured", false);
    const long col = o.value("collisions", 0L);
    st.collisions += col;
    if (col > 0) ++st.trials_with_collision;
    if (cap) ++st.captured;
    if (cap && col == 0) {
      ++st.successes;
      if (o.contains("capture_time") && o["capture_time"].is_number())
        times.push_back(o["capture_time"].get<double>());
    }
  }
  st.success_rate =
      st.trials ? static_cast<double>(st.successes) / static_cast<double>(st.trials) : 0.0;
  std::tie(st.wilson_lo, st.wilson_hi) = wilson_interval(st.successes, st.trials);
  if (!times.empty()) {
    double sum = 0;
    for (double t : times) sum += t;
    const double mean = sum / static_cast<double>(times.size());
    double ss = 0;
    for (double t : times) ss += (t - mean) * (t - mean);
    st.mean_capture_time_s = mean;
    st.sd_capture_time_s =
        times.size() > 1 ? std::sqrt(ss / static_cast<double>(times.size() - 1)) : 0.0;
    st.min_capture_time_s = *std::min_element(times.begin(), times.end());
    st.max_capture_time_s = *std::max_element(times.begin(), times.end());
  }
  return st;
}

DelayPrediction delay_prediction(const Scenario& s) {
  DelayPrediction p;
  p.realised_delay_s = static_cast<double>(delay_ticks(s.topology.delay_s, s.dt_s)) * s.dt_s;
  const Topology topo(s);
  const auto& ids = topo.ids();
  const int n = static_cast<int>(ids.size());
  std::map<int, int> at;
  for (int i = 0; i < n; ++i) at[ids[static_cast<std::size_t>(i)]] = i;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);  // a(i, j) = 1: i receives from j
  for (const auto& e : topo.edges()) a(at[e.to], at[e.from]) = 1.0;
  const Eigen::MatrixXd sym = 0.5 * (a + a.transpose());
  Eigen::MatrixXd m = -sym;
  for (int i = 0; i < n; ++i) m(i, i) = sym.row(i).sum() + 1.0;  // L + B, B = I
  p.lambda_max =
      n ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().maxCoeff() : 0.0;
  const double k = s.controller.kappa * s.controller.w_p / s.controller.w_c;
  p.critical_delay_s = p.lambda_max > 0 ? M_PI / (2.0 * k * p.lambda_max) : INFINITY;
  p.target_speed_mps =
      s.target.behavior == TargetBehavior::static_target ? 0.0 : s.target.speed_mps;
  p.lag_m = p.target_speed_mps * p.realised_delay_s;
  p.tolerance_m = s.capture.tolerance_m;
  return p;
}

}  // namespace corral::sim
