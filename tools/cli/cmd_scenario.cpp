// SPDX-License-Identifier: Apache-2.0
// corral scenario: `generate` (the generator itself is generate.cpp, pure) and `keys`.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "common.h"
#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"
#include "corral/sim/result.h"
#include "generate.h"

namespace corral::cli {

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

namespace {

/// The options as CLI11 holds them; an optional one is set only when given.
struct GenOptions {
  GenArgs g;
  int obstacles = 2;
  double target_speed = 0, density = 0, arena = kStudyArena_m, duration = 0;
  std::string out;
  CLI::Option *o_obstacles = nullptr, *o_speed = nullptr, *o_density = nullptr, *o_arena = nullptr,
              *o_duration = nullptr;

  GenArgs resolved() const {
    GenArgs a = g;
    if (o_obstacles->count()) a.obstacles = obstacles;
    if (o_speed->count()) a.target_speed = target_speed;
    if (o_density->count()) a.density_pct = density;
    if (o_arena->count()) a.arena_m = arena;
    if (o_duration->count()) a.duration_s = duration;
    return a;
  }
};

void add_study_options(CLI::App* cmd, GenOptions& o) {
  o.o_arena = cmd->add_option("--arena", o.arena,
                              "study layout: side W of the square arena, m (default 24)")
                  ->check(CLI::Range(8.0, 1000.0));
  o.o_density = cmd->add_option("--density", o.density,
                                "study layout: obstacle area, % of the arena (0..10; every gap "
                                "at least a vehicle's diameter + 0.5 m)")
                    ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--target", o.g.target,
                  "study layout: static | random (a tour of random waypoints) | evasive "
                  "(default static)")
      ->check(CLI::IsMember({"static", "random", "evasive"}));
  cmd->add_option("--target-placement", o.g.placement,
                  "study layout: near (within a hunter's sensing range) | far (outside every "
                  "hunter's; default near)")
      ->check(CLI::IsMember({"near", "far"}));
  cmd->add_option("--spread", o.g.spread,
                  "study layout: the hunters' starts: corners | random | cluster (default "
                  "corners)")
      ->check(CLI::IsMember({"corners", "random", "cluster"}));
  o.o_duration =
      cmd->add_option("--duration", o.duration, "run length, s (default: the layout's rule)")
          ->check(CLI::Range(1.0, 3600.0));
}

}  // namespace

void add_scenario(CLI::App& app) {
  auto* sc = app.add_subcommand(
      "scenario", "Scenario tools: `corral scenario generate --help`, `corral scenario keys`.");
  sc->require_subcommand(1);
  add_keys(sc);
  auto o = std::make_shared<GenOptions>();
  auto* cmd = sc->add_subcommand(
      "generate",
      "Write a valid scenario that can be captured, for any team size. Ring layout (no study\n"
      "option): hunters spread around the target, obstacles clear of the starts and of the\n"
      "capture ring. Study layout (any of --arena, --density, --target, --target-placement,\n"
      "--spread): a W x W arena, hunters at its corners, at random or in a cluster, the target\n"
      "near a hunter or outside every hunter's sensing range, static, wandering or evasive\n"
      "(at most half the hunters' top speed), obstacles covering --density % of the arena with\n"
      "passages between them. Both: the capture radius grown with N so the ring fits (R_c >=\n"
      "(2 R_u + gap_safe) / (2 sin(pi / N)), with 20 % margin), the fuzzy sets and the sensing\n"
      "range shifted with R_c, the quantified default rule table. The same options give the\n"
      "same file. Checked by the strict loader before it is written.");
  GenArgs& g = o->g;
  cmd->add_option("--hunters", g.hunters,
                  "number of hunters N (3.." + std::to_string(schema::kMaxHunters) + ")")
      ->required()
      ->check(CLI::Range(3, static_cast<int>(schema::kMaxHunters)));
  o->o_obstacles =
      cmd->add_option("--obstacles", o->obstacles, "number of obstacles M (ring layout default 2)")
          ->check(CLI::Range(0, 200));
  cmd->add_option("--seed", g.seed, "seed of the placement and of the scenario (default 1)");
  cmd->add_option("--dt", g.dt, "control tick, s (default 0.05)")->check(CLI::Range(0.001, 0.5));
  o->o_speed = cmd->add_option("--target-speed", o->target_speed,
                               "target speed, m/s (default 0.05 along its heading; study layout: "
                               "0.3 for a moving target, at most 0.35)")
                   ->check(CLI::Range(0.0, 0.7));
  cmd->add_option("--clock", g.clock, "realtime | lockstep (default realtime)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  add_study_options(cmd, *o);
  cmd->add_option("--out", o->out, "output file (default: standard output)");
  cmd->callback([o] {
    std::string text;
    try {
      text = generate(o->resolved());
    } catch (const GenerateError& e) {
      throw BadInput(e.what());
    }
    // The loader is the judge: a generated file that it would reject is a bug here.
    (void)scenario::load_string(text, "(generated)");
    if (o->out.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      sim::write_atomic(o->out, text);
      std::fprintf(stderr, "wrote %s\n", o->out.c_str());
    }
    g_exit = kOk;
  });
}

}  // namespace corral::cli
