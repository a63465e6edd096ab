// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/coverage.h"

#include <algorithm>
#include <bitset>
#include <cmath>

namespace corral::agents {

namespace {

constexpr int kMaxCellsPerAxis = 64;

/// Squared distance from q to the segment [a, b].
double dist_sq_to_segment(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len_sq = ab.squaredNorm();
  double t = len_sq > 0.0 ? (q - a).dot(ab) / len_sq : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - q).squaredNorm();
}

/// q inside the triangle (a, b, c), boundary included.
bool in_triangle(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double d1 = cross2(b - a, q - a), d2 = cross2(c - b, q - b), d3 = cross2(a - c, q - c);
  const bool neg = d1 < 0 || d2 < 0 || d3<0, pos = d1> 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

/// Whether the disk (q, r) comes nearer than r to the hull of p and the rectangle
/// [x0, x1] x [y0, y1]: q inside the hull, or the hull's boundary (within the segments
/// from p to the corners and the rectangle's edges) nearer than r.
bool disk_meets_hull(const Vec2& q, double r, const Vec2& p, double x0, double y0, double x1,
                     double y1) {
  if (q.x() >= x0 && q.x() <= x1 && q.y() >= y0 && q.y() <= y1) return true;
  const Vec2 c[4] = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
  const double r2 = r * r;
  for (int i = 0; i < 4; ++i) {
    const Vec2& a = c[i];
    const Vec2& b = c[(i + 1) % 4];
    if (in_triangle(q, p, a, b)) return true;
    if (dist_sq_to_segment(q, p, a) < r2 || dist_sq_to_segment(q, a, b) < r2) return true;
  }
  return false;
}

int cells_along(double length, double cell) {
  return std::clamp(static_cast<int>(std::ceil(length / cell - 1e-9)), 1, kMaxCellsPerAxis);
}

}  // namespace

CoverGrid::CoverGrid(const Scenario& s) : min(s.arena.min), max(s.arena.max) {
  const double w = max.x() - min.x(), h = max.y() - min.y();
  cell_m =
      std::max(std::min(3.0, s.vehicle.sensing_range_m / 2.0), std::max(w, h) / kMaxCellsPerAxis);
  nx = cells_along(w, cell_m);
  ny = cells_along(h, cell_m);
  lanes_along_y = h > w;
}

int CoverGrid::cell_of(const Vec2& p) const {
  const int cx = std::clamp(static_cast<int>(std::floor((p.x() - min.x()) / cell_m)), 0, nx - 1);
  const int cy = std::clamp(static_cast<int>(std::floor((p.y() - min.y()) / cell_m)), 0, ny - 1);
  return cy * nx + cx;
}

void CoverGrid::bounds(int cell, double& x0, double& y0, double& x1, double& y1) const {
  const int cx = cell % nx, cy = cell / nx;
  x0 = min.x() + cx * cell_m;
  y0 = min.y() + cy * cell_m;
  x1 = std::min(x0 + cell_m, max.x());
  y1 = std::min(y0 + cell_m, max.y());
}

Vec2 CoverGrid::centre(int cell) const {
  double x0, y0, x1, y1;
  bounds(cell, x0, y0, x1, y1);
  return Vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1));
}

Coverage::Coverage(const Scenario& s, int id)
    : grid_(s),
      dt_s_(s.dt_s),
      range_m_(s.vehicle.sensing_range_m),
      range_sq_(s.vehicle.sensing_range_m * s.vehicle.sensing_range_m) {
  if (s.vehicle.line_of_sight) obstacles_ = s.obstacles;
  map_.words.assign((static_cast<std::size_t>(grid_.size()) + 63) / 64, 0);
  left_ = grid_.size();
  transpose_ = grid_.lanes_along_y;
  const int lanes = transpose_ ? grid_.ny : grid_.nx;
  // Rank: by start coordinate across the strips, then id (every hunter computes the same).
  auto across = [&](const HunterSpec& h) { return transpose_ ? h.pose.y : h.pose.x; };
  const HunterSpec* me = nullptr;
  for (const HunterSpec& h : s.hunters)
    if (h.id == id) me = &h;
  int rank = 0;
  for (const HunterSpec& h : s.hunters)
    if (me && (across(h) < across(*me) || (across(h) == across(*me) && h.id < id))) ++rank;
  const int n = std::max<int>(1, static_cast<int>(s.hunters.size()));
  strip_lo_ = static_cast<int>(static_cast<long long>(rank) * lanes / n);
  strip_hi_ = static_cast<int>(static_cast<long long>(rank + 1) * lanes / n);
  if (me) {
    const double lo = transpose_ ? grid_.min.y() : grid_.min.x();
    const double mid = lo + 0.5 * (strip_lo_ + strip_hi_) * grid_.cell_m;
    reverse_ = across(*me) > mid;
  }
}

void Coverage::set(int cell) {
  std::uint64_t& w = map_.words[static_cast<std::size_t>(cell) >> 6];
  const std::uint64_t bit = std::uint64_t{1} << (cell & 63);
  if (!(w & bit)) {
    w |= bit;
    --left_;
  }
}

void Coverage::recount() {
  int n = 0;
  for (std::uint64_t w : map_.words) n += static_cast<int>(std::bitset<64>(w).count());
  left_ = grid_.size() - n;
}

void Coverage::merge(const CoverMap& other) {
  if (other.words.size() != map_.words.size() || other.epoch < map_.epoch) return;
  if (other.epoch > map_.epoch) {
    map_ = other;
  } else {
    for (std::size_t i = 0; i < map_.words.size(); ++i) map_.words[i] |= other.words[i];
  }
  recount();
}

bool Coverage::sees_whole(const Vec2& p, int cell, std::int64_t k) const {
  double x0, y0, x1, y1;
  grid_.bounds(cell, x0, y0, x1, y1);
  const double dx = std::max(p.x() - x0, x1 - p.x()), dy = std::max(p.y() - y0, y1 - p.y());
  if (dx * dx + dy * dy > range_sq_) return false;  // its farthest corner is out of range
  if (obstacles_.empty()) return true;
  // Line of sight to every point of the cell: no obstacle body meets the hull of p and the
  // cell (every segment from p to the cell lies in it).
  for (const ObstacleSpec& o : obstacles_) {
    const Vec2 ck = o.center + (static_cast<double>(k) * dt_s_) * o.velocity_mps;
    if (disk_meets_hull(ck, o.radius_m, p, x0, y0, x1, y1)) return false;
  }
  return true;
}

void Coverage::sense_cells(const Vec2& p, std::int64_t k) {
  const int x_lo = grid_.cell_of(p - Vec2(range_m_, 0)) % grid_.nx;
  const int x_hi = grid_.cell_of(p + Vec2(range_m_, 0)) % grid_.nx;
  const int y_lo = grid_.cell_of(p - Vec2(0, range_m_)) / grid_.nx;
  const int y_hi = grid_.cell_of(p + Vec2(0, range_m_)) / grid_.nx;
  for (int cy = y_lo; cy <= y_hi; ++cy)
    for (int cx = x_lo; cx <= x_hi; ++cx) {
      const int c = cy * grid_.nx + cx;
      if (!is_covered(c) && sees_whole(p, c, k)) set(c);
    }
  set(grid_.cell_of(p));  // the cell it is in, seen whole or not
}

void Coverage::sense(const Vec2& p, std::int64_t k) {
  sense_cells(p, k);
  if (left_ > 0 || grid_.size() == 1) return;
  // Every cell covered and the target not found (it moved): a new epoch, swept again.
  ++map_.epoch;
  std::fill(map_.words.begin(), map_.words.end(), 0);
  left_ = grid_.size();
  sense_cells(p, k);
}

Vec2 Coverage::goal(const Vec2& p) const {
  const int lanes = strip_hi_ - strip_lo_;
  const int along = transpose_ ? grid_.nx : grid_.ny;
  auto cell_at = [&](int lane, int j) {
    return transpose_ ? lane * grid_.nx + j : j * grid_.nx + lane;
  };
  int best = -1;
  double best_d2 = kInf;
  // Cells are offered in ascending index, so a tie keeps the lower one.
  auto offer = [&](int c) {
    if (is_covered(c)) return;
    const double d2 = (grid_.centre(c) - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = c;
    }
  };
  // The strip's first lane with a cell left, from the end nearer its start; in it, the
  // nearest uncovered cell.
  for (int l = 0; l < lanes && best < 0; ++l) {
    const int lane = reverse_ ? strip_hi_ - 1 - l : strip_lo_ + l;
    for (int j = 0; j < along; ++j) offer(cell_at(lane, j));
  }
  // Its strip done (or none): the nearest uncovered cell of the arena.
  if (best < 0)
    for (int c = 0; c < grid_.size(); ++c) offer(c);
  return grid_.centre(best < 0 ? grid_.cell_of(p) : best);
}

double sweep_bound_s(const Scenario& s, int n) {
  const CoverGrid g(s);
  const int lanes = g.lanes_along_y ? g.ny : g.nx;
  const double lane_m = (g.lanes_along_y ? g.nx : g.ny) * g.cell_m;
  n = std::max(1, n);
  const int per_strip = (lanes + n - 1) / n;
  const double diag = (g.max - g.min).norm();
  const ControllerSpec& c = s.controller;
  const double v = s.vehicle.max_wheel_speed_mps;
  double detour = 0.0;
  for (const ObstacleSpec& o : s.obstacles)
    detour += (kPi - 2.0) * (o.radius_m + s.vehicle.radius_m + c.delta_m + c.k_v_s * v + c.k_eta_m);
  const double path = diag + per_strip * (3.0 * lane_m + per_strip * g.cell_m + detour);
  return path / v + (2.0 * per_strip + 1.0) * kPi / s.vehicle.max_turn_rate_radps;
}

}  // namespace corral::agents
