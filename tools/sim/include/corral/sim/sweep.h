// SPDX-License-Identifier: Apache-2.0
/// @file sweep.h
/// Parameter sweeps (`corral sweep`): the grid of values, per-point statistics over the
/// trials' outcome objects (result.json's keys, so the oracle and the distributed
/// system are summarised by the same code), and docs/MODEL.md §6's two
/// predictions for delay sweeps.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "corral/common/scenario.h"

namespace corral::sim {

/// One swept key: `KEY=START:STOP:STEP` (numbers, STOP included when it is on the
/// grid) or `KEY=A,B,C` (any values, e.g. controller.delay_model=neighbour,full).
struct SweepParam {
  std::string key;
  std::vector<std::string> values;  ///< as --set values
  bool numeric = false;
};

/// @throws std::invalid_argument naming the argument and what is wrong.
SweepParam parse_sweep_param(const std::string& arg);

/// Every combination, the first parameter varying slowest; each a list of KEY=VALUE.
std::vector<std::vector<std::string>> sweep_grid(const std::vector<SweepParam>& params);

/// Statistics of one grid point over its trials' outcome objects.
struct PointStats {
  long trials = 0;
  long successes = 0;  ///< captured, no collision event
  long captured = 0;
  double success_rate = 0;
  double wilson_lo = 0, wilson_hi = 1;  ///< 95 % Wilson interval
  std::optional<double> mean_capture_time_s, sd_capture_time_s, min_capture_time_s,
      max_capture_time_s;  ///< successes
  long collisions = 0;     ///< collision events, all trials
  long trials_with_collision = 0;
};
PointStats point_stats(const std::vector<nlohmann::json>& outcomes);

/// docs/MODEL.md §6 for a uniform delay `tau_s` (the scenario's topology.delay)
/// on the scenario's graph, with the realised delay max(1, ticks(tau)) dt.
struct DelayPrediction {
  double realised_delay_s = 0;
  /// delay_model full: first-order consensus stable while tau < pi / (2 k lambda_max(L+B)),
  /// k = kappa w_p / w_c, B = I (every hunter holds an estimate), L of the graph made
  /// symmetric (section 6 assumes an undirected graph).
  double lambda_max = 0;
  double critical_delay_s = 0;
  /// delay_model neighbour: the stale estimate lags by about v_T tau, against the
  /// capture tolerance.
  double target_speed_mps = 0;
  double lag_m = 0;
  double tolerance_m = 0;
};
DelayPrediction delay_prediction(const Scenario& s);

}  // namespace corral::sim
