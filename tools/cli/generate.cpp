// SPDX-License-Identifier: Apache-2.0
// corral scenario generate: a valid scenario that can be captured, for any team size.
//
// The ring layout (docs/MODEL-CHOICES.md "Generated scenarios"):
//   R_c    = max(0.8, 1.2 (2 R_u + gap_safe) / (2 sin(pi / N))), rounded up to 0.05 m:
//            adjacent slots are 2 R_c sin(pi / N) apart, 20 % more than two bodies and
//            the vehicle gap need.
//   shift  = R_c - 0.8 (how much larger the ring is than the paper's) moves the fuzzy
//            sets' breakpoints (S = [0, 0, 2, 3] + shift on c, d; M and L likewise) and the
//            sensing range (6 + shift), so that "near" still means "near the ring" and a
//            hunter on the ring still sees the target.
//   starts = hunter q at bearing 2 pi q / N (+- a quarter spacing, less for large N so
//            that neighbours never touch) and distance R_c + 4 m (+- 1 m) from the target,
//            heading drawn; all within sensing range.
//   duration = max(60, 60 + 4 R_c rounded up to 10 s), at most the schema's 3600 s.
//   Scaled this way any N up to the schema's limit (10,000 hunters) gives a valid file:
//   R_c, the sensing range and the arena grow with N within their ranges.
//   obstacles: radius in [0.3, 0.6] m, centre between the capture ring and the starts,
//            every point of it at least R_u + 1 m outside the ring swept by the target's
//            path, and r + R_u + 1 m (+ the batch jitter) from every start.
//   The decision's rule table is the quantified default (any N).
//
// The study layout (the same R_c, shift, sensing range and sets; MODEL-CHOICES.md
// "Generated scenarios for studies"): a W x W arena centred on the origin; the hunters'
// starts by --spread, the target's by --target-placement, obstacles by --density with
// every gap at least a vehicle's diameter + 0.5 m (so every free point is reachable).
#include "generate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "corral/common/rng.h"
#include "corral/common/scenario.h"
#include "corral/common/scenario_schema.h"
#include "corral/common/types.h"

namespace corral::cli {

namespace {

constexpr double kStudyWallMargin_m = 1.0;  // hunters start at least this far from a wall
constexpr double kLatticeSpacing_m = 1.0;   // corners and cluster: hunters this far apart
constexpr int kWaypoints = 6;               // random target: a tour of this many points

double round_up(double v, double step) {
  return std::ceil(v / step - 1e-9) * step;
}

/// Distance from p to the segment a-b.
double to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

struct Obs {
  Vec2 c;
  double r;
};

/// A uniform draw of the generator's stream `stream` at (a, b) for seed g.seed.
double draw(const GenArgs& g, const char* stream, std::int64_t a, std::int64_t b = 0) {
  return rng::uniform(rng::Key(g.seed, stream).with(a).with(b));
}

/// What both layouts derive from N: the capture radius, the shift of the sets, the
/// sensing range.
struct Ring {
  double R_u = VehicleSpec{}.radius_m;
  double v_max = VehicleSpec{}.max_wheel_speed_mps;
  double R_c = 0, shift = 0, sensing = 0;
};
Ring ring_of(int N) {
  Ring k;
  const double need = (2 * k.R_u + ControllerSpec{}.gap_safe_m) / (2 * std::sin(kPi / N));
  k.R_c = round_up(std::max(0.8, 1.2 * need), 0.05);
  k.shift = k.R_c - 0.8;
  k.sensing = 6.0 + k.shift;
  return k;
}

/// The keys after the obstacles, the same in both layouts.
void write_tail(std::ostringstream& y, const Ring& k, double jitter) {
  y << "capture:\n  radius: " << num(k.R_c) << "\n"
    << "randomize:\n  position_jitter: " << num(std::floor(jitter * 100) / 100) << "\n"
    << "vehicle:\n  sensing_range: " << num(k.sensing) << "\n"
    << "decision:\n  sets:\n"
    << "    S: [0, 0, " << num(2 + k.shift) << ", " << num(3 + k.shift) << "]\n"
    << "    M: [" << num(2 + k.shift) << ", " << num(3 + k.shift) << ", " << num(8 + k.shift)
    << ", " << num(10 + k.shift) << "]\n"
    << "    L: [" << num(8 + k.shift) << ", " << num(10 + k.shift) << ", .inf, .inf]\n"
    << "  rules: default\n";
}

void write_hunters(std::ostringstream& y, const std::vector<Pose>& starts) {
  y << "hunters:\n";
  for (std::size_t q = 0; q < starts.size(); ++q)
    y << "  - {id: " << q + 1 << ", pose: [" << num(starts[q].x) << ", " << num(starts[q].y) << ", "
      << num(starts[q].theta) << "]}\n";
}

void write_obstacles(std::ostringstream& y, const std::vector<Obs>& obs) {
  if (obs.empty()) return;
  y << "obstacles:\n";
  for (const Obs& o : obs)
    y << "  - {center: [" << num(o.c.x()) << ", " << num(o.c.y()) << "], radius: " << num(o.r)
      << ", detection_radius: 2.5}\n";
}

/// Batch jitter that can never make two starts overlap: each coordinate moves +-j, so a
/// distance shrinks by at most 2 sqrt(2) j. Every pair (N^2 / 2 distances: 0.1 s at the
/// 10,000-hunter limit, once per file).
double start_jitter(const std::vector<Pose>& starts, double R_u) {
  double min_gap = kInf;
  for (std::size_t i = 0; i < starts.size(); ++i)
    for (std::size_t j = i + 1; j < starts.size(); ++j)
      min_gap = std::min(min_gap, (starts[i].position() - starts[j].position()).norm());
  return std::clamp((min_gap - 2 * R_u - 0.1) / (2 * std::sqrt(2.0)), 0.0, 1.0);
}

// ---------------------------------------------------------------------------------------
// The ring layout.

/// M obstacles clear of the starts (with their batch jitter), of each other,
/// and of the capture ring all along the target's path T0 -> T1.
std::vector<Obs> place_ring_obstacles(const GenArgs& g, int M, const std::vector<Pose>& starts,
                                      const Vec2& T0, const Vec2& T1, double R_c, double R_start,
                                      double jitter) {
  const double R_u = VehicleSpec{}.radius_m;
  std::vector<Obs> obs;
  for (int m = 0; m < M; ++m) {
    bool placed = false;
    for (int attempt = 0; attempt < 5000 && !placed; ++attempt) {
      const double r = 0.3 + 0.3 * draw(g, "generate obstacle", m, 4 * attempt);
      const double bearing = 2 * kPi * draw(g, "generate obstacle", m, 4 * attempt + 1);
      const double dist = R_c + r + R_u + 1.0 +
                          (R_start + 3.0 - R_c) * draw(g, "generate obstacle", m, 4 * attempt + 2);
      const Vec2 c = T0 + dist * Vec2(std::cos(bearing), std::sin(bearing));
      if (to_segment(c, T0, T1) < R_c + r + R_u + 1.0)
        continue;  // clear of the capture ring, all along
      bool ok = true;
      for (const Pose& p : starts)
        if ((p.position() - c).norm() < r + R_u + 1.0 + std::sqrt(2.0) * jitter) ok = false;
      for (const Obs& o : obs)
        if ((o.c - c).norm() < o.r + r + 2 * R_u + 0.5) ok = false;
      if (!ok) continue;
      obs.push_back({c, r});
      placed = true;
    }
    if (!placed)
      throw GenerateError("--obstacles " + std::to_string(M) + ": found room for only " +
                          std::to_string(m) +
                          " obstacles clear of the starts and the capture ring");
  }
  return obs;
}

std::string generate_ring(const GenArgs& g) {
  const int N = g.hunters;
  const Ring k = ring_of(N);
  const double R_c = k.R_c, R_u = k.R_u;
  const double duration = g.duration_s ? *g.duration_s
                                       : std::min(schema::kMaxDuration_s,
                                                  std::max(60.0, round_up(60.0 + 4.0 * R_c, 10.0)));
  const double speed = g.target_speed.value_or(0.05);
  const int M = g.obstacles.value_or(2);
  auto u = [&](const char* stream, std::int64_t a, std::int64_t b = 0) {
    return draw(g, stream, a, b);
  };

  // The target: at the origin, heading drawn, constant velocity.
  const double th_T = -kPi + 2 * kPi * u("generate target", 0);
  const Vec2 T0(0, 0);
  const Vec2 T1 = T0 + speed * duration * Vec2(std::cos(th_T), std::sin(th_T));

  // Hunters around it.
  const double R_start = R_c + 4.0;
  const double spacing = 2 * kPi / N;
  // Bearings move by up to +- f spacing (f = 1/4); neighbours are then at least
  // (1 - 2 f) spacing apart, at radii >= R_start - 1, hence at least
  // 2 (R_start - 1) sin((1 - 2 f) spacing / 2) apart: f shrinks (only for large N; up to
  // 16 hunters it is 1/4) so that this stays above two bodies and 0.1 m.
  const double min_angle = 2 * std::asin(std::min(1.0, (2 * R_u + 0.1) / (2 * (R_start - 1.0))));
  const double f = std::clamp((1.0 - min_angle / spacing) / 2, 0.0, 0.25);
  std::vector<Pose> starts;
  for (int q = 0; q < N; ++q) {
    const double bearing = q * spacing + (u("generate hunter", q, 0) - 0.5) * (2 * f) * spacing;
    const double r = R_start + (u("generate hunter", q, 1) - 0.5) * 2.0;
    const double th = -kPi + 2 * kPi * u("generate hunter", q, 2);
    starts.push_back(Pose{T0.x() + r * std::cos(bearing), T0.y() + r * std::sin(bearing), th});
  }
  const double jitter = start_jitter(starts, R_u);

  const std::vector<Obs> obs = place_ring_obstacles(g, M, starts, T0, T1, R_c, R_start, jitter);

  std::ostringstream y;
  y << "# Generated by: corral scenario generate --hunters " << N << " --obstacles " << M
    << " --seed " << g.seed << " --dt " << num(g.dt) << "\n"
    << "# Capture radius " << num(R_c) << " m for " << N << " hunters (slots "
    << num(2 * R_c * std::sin(kPi / N)) << " m apart); fuzzy sets and sensing range shifted by "
    << num(k.shift) << " m.\n"
    << "name: generated-" << N << "h-" << M << "o-s" << g.seed << "\n"
    << "seed: " << g.seed << "\n"
    << "duration: " << num(duration) << "\n"
    << "dt: " << num(g.dt) << "\n"
    << "clock: " << g.clock << "\n";
  write_hunters(y, starts);
  y << "target:\n  pose: [0.0, 0.0, " << num(th_T)
    << "]\n  behavior: constant_velocity\n  speed: " << num(speed) << "\n";
  write_obstacles(y, obs);
  write_tail(y, k, jitter);
  return y.str();
}

// ---------------------------------------------------------------------------------------
// The study layout.

/// The study layout's resolved options and derived sizes.
struct Study {
  Ring k;
  int N = 0;
  double W = 0, h = 0;  // side, half side
  std::string spread, placement, target;
  double speed = 0;
  double jitter = 0;
  double duration = 0;
  double target_inset = 0;  // the target starts this far inside the walls (its ring fits)
};

Study resolve_study(const GenArgs& g) {
  Study s;
  s.N = g.hunters;
  s.k = ring_of(s.N);
  s.W = g.arena_m.value_or(kStudyArena_m);
  s.h = s.W / 2;
  s.spread = g.spread.empty() ? "corners" : g.spread;
  s.placement = g.placement.empty() ? "near" : g.placement;
  s.target = g.target.empty() ? "static" : g.target;
  if (s.target == "static") {
    if (g.target_speed && *g.target_speed != 0.0)
      throw GenerateError("--target-speed " + num(*g.target_speed) +
                          ": a static target has no speed (give --target random or evasive)");
    s.speed = 0;
  } else {
    s.speed = g.target_speed.value_or(kStudyTargetSpeed_mps);
    if (s.speed <= 0 || s.speed > s.k.v_max / 2 + 1e-12)
      throw GenerateError("--target-speed " + num(s.speed) + ": a moving target needs a speed in " +
                          "(0, " + num(s.k.v_max / 2) +
                          "] m/s (at most half the hunters' top speed, so that it can be caught)");
  }
  if (g.obstacles && g.density_pct)
    throw GenerateError("--obstacles and --density: give one (a count, or an area fraction)");
  s.target_inset = s.k.R_c + s.k.R_u + 0.3;
  // Sweeping the arena in bands of twice the sensing range at v_max: W^2 / (N 2 s v_max).
  const double sweep = s.W * s.W / (s.N * 2 * s.k.sensing * s.k.v_max);
  s.duration = g.duration_s ? *g.duration_s
                            : std::min(schema::kMaxDuration_s,
                                       round_up(60.0 + 4.0 * s.k.R_c + 4.0 * sweep, 10.0));
  return s;
}

/// A square lattice of n points kLatticeSpacing_m apart, side ceil(sqrt(n)): point i at
/// (column, row) offsets from the lattice's first point.
Vec2 lattice(int i, int n) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9));
  return kLatticeSpacing_m * Vec2(static_cast<double>(i % side), static_cast<double>(i / side));
}
double lattice_extent(int n) {
  return kLatticeSpacing_m * (std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9) - 1);
}

std::vector<Pose> study_hunters(const GenArgs& g, const Study& s) {
  const double room = s.h - kStudyWallMargin_m;  // a start's |x|, |y| at most this
  std::vector<Pose> starts;
  auto heading = [&](int q) { return -kPi + 2 * kPi * draw(g, "study hunter", q, 9); };
  if (s.spread == "corners") {
    // Hunter q at corner q mod 4 (SW, SE, NE, NW: the default ring goes round them), on a
    // lattice growing inwards from the corner.
    const int per = (s.N + 3) / 4;
    if (lattice_extent(per) >= room - s.k.R_u)
      throw GenerateError("--spread corners: " + std::to_string(s.N) +
                          " hunters do not fit at the " + "corners of a " + num(s.W) +
                          " m arena (a larger --arena)");
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int q = 0; q < s.N; ++q) {
      const Vec2 off = lattice(q / 4, per);
      starts.push_back(
          Pose{sx[q % 4] * (room - off.x()), sy[q % 4] * (room - off.y()), heading(q)});
    }
  } else if (s.spread == "cluster") {
    const double ext = lattice_extent(s.N);
    const double free = 2 * room - ext;  // where the lattice's first point may go
    if (free <= 0)
      throw GenerateError("--spread cluster: " + std::to_string(s.N) + " hunters do not fit in a " +
                          num(s.W) + " m arena (a larger --arena)");
    const Vec2 first(-room + free * draw(g, "study hunter", -1, 0),
                     -room + free * draw(g, "study hunter", -1, 1));
    for (int q = 0; q < s.N; ++q) {
      const Vec2 p = first + lattice(q, s.N);
      starts.push_back(Pose{p.x(), p.y(), heading(q)});
    }
  } else {  // random
    for (int q = 0; q < s.N; ++q) {
      bool placed = false;
      for (int a = 0; a < 2000 && !placed; ++a) {
        const Vec2 p(-room + 2 * room * draw(g, "study hunter", q, 2 * a),
                     -room + 2 * room * draw(g, "study hunter", q, 2 * a + 1));
        bool ok = true;
        for (const Pose& o : starts)
          if ((o.position() - p).norm() < kLatticeSpacing_m) ok = false;
        if (!ok) continue;
        starts.push_back(Pose{p.x(), p.y(), heading(q)});
        placed = true;
      }
      if (!placed)
        throw GenerateError("--spread random: no room for " + std::to_string(s.N) +
                            " hunters 1 m apart in a " + num(s.W) + " m arena (a larger --arena)");
    }
  }
  return starts;
}

/// The target's start: near (within sensing range of a hunter, whatever the batch jitter)
/// or far (outside every hunter's sensing range, whatever the batch jitter).
Pose study_target(const GenArgs& g, const Study& s, const std::vector<Pose>& starts) {
  const double slack = 2 * std::sqrt(2.0) * s.jitter + 0.1;  // what the jitter can change
  const double room = s.h - s.target_inset;
  const double clear = 2 * s.k.R_u + slack;  // never touching a hunter
  const double far = s.k.sensing + slack;
  const bool near = s.placement == "near";
  const double th = -kPi + 2 * kPi * draw(g, "study target", -1);
  for (int a = 0; a < 20000; ++a) {
    Vec2 p;
    if (near) {
      const int i = std::min(s.N - 1, static_cast<int>(s.N * draw(g, "study target", a, 0)));
      const double lo = std::max(1.0, clear), hi = s.k.sensing - slack;
      const double d = lo + (hi - lo) * draw(g, "study target", a, 1);
      const double b = 2 * kPi * draw(g, "study target", a, 2);
      p = starts[static_cast<std::size_t>(i)].position() + d * Vec2(std::cos(b), std::sin(b));
      if (std::abs(p.x()) > room || std::abs(p.y()) > room) continue;
    } else {
      p = Vec2(-room + 2 * room * draw(g, "study target", a, 0),
               -room + 2 * room * draw(g, "study target", a, 1));
    }
    double nearest = kInf;
    for (const Pose& h : starts) nearest = std::min(nearest, (h.position() - p).norm());
    if (nearest < clear || (!near && nearest <= far)) continue;
    return Pose{p.x(), p.y(), th};
  }
  if (near)
    throw GenerateError(
        "--target-placement near: no start within sensing range of a hunter "
        "and inside the arena (a larger --arena)");
  throw GenerateError("--target-placement far: no point of the " + num(s.W) +
                      " m arena lies farther than the sensing range (" + num(s.k.sensing) +
                      " m) from every hunter; use a larger --arena or another --spread");
}

/// True when an obstacle (c, r) keeps every gap the study layout promises: the passage to
/// the walls and to every other obstacle, the starts clear (with their batch jitter), the
/// target's capture ring clear of it at the start.
bool obstacle_fits(const Study& s, const Vec2& c, double r, const std::vector<Obs>& obs,
                   const std::vector<Pose>& starts, const Pose& target) {
  const double pass = study_passage_m();
  const double jit = std::sqrt(2.0) * s.jitter;
  if (std::abs(c.x()) > s.h - r - pass || std::abs(c.y()) > s.h - r - pass) return false;
  for (const Obs& o : obs)
    if ((o.c - c).norm() < o.r + r + pass) return false;
  for (const Pose& p : starts)
    if ((p.position() - c).norm() < r + s.k.R_u + 1.0 + jit) return false;
  return (target.position() - c).norm() >= r + s.k.R_c + s.k.R_u + 0.3 + jit;
}

/// Obstacles by --density (their area a fraction of the arena's, to within half the
/// smallest obstacle's area) or by --obstacles (a count).
std::vector<Obs> study_obstacles(const GenArgs& g, const Study& s, const std::vector<Pose>& starts,
                                 const Pose& target) {
  const double rmin = kObstacleRadiusMin_m, rmax = kObstacleRadiusMax_m;
  const double goal = g.density_pct.value_or(0.0) / 100.0 * s.W * s.W;  // m^2
  const int count = g.obstacles.value_or(-1);
  std::vector<Obs> obs;
  double area = 0;
  auto more = [&] {
    return count >= 0 ? static_cast<int>(obs.size()) < count : goal - area > kPi * rmin * rmin / 2;
  };
  for (int m = 0; more(); ++m) {
    if (obs.size() >= schema::kMaxObstacles)
      throw GenerateError("--density " + num(g.density_pct.value_or(0)) + ": more than " +
                          std::to_string(schema::kMaxObstacles) +
                          " obstacles (the schema's limit) in a " + num(s.W) + " m arena");
    bool placed = false;
    for (int a = 0; a < 4000 && !placed; ++a) {
      double r = rmin + (rmax - rmin) * draw(g, "study obstacle", m, 3 * a);
      if (count < 0 && kPi * r * r > goal - area)
        r = std::max(rmin, std::sqrt((goal - area) / kPi));  // the last one fills the rest
      const double lim = s.h - r - study_passage_m();
      const Vec2 c(-lim + 2 * lim * draw(g, "study obstacle", m, 3 * a + 1),
                   -lim + 2 * lim * draw(g, "study obstacle", m, 3 * a + 2));
      if (lim <= 0 || !obstacle_fits(s, c, r, obs, starts, target)) continue;
      obs.push_back({c, r});
      area += kPi * r * r;
      placed = true;
    }
    if (!placed) {
      const std::string got = std::to_string(obs.size()) + " obstacles (" +
                              num(100 * area / (s.W * s.W)) + " % of the arena)";
      if (count >= 0)
        throw GenerateError("--obstacles " + std::to_string(count) + ": found room for only " +
                            got + " with the passages between them");
      throw GenerateError("--density " + num(*g.density_pct) + ": found room for only " + got +
                          " with the passages between them");
    }
  }
  return obs;
}

/// A random target's tour: kWaypoints points drawn in the arena, each leg clear of every
/// obstacle by a body and 0.3 m; listed out and back (w1..wK, wK-1..w1, then the start)
/// so that the loop only runs legs that were checked.
std::vector<Vec2> study_waypoints(const GenArgs& g, const Study& s, const Pose& target,
                                  const std::vector<Obs>& obs) {
  const double room = s.h - s.target_inset;
  std::vector<Vec2> out;
  Vec2 from = target.position();
  for (int w = 0; w < kWaypoints; ++w) {
    bool placed = false;
    for (int a = 0; a < 4000 && !placed; ++a) {
      const Vec2 p(-room + 2 * room * draw(g, "study waypoint", w, 2 * a),
                   -room + 2 * room * draw(g, "study waypoint", w, 2 * a + 1));
      bool ok = true;
      for (const Obs& o : obs)
        if (to_segment(o.c, from, p) < o.r + s.k.R_u + 0.3) ok = false;
      if (!ok) continue;
      out.push_back(p);
      from = p;
      placed = true;
    }
    if (!placed)
      throw GenerateError("--target random: no obstacle-free tour for the target in the " +
                          num(s.W) + " m arena (a lower --density)");
  }
  for (int w = kWaypoints - 2; w >= 0; --w) out.push_back(out[static_cast<std::size_t>(w)]);
  out.push_back(target.position());
  return out;
}

void write_study_target(std::ostringstream& y, const Study& s, const Pose& t,
                        const std::vector<Vec2>& waypoints) {
  const char* behavior = s.target == "static"   ? "static"
                         : s.target == "random" ? "waypoints"
                                                : "evasive";
  y << "target:\n  pose: [" << num(t.x) << ", " << num(t.y) << ", " << num(t.theta) << "]\n"
    << "  behavior: " << behavior << "\n  speed: " << num(s.speed) << "\n";
  if (waypoints.empty()) return;
  y << "  waypoints:\n";
  for (const Vec2& w : waypoints) y << "    - [" << num(w.x()) << ", " << num(w.y()) << "]\n";
}

std::string generate_study(const GenArgs& g) {
  Study s = resolve_study(g);
  const std::vector<Pose> starts = study_hunters(g, s);
  s.jitter = std::min(0.5, start_jitter(starts, s.k.R_u));
  const Pose target = study_target(g, s, starts);
  const std::vector<Obs> obs = study_obstacles(g, s, starts, target);
  const std::vector<Vec2> waypoints =
      s.target == "random" ? study_waypoints(g, s, target, obs) : std::vector<Vec2>{};
  double area = 0;
  for (const Obs& o : obs) area += kPi * o.r * o.r;

  std::ostringstream y;
  y << "# Generated by: corral scenario generate";
  for (const std::string& a : generate_args(g)) y << " " << a;
  y << "\n# Study layout: " << s.spread << " starts, target " << s.target << " " << s.placement
    << " (sensing range " << num(s.k.sensing) << " m), " << obs.size() << " obstacles covering "
    << num(100 * area / (s.W * s.W)) << " % of the arena; capture radius " << num(s.k.R_c)
    << " m.\n"
    << "name: study-" << s.N << "h-" << s.spread << "-d" << num(g.density_pct.value_or(0)) << "-"
    << s.target << "-" << s.placement << "-s" << g.seed << "\n"
    << "seed: " << g.seed << "\n"
    << "duration: " << num(s.duration) << "\n"
    << "dt: " << num(g.dt) << "\n"
    << "clock: " << g.clock << "\n"
    << "arena:\n  min: [" << num(-s.h) << ", " << num(-s.h) << "]\n  max: [" << num(s.h) << ", "
    << num(s.h) << "]\n";
  write_hunters(y, starts);
  write_study_target(y, s, target, waypoints);
  write_obstacles(y, obs);
  write_tail(y, s.k, s.jitter);
  return y.str();
}

}  // namespace

double study_passage_m() {
  return 2 * VehicleSpec{}.radius_m + 0.5;
}

std::string generate(const GenArgs& g) {
  if (g.hunters < 3 || g.hunters > static_cast<int>(schema::kMaxHunters))
    throw GenerateError("--hunters " + std::to_string(g.hunters) + ": must be in 3.." +
                        std::to_string(schema::kMaxHunters));
  return g.study() ? generate_study(g) : generate_ring(g);
}

std::vector<std::string> generate_args(const GenArgs& g) {
  std::vector<std::string> a = {"--hunters", std::to_string(g.hunters)};
  auto add = [&](const char* opt, const std::string& v) {
    a.push_back(opt);
    a.push_back(v);
  };
  if (g.study()) {
    add("--arena", num(g.arena_m.value_or(kStudyArena_m)));
    add("--spread", g.spread.empty() ? "corners" : g.spread);
    if (g.obstacles)
      add("--obstacles", std::to_string(*g.obstacles));
    else
      add("--density", num(g.density_pct.value_or(0)));
    const std::string target = g.target.empty() ? "static" : g.target;
    add("--target", target);
    add("--target-placement", g.placement.empty() ? "near" : g.placement);
    if (target != "static")
      add("--target-speed", num(g.target_speed.value_or(kStudyTargetSpeed_mps)));
  } else {
    add("--obstacles", std::to_string(g.obstacles.value_or(2)));
    add("--target-speed", num(g.target_speed.value_or(0.05)));
  }
  if (g.duration_s) add("--duration", num(*g.duration_s));
  add("--seed", std::to_string(g.seed));
  add("--dt", num(g.dt));
  if (g.clock != "realtime") add("--clock", g.clock);
  return a;
}

}  // namespace corral::cli
