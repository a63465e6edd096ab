// SPDX-License-Identifier: Apache-2.0
/// @file coverage.h
/// Cooperative search (docs/MODEL.md §4.1, `controller.search: cooperative`): the team's
/// coverage of the arena grid, shared over the delayed topology, and the sweep plan that
/// each hunter follows on it. Pure: the oracle and `corral vehicle` call the same code.
#pragma once

#include <cstdint>
#include <vector>

#include "corral/common/messages.h"
#include "corral/common/scenario.h"

namespace corral::agents {

/// The coverage grid: cells of side `cell_m` over the arena, row-major from its min corner.
/// The side is min(3 m, sensing_range / 2), raised to (longest side / 64) so that the grid
/// has at most 64 x 64 cells (64 words on the wire).
struct CoverGrid {
  Vec2 min{0, 0}, max{0, 0};
  double cell_m = 3.0;
  int nx = 1, ny = 1;
  /// The sweep's lanes are rows (strips across y) when the arena is taller than wide,
  /// else columns.
  bool lanes_along_y = false;

  explicit CoverGrid(const Scenario& s);
  int size() const { return nx * ny; }
  int cell_of(const Vec2& p) const;
  Vec2 centre(int cell) const;  ///< of the cell as clipped to the arena
  /// The cell's corners, clipped to the arena: x0 <= x1, y0 <= y1.
  void bounds(int cell, double& x0, double& y0, double& x1, double& y1) const;
};

/// One hunter's knowledge of the team's coverage, and its sweep.
class Coverage {
 public:
  Coverage(const Scenario& s, int id);

  /// A neighbour's coverage, delivered with its shared state: a later epoch replaces
  /// this one, the same epoch is OR-ed in, an earlier one is ignored, as is a map of
  /// another size (another scenario's).
  void merge(const CoverMap& other);
  /// Tick k, hunter at p: marks every cell seen whole from p (every point of it within
  /// sensing range and, with line_of_sight, no obstacle body in the way) and the cell p
  /// lies in. When every cell is covered a new epoch starts, with what p sees now.
  void sense(const Vec2& p, std::int64_t k);
  /// The goal cell's centre: the sweep of its own strip, then the nearest uncovered cell.
  Vec2 goal(const Vec2& p) const;

  const CoverMap& map() const { return map_; }
  const CoverGrid& grid() const { return grid_; }
  int covered() const { return grid_.size() - left_; }
  bool is_covered(int cell) const { return (map_.words[cell >> 6] >> (cell & 63)) & 1u; }
  /// The strip of columns [lo, hi) this hunter sweeps first (empty when the team has
  /// more hunters than the grid has columns and its rank is past them).
  int strip_lo() const { return strip_lo_; }
  int strip_hi() const { return strip_hi_; }

 private:
  void set(int cell);
  void recount();
  void sense_cells(const Vec2& p, std::int64_t k);
  bool sees_whole(const Vec2& p, int cell, std::int64_t k) const;

  CoverGrid grid_;
  std::vector<ObstacleSpec> obstacles_;  // line of sight only (else empty)
  double dt_s_;
  double range_m_, range_sq_;
  CoverMap map_;
  int left_;
  int strip_lo_ = 0, strip_hi_ = 0;
  bool transpose_ = false;  // strips run along y (columns are rows of the grid)
  bool reverse_ = false;    // the strip's columns from its high end (nearer the start)
};

/// The bound of docs/MODEL.md §4.1 on the time for the team's sweep to cover the arena
/// (so to sight a static target) when none of its `n` hunters is lost: travel to the
/// strip, then per lane of the widest strip at most three lane lengths and the strip's
/// width, a detour of (pi - 2) times the zone of influence per obstacle per lane, at
/// v_max; and a half turn at omega_max per goal change of direction.
double sweep_bound_s(const Scenario& s, int n);

}  // namespace corral::agents
