// SPDX-License-Identifier: Apache-2.0
// corral scenario generate: a valid scenario that can be captured, for any team size.
//
// The rules (docs/MODEL-CHOICES.md "Generated scenarios"):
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
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common.h"
#include "corral/common/rng.h"
#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"
#include "corral/sim/result.h"

namespace corral::cli {

namespace {

struct GenArgs {
  int hunters = 4;
  int obstacles = 2;
  std::uint64_t seed = 1;
  std::string out;
  double dt = 0.05;
  double target_speed = 0.05;
  std::string clock = "realtime";
};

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

/// g.obstacles obstacles clear of the starts (with their batch jitter), of each other,
/// and of the capture ring all along the target's path T0 -> T1.
std::vector<Obs> place_obstacles(const GenArgs& g, const std::vector<Pose>& starts, const Vec2& T0,
                                 const Vec2& T1, double R_c, double R_start, double jitter) {
  const double R_u = VehicleSpec{}.radius_m;
  std::vector<Obs> obs;
  for (int m = 0; m < g.obstacles; ++m) {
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
      throw BadInput("--obstacles " + std::to_string(g.obstacles) + ": found room for only " +
                     std::to_string(m) + " obstacles clear of the starts and the capture ring");
  }
  return obs;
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

std::string generate(const GenArgs& g) {
  const int N = g.hunters;
  const VehicleSpec veh;     // defaults: R_u 0.18, 0.7 m/s
  const ControllerSpec ctl;  // gap_safe 0.2
  const double R_u = veh.radius_m;
  const double need = (2 * R_u + ctl.gap_safe_m) / (2 * std::sin(kPi / N));
  const double R_c = round_up(std::max(0.8, 1.2 * need), 0.05);
  const double shift = R_c - 0.8;
  const double sensing = 6.0 + shift;
  const double duration =
      std::min(schema::kMaxDuration_s, std::max(60.0, round_up(60.0 + 4.0 * R_c, 10.0)));
  auto u = [&](const char* stream, std::int64_t a, std::int64_t b = 0) {
    return draw(g, stream, a, b);
  };

  // The target: at the origin, heading drawn, constant velocity.
  const double th_T = -kPi + 2 * kPi * u("generate target", 0);
  const Vec2 T0(0, 0);
  const Vec2 T1 = T0 + g.target_speed * duration * Vec2(std::cos(th_T), std::sin(th_T));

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

  const std::vector<Obs> obs = place_obstacles(g, starts, T0, T1, R_c, R_start, jitter);

  std::ostringstream y;
  y << "# Generated by: corral scenario generate --hunters " << N << " --obstacles " << g.obstacles
    << " --seed " << g.seed << " --dt " << num(g.dt) << "\n"
    << "# Capture radius " << num(R_c) << " m for " << N << " hunters (slots "
    << num(2 * R_c * std::sin(kPi / N)) << " m apart); fuzzy sets and sensing range shifted by "
    << num(shift) << " m.\n"
    << "name: generated-" << N << "h-" << g.obstacles << "o-s" << g.seed << "\n"
    << "seed: " << g.seed << "\n"
    << "duration: " << num(duration) << "\n"
    << "dt: " << num(g.dt) << "\n"
    << "clock: " << g.clock << "\n"
    << "hunters:\n";
  for (int q = 0; q < N; ++q)
    y << "  - {id: " << q + 1 << ", pose: [" << num(starts[q].x) << ", " << num(starts[q].y) << ", "
      << num(starts[q].theta) << "]}\n";
  y << "target:\n  pose: [0.0, 0.0, " << num(th_T)
    << "]\n  behavior: constant_velocity\n  speed: " << num(g.target_speed) << "\n";
  if (!obs.empty()) {
    y << "obstacles:\n";
    for (const Obs& o : obs)
      y << "  - {center: [" << num(o.c.x()) << ", " << num(o.c.y()) << "], radius: " << num(o.r)
        << ", detection_radius: 2.5}\n";
  }
  y << "capture:\n  radius: " << num(R_c) << "\n"
    << "randomize:\n  position_jitter: " << num(std::floor(jitter * 100) / 100) << "\n"
    << "vehicle:\n  sensing_range: " << num(sensing) << "\n"
    << "decision:\n  sets:\n"
    << "    S: [0, 0, " << num(2 + shift) << ", " << num(3 + shift) << "]\n"
    << "    M: [" << num(2 + shift) << ", " << num(3 + shift) << ", " << num(8 + shift) << ", "
    << num(10 + shift) << "]\n"
    << "    L: [" << num(8 + shift) << ", " << num(10 + shift) << ", .inf, .inf]\n"
    << "  rules: default\n";
  return y.str();
}

}  // namespace

/// `corral scenario keys`: every key of the schema, one per line (plain), or the whole
/// reference page (--markdown, committed as docs/SCENARIO.md).
void add_keys(CLI::App* sc) {
  auto markdown = std::make_shared<bool>(false);
  auto* cmd = sc->add_subcommand(
      "keys",
      "Every scenario key with its type, default, range, unit and meaning, from the schema\n"
      "the loader itself reads. --markdown prints the whole scenario reference\n"
      "(docs/SCENARIO.md is this output).");
  cmd->add_flag("--markdown", *markdown, "the reference page in Markdown");
  cmd->callback([markdown] {
    if (*markdown) {
      std::fputs(scenario::reference_markdown().c_str(), stdout);
    } else {
      for (const schema::SectionDoc& sec : schema::reference()) {
        for (const schema::KeyDoc& k : sec.keys) {
          std::printf("%-34s %-16s default %-12s %s%s%s  %s\n", k.path.c_str(), k.type.c_str(),
                      k.default_text.c_str(), k.range.empty() ? "" : "range ", k.range.c_str(),
                      k.unit.empty() ? "" : (" " + k.unit).c_str(), k.doc.c_str());
        }
      }
    }
    g_exit = kOk;
  });
}

void add_scenario(CLI::App& app) {
  auto* sc = app.add_subcommand(
      "scenario", "Scenario tools: `corral scenario generate --help`, `corral scenario keys`.");
  sc->require_subcommand(1);
  add_keys(sc);
  auto g = std::make_shared<GenArgs>();
  auto* cmd = sc->add_subcommand(
      "generate",
      "Write a valid scenario that can be captured, for any team size: hunters spread around\n"
      "the target, obstacles clear of the starts and of the capture ring, the capture radius\n"
      "grown with N so the ring fits (R_c >= (2 R_u + gap_safe) / (2 sin(pi / N)), with 20 %\n"
      "margin), the fuzzy sets and the sensing range shifted with R_c, the quantified default\n"
      "rule table. The same options give the same file. Checked by the strict loader before\n"
      "it is written.");
  cmd->add_option("--hunters", g->hunters,
                  "number of hunters N (3.." + std::to_string(schema::kMaxHunters) + ")")
      ->required()
      ->check(CLI::Range(3, static_cast<int>(schema::kMaxHunters)));
  cmd->add_option("--obstacles", g->obstacles, "number of obstacles M (default 2)")
      ->check(CLI::Range(0, 200));
  cmd->add_option("--seed", g->seed, "seed of the placement and of the scenario (default 1)");
  cmd->add_option("--dt", g->dt, "control tick, s (default 0.05)")->check(CLI::Range(0.001, 0.5));
  cmd->add_option("--target-speed", g->target_speed,
                  "target speed along its heading, m/s (default 0.05)")
      ->check(CLI::Range(0.0, 0.7));
  cmd->add_option("--clock", g->clock, "realtime | lockstep (default realtime)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  cmd->add_option("--out", g->out, "output file (default: standard output)");
  cmd->callback([g] {
    const std::string text = generate(*g);
    // The loader is the judge: a generated file that it would reject is a bug here.
    (void)scenario::load_string(text, "(generated)");
    if (g->out.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      sim::write_atomic(g->out, text);
      std::fprintf(stderr, "wrote %s\n", g->out.c_str());
    }
    g_exit = kOk;
  });
}

}  // namespace corral::cli
