// SPDX-License-Identifier: Apache-2.0
/// @file loader.cpp
/// The strict scenario loader: a file refused unless it is a regular file within the
/// limits, a first pass that refuses texts beyond what a scenario needs (census.h), then
/// the yaml-cpp tree checked against every rule of the schema (scenario_schema.h) and
/// turned into a `Scenario`, then the checks that need the whole scenario (starts inside
/// the arena and clear of each other and of the obstacles). Every check is linear in the
/// size of the file, or N log N.
#include "corral/scenario/loader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "census.h"
#include "corral/decision/fuzzy.h"
#include "read_file.h"
#include "reader.h"
#include "text.h"

namespace corral::scenario {
namespace {

namespace fs = std::filesystem;
using schema::number_text;
using text::one_line;
using text::quote;

std::string point(const Vec2& p) {
  return "[" + number_text(p.x()) + ", " + number_text(p.y()) + "]";
}

/// Refs kept for the checks that need the whole scenario.
struct Marks {
  std::optional<Ref> hunters;      ///< the hunters sequence
  std::vector<Ref> hunter_poses;   ///< per hunter
  std::optional<Ref> target_pose;  ///< target.pose
  std::optional<Ref> arena_max;    ///< a given arena's max
  std::vector<Ref> obstacles;      ///< per obstacle
  std::vector<Ref> event_at;       ///< per event
  std::vector<Ref> event_action;   ///< per event: the action's value
  std::optional<Ref> noise_position, noise_sighting;
};

class Loader : public Reader {
 public:
  Loader(std::string origin, const std::string& text, std::string base_dir,
         std::vector<std::string>* warnings)
      : Reader(std::move(origin), text, warnings), base_dir_(std::move(base_dir)) {}

  Scenario load(const YAML::Node& root);

 private:
  void load_vehicle(const Map& top, Scenario& s) const;
  void load_hunters(const Ref& r, Scenario& s);
  void load_target(const Ref& r, Scenario& s);
  void load_arena(const Ref& r, Scenario& s);
  void load_obstacles(const Ref& r, Scenario& s);
  void load_topology(const Ref& r, Scenario& s) const;
  void load_links(const Ref& r, TopologySpec& o) const;
  void load_edges(const Ref& r, TopologySpec& o) const;
  void load_capture(const Ref& r, Scenario& s) const;
  void load_noise(const Ref& r, Scenario& s);
  void load_events(const Ref& r, Scenario& s);
  /// Reads one event into ev; returns its `at` and its action's value.
  std::pair<Ref, Ref> load_event(const Ref& e, EventSpec& ev) const;
  void load_decision(const Ref& r, Scenario& s) const;
  EdgeSpec edge(const Ref& r, const schema::Section<EdgeSpec>& sec) const;
  void load_rules(const Map* decision, Scenario& s) const;
  [[noreturn]] void rule_error_inline(const Ref& r, const decision::RuleError& e) const;

  // The checks of the whole scenario (after derive_arena).
  void check_arena(const Scenario& s) const;
  void check_noise(const Scenario& s) const;
  void check_starts(const Scenario& s) const;
  void check_obstacles(const Scenario& s) const;
  void check_events(const Scenario& s) const;

  std::string base_dir_;
  Marks marks_;
};

/// A section's mapping: `key` of `m` read as section `sec` into `rec`, if present.
template <class R>
std::optional<Map> section(const Reader& rd, const Map& m, const schema::Section<R>& sec,
                           const std::string& key, R& rec) {
  const auto r = m.get(key);
  if (!r) return std::nullopt;
  Map sub(rd, *r, sec);
  rd.read_fields(sub, sec, rec);
  return sub;
}

Scenario Loader::load(const YAML::Node& root) {
  Scenario s;
  const auto& top = schema::top();
  const Ref ref = make(root, {}, YAML::Mark(), nullptr);
  const Map m(*this, ref, top);
  for (const auto& f : top.fields)
    if (f.required) m.require(std::string(f.key));
  read_fields(m, top, s);
  // The vehicle first: the target's speed is checked against its max_wheel_speed,
  // wherever in the file the section is.
  load_vehicle(m, s);
  load_hunters(m.require("hunters"), s);
  load_target(m.require("target"), s);
  if (auto r = m.get("arena")) load_arena(*r, s);
  if (auto r = m.get("obstacles")) load_obstacles(*r, s);
  if (auto r = m.get("topology")) load_topology(*r, s);
  if (auto r = m.get("capture")) load_capture(*r, s);
  section(*this, m, schema::randomize(), "randomize", s.randomize);
  if (auto r = m.get("noise")) load_noise(*r, s);
  if (auto r = m.get("events")) load_events(*r, s);
  section(*this, m, schema::controller(), "controller", s.controller);
  if (auto r = m.get("decision")) {
    load_decision(*r, s);
  } else {
    load_rules(nullptr, s);
  }
  derive_arena(s);
  check_arena(s);
  check_noise(s);
  check_starts(s);
  check_obstacles(s);
  check_events(s);
  return s;
}

void Loader::load_vehicle(const Map& top, Scenario& s) const {
  section(*this, top, schema::vehicle(), "vehicle", s.vehicle);
}

void Loader::load_hunters(const Ref& r, Scenario& s) {
  const auto& sec = schema::hunter();
  check_count(r, schema::top().at("hunters").range, "hunters");
  const std::vector<Ref> entries = sequence(r, "hunters");
  // id -> index of its first entry: the duplicate check is one hash lookup per hunter.
  std::unordered_map<int, std::size_t> first;
  first.reserve(entries.size());
  std::vector<Ref> id_refs;
  for (const Ref& e : entries) {
    const Map h(*this, e, sec);
    HunterSpec spec;
    read_fields(h, sec, spec);
    const Ref id = h.require("id");
    const auto [it, fresh] = first.emplace(spec.id, s.hunters.size());
    if (!fresh) {
      bad(id, "duplicate id " + std::to_string(spec.id) + " (first at " +
                  where(id_refs[it->second]) + ")");
    }
    s.hunters.push_back(spec);
    id_refs.push_back(id);
    marks_.hunter_poses.push_back(h.require("pose"));
  }
  check_count(r, schema::top().at("hunters").range, "hunters");
  marks_.hunters.emplace(r);
  set_hunters(s.hunter_ids());
}

void Loader::load_target(const Ref& r, Scenario& s) {
  const auto& sec = schema::target();
  const Map t(*this, r, sec);
  TargetSpec& o = s.target;
  read_fields(t, sec, o);
  marks_.target_pose.emplace(t.require("pose"));
  if (auto x = t.get("speed"); x && o.speed_mps > s.vehicle.max_wheel_speed_mps) {
    bad(*x, "must be in [0, max_wheel_speed] = [0, " + number_text(s.vehicle.max_wheel_speed_mps) +
                "] (vehicle.max_wheel_speed), got " + x->node.Scalar());
  }
  const auto& wf = sec.at("waypoints");
  if (auto x = t.get("waypoints")) {
    check_count(*x, wf.range, "waypoints");
    for (const Ref& w : sequence(*x, "[x, y] points"))
      o.waypoints.push_back(vec2(w, schema::hunter().at("pose").range));
    if (o.behavior == TargetBehavior::waypoints && o.waypoints.empty())
      bad(*x, "must not be empty with behavior waypoints");
  } else if (o.behavior == TargetBehavior::waypoints) {
    t.require("waypoints", "behavior waypoints");
  }
}

void Loader::load_arena(const Ref& r, Scenario& s) {
  const Map a(*this, r, schema::arena());
  read_fields(a, schema::arena(), s.arena);
  const Ref max = a.require("max");
  if (!(s.arena.min.x() < s.arena.max.x() && s.arena.min.y() < s.arena.max.y())) {
    bad(max, "must exceed arena.min in x and in y, got min " + point(s.arena.min) + ", max " +
                 point(s.arena.max));
  }
  s.arena.given = true;
  marks_.arena_max.emplace(max);
}

void Loader::load_obstacles(const Ref& r, Scenario& s) {
  const auto& sec = schema::obstacle();
  check_count(r, schema::top().at("obstacles").range, "obstacles");
  for (const Ref& e : sequence(r, "obstacles")) {
    const Map m(*this, e, sec);
    ObstacleSpec o;
    read_fields(m, sec, o);
    if (o.detection_radius_m < o.radius_m) {
      const Ref det = m.require("detection_radius");
      bad(det, "must be >= radius (" + number_text(o.radius_m) + "), got " + det.node.Scalar());
    }
    s.obstacles.push_back(o);
    marks_.obstacles.push_back(e);
  }
}

EdgeSpec Loader::edge(const Ref& r, const schema::Section<EdgeSpec>& sec) const {
  const Map m(*this, r, sec);
  EdgeSpec e;
  read_fields(m, sec, e);
  if (e.from == e.to) {
    bad(m.self(), "from and to are the same hunter " + std::to_string(e.from) +
                      " (an edge joins two hunters)");
  }
  return e;
}

void Loader::load_topology(const Ref& r, Scenario& s) const {
  const auto& sec = schema::topology();
  const Map t(*this, r, sec);
  read_fields(t, sec, s.topology);
  if (auto x = t.get("links")) load_links(*x, s.topology);
  if (auto x = t.get("edges")) load_edges(*x, s.topology);
}

/// An unordered pair of ids as one 64-bit key.
std::uint64_t pair_key(int a, int b) {
  const auto [lo, hi] = std::minmax(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(lo)) << 32) |
         static_cast<std::uint32_t>(hi);
}

void Loader::load_links(const Ref& r, TopologySpec& o) const {
  check_count(r, schema::topology().at("links").range, "links");
  std::vector<std::pair<int, int>> links;
  std::vector<Ref> refs;
  std::unordered_map<std::uint64_t, std::size_t> first;  // undirected pair -> index
  for (const Ref& e : sequence(r, "hunter id pairs [a, b]")) {
    if (!e.node.IsSequence() || e.node.size() != 2)
      bad(e, "must be a pair of hunter ids [a, b], got " + describe(e.node));
    const auto ends = sequence(e, "hunter ids");
    const int a = hunter_ref(ends[0]);
    const int b = hunter_ref(ends[1]);
    if (a == b) bad(e, "a link from hunter " + std::to_string(a) + " to itself");
    // Undirected: [1, 2] and [2, 1] are the same link.
    const auto [it, fresh] = first.emplace(pair_key(a, b), links.size());
    if (!fresh) {
      bad(e, "duplicate link " + std::to_string(a) + "-" + std::to_string(b) + " (first at " +
                 where(refs[it->second]) + ")");
    }
    links.emplace_back(a, b);
    refs.push_back(e);
  }
  o.links = std::move(links);
}

void Loader::load_edges(const Ref& r, TopologySpec& o) const {
  check_count(r, schema::topology().at("edges").range, "edges");
  std::vector<Ref> refs;
  std::unordered_map<std::uint64_t, std::size_t> first;  // directed (from, to) -> index
  for (const Ref& e : sequence(r, "edges {from, to, delay, loss, jitter}")) {
    const EdgeSpec edge_spec = edge(e, schema::topology_edge());
    const std::uint64_t key =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(edge_spec.from)) << 32) |
        static_cast<std::uint32_t>(edge_spec.to);
    const auto [it, fresh] = first.emplace(key, o.edges.size());
    // Two entries for one directed edge would leave unclear which parameters hold.
    if (!fresh) {
      bad(e, "duplicate edge " + std::to_string(edge_spec.from) + " -> " +
                 std::to_string(edge_spec.to) + " (first at " + where(refs[it->second]) + ")");
    }
    o.edges.push_back(edge_spec);
    refs.push_back(e);
  }
}

void Loader::load_capture(const Ref& r, Scenario& s) const {
  const Map c(*this, r, schema::capture());
  CaptureSpec& o = s.capture;
  read_fields(c, schema::capture(), o);
  // (0, radius): checked against the radius as resolved, given or default.
  if (!(o.tolerance_m > 0 && o.tolerance_m < o.radius_m)) {
    if (auto x = c.get("tolerance")) {
      bad(*x,
          "must be in (0, radius) = (0, " + number_text(o.radius_m) + "), got " + x->node.Scalar());
    }
    bad(*c.get("radius"), "must exceed tolerance (" + number_text(o.tolerance_m) +
                              ", the default), got " + c.get("radius")->node.Scalar());
  }
}

void Loader::load_noise(const Ref& r, Scenario& s) {
  const Map n(*this, r, schema::noise());
  read_fields(n, schema::noise(), s.noise);
  if (auto x = n.get("position")) marks_.noise_position.emplace(*x);
  if (auto x = n.get("sighting")) marks_.noise_sighting.emplace(*x);
}

void Loader::load_events(const Ref& r, Scenario& s) {
  check_count(r, schema::top().at("events").range, "events");
  for (const Ref& e : sequence(r, "events {at: T, ACTION: ...}")) {
    EventSpec ev;
    auto [at, action] = load_event(e, ev);
    marks_.event_at.push_back(std::move(at));
    marks_.event_action.push_back(std::move(action));
    s.events.push_back(ev);
  }
}

std::pair<Ref, Ref> Loader::load_event(const Ref& e, EventSpec& ev) const {
  const auto& sec = schema::event();
  const Map m(*this, e, sec);
  read_fields(m, sec, ev);
  std::vector<std::string> actions;
  for (const auto& f : sec.fields)
    if (f.is_code()) actions.emplace_back(f.key);
  const Entry* action = nullptr;
  for (const Entry& entry : m.entries()) {
    if (entry.key == "at") continue;
    if (action) {
      fail(entry.value.path, entry.value.key_mark,
           dotted(e.path) + ": more than one action (" + quote(action->key) + " and " +
               quote(entry.key) + "); an event has exactly one");
    }
    action = &entry;
  }
  if (!action) bad(e, "needs exactly one action (" + join(actions) + ")");
  const Ref& v = action->value;
  if (action->key == "edge") {
    ev.kind = EventKind::edge;
    ev.edge = edge(v, schema::event_edge());
    const auto& p = ev.edge.params;
    if (!p.delay_s && !p.loss && !p.jitter_s) bad(v, "needs at least one of delay, loss, jitter");
  } else if (action->key == "all_edges") {
    ev.kind = EventKind::all_edges;
    const Map em(*this, v, schema::event_all_edges());
    read_fields(em, schema::event_all_edges(), ev.edge.params);
    if (em.entries().empty()) bad(v, "needs at least one of delay, loss, jitter");
  } else {
    ev.kind = action->key == "kill"     ? EventKind::kill
              : action->key == "revive" ? EventKind::revive
              : action->key == "cut"    ? EventKind::cut
              : action->key == "miss"   ? EventKind::miss
                                        : EventKind::restore;
    ev.hunter = hunter_ref(v);
  }
  return {m.require("at"), v};
}

void Loader::load_decision(const Ref& r, Scenario& s) const {
  const Map d(*this, r, schema::decision());
  read_fields(d, schema::decision(), s.decision);
  section(*this, d, schema::decision_sets(), "sets", s.decision);
  load_rules(&d, s);
}

/// Resolves and checks the rule table; `d` is the decision section (nullptr: absent).
void Loader::load_rules(const Map* d, Scenario& s) const {
  DecisionSpec& o = s.decision;
  const auto rules = d ? d->get("rules") : std::nullopt;
  if (rules && o.rules.empty()) bad(*rules, "must be 'default' or the path of a rule file, got ''");
  const std::vector<int> ids = s.hunter_ids();
  if (auto x = d ? d->get("rules_text") : std::nullopt) {
    o.rules_text = string(*x);
    if (o.rules_text.size() > schema::kMaxRulesBytes) {
      bad(*x, "must be at most " + std::to_string(schema::kMaxRulesBytes) + " bytes, got " +
                  std::to_string(o.rules_text.size()));
    }
    try {
      decision::RuleTable::parse(o.rules_text, ids);
    } catch (const decision::RuleError& e) {
      rule_error_inline(*x, e);
    }
    return;
  }
  std::string origin = "(built-in default rules)";
  if (o.rules == "default") {
    o.rules_text = decision::default_rules_text();
  } else {
    const fs::path resolved = base_dir_.empty() ? fs::path(o.rules) : fs::path(base_dir_) / o.rules;
    origin = resolved.string();
    std::string why;
    auto text = read_regular_file(origin, schema::kMaxRulesBytes, why);
    if (!text) {
      // Reported at the `rules` key, the line that names the file.
      fail(rules->path, rules->key_mark.is_null() ? rules->mark : rules->key_mark,
           "decision.rules: cannot read the rule file (" + why + "): " + quote(origin));
    }
    o.rules_text = std::move(*text);
  }
  try {
    decision::RuleTable::parse(o.rules_text, ids);
  } catch (const decision::RuleError& e) {
    // A rule file error is the rule file's: its own name, line and column.
    throw ScenarioError(one_line(origin + ":" + std::to_string(e.line) + ":" +
                                 std::to_string(e.column) + ": " + e.what()));
  }
}

/// A RuleError in an inline `rules_text`. For a literal block (`|`) the rule text's line
/// L is the file line L after the indicator, and its column is shifted by the block's
/// indentation; any other scalar style is reported at the scalar with the rule position.
void Loader::rule_error_inline(const Ref& r, const decision::RuleError& e) const {
  const YAML::Mark m = r.node.Mark();
  const std::string& src = text();
  const std::string rule_pos =
      "line " + std::to_string(e.line) + ", column " + std::to_string(e.column);
  const bool literal = !m.is_null() && m.pos >= 0 && static_cast<std::size_t>(m.pos) < src.size() &&
                       src[m.pos] == '|';
  if (literal) {
    // Find the file line that holds the rule text's line e.line.
    std::size_t pos = static_cast<std::size_t>(m.pos);
    bool ok = true;
    for (int i = 0; i < e.line && ok; ++i) {
      pos = src.find('\n', pos);
      ok = pos != std::string::npos;
      if (ok) ++pos;
    }
    std::size_t rule_line_start = 0;
    for (int i = 1; i < e.line && rule_line_start != std::string::npos; ++i) {
      rule_line_start = r.node.Scalar().find('\n', rule_line_start);
      if (rule_line_start != std::string::npos) ++rule_line_start;
    }
    if (ok && rule_line_start != std::string::npos) {
      auto lead = [](const std::string& s, std::size_t from) {
        std::size_t n = 0;
        while (from + n < s.size() && s[from + n] == ' ') ++n;
        return n;
      };
      const std::size_t file_lead = lead(src, pos);
      const std::size_t rule_lead = lead(r.node.Scalar(), rule_line_start);
      const std::size_t indent = file_lead >= rule_lead ? file_lead - rule_lead : 0;
      YAML::Mark at_rule = m;
      at_rule.line = m.line + e.line;
      at_rule.column = static_cast<int>(indent) + e.column - 1;
      fail(r.path, at_rule, std::string("decision.rules_text: ") + e.what());
    }
  }
  bad(r, rule_pos + " of the rule table: " + e.what());
}

// ---------------------------------------------------------------------------------------
// Checks of the whole scenario

void Loader::check_arena(const Scenario& s) const {
  const Vec2 side = s.arena.max - s.arena.min;
  if (side.maxCoeff() <= schema::kMaxArenaSide_m) return;
  const std::string what = point(side) + " m; each side may be at most " +
                           number_text(schema::kMaxArenaSide_m) +
                           " m (every hunter keeps a 3 m search grid of the arena)";
  if (s.arena.given) bad(*marks_.arena_max, "the arena is " + what);
  bad(*marks_.hunters, "the arena derived from the starts, obstacles and waypoints is " + what);
}

void Loader::check_noise(const Scenario& s) const {
  // A position noise beyond the arena's size senses nothing of use; bounded by the arena
  // it stays finite in every sum it enters.
  const double longer = (s.arena.max - s.arena.min).maxCoeff();
  for (const auto& [ref, v] : {std::pair{&marks_.noise_position, s.noise.position_m},
                               std::pair{&marks_.noise_sighting, s.noise.sighting_m}}) {
    if (*ref && v > longer) {
      bad(**ref, "must be at most the arena's longer side (" + number_text(longer) + " m), got " +
                     (*ref)->node.Scalar());
    }
  }
}

/// Whether a start lies in the arena (borders included).
bool inside(const Vec2& p, const ArenaSpec& a) {
  return p.x() >= a.min.x() && p.x() <= a.max.x() && p.y() >= a.min.y() && p.y() <= a.max.y();
}

void Loader::check_starts(const Scenario& s) const {
  const double r_u = s.vehicle.radius_m;
  // Vehicle k: 0 the target, 1..N the hunters in file order.
  const std::size_t n = s.hunters.size() + 1;
  auto pos = [&](std::size_t k) {
    return k == 0 ? s.target.pose.position() : s.hunters[k - 1].pose.position();
  };
  auto ref = [&](std::size_t k) -> const Ref& {
    return k == 0 ? *marks_.target_pose : marks_.hunter_poses[k - 1];
  };
  auto name = [&](std::size_t k) {
    return k == 0 ? std::string("the target") : "hunter " + std::to_string(s.hunters[k - 1].id);
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!inside(pos(k), s.arena)) {
      bad(ref(k), "start " + point(pos(k)) + " is outside the arena " + point(s.arena.min) +
                      " to " + point(s.arena.max));
    }
  }
  // Bodies that overlap at the start are a collision at tick 0. Cells of side 2 R_u:
  // two overlapping bodies lie in the same or adjacent cells, so each vehicle is
  // compared with the few in the 3 x 3 cells around it (linear, not N^2).
  const double cell = 2.0 * r_u;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  grid.reserve(n);
  auto key = [&](std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint64_t>(cy & 0xffffffff);
  };
  auto cell_of = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = pos(k);
    const std::int64_t cx = cell_of(p.x()), cy = cell_of(p.y());
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (std::size_t j : it->second) {
          const double d = (pos(j) - p).norm();
          if (d < 2.0 * r_u) {
            bad(ref(k), "starts " + number_text(d) + " m from " + name(j) +
                            ": their bodies overlap (radius " + number_text(r_u) +
                            " m each), a collision at the start");
          }
        }
      }
    }
    grid[key(cx, cy)].push_back(k);
  }
}

void Loader::check_obstacles(const Scenario& s) const {
  const double r_u = s.vehicle.radius_m;
  // At most kMaxObstacles x (kMaxHunters + 1) distances: bounded, and small.
  for (std::size_t o = 0; o < s.obstacles.size(); ++o) {
    const ObstacleSpec& ob = s.obstacles[o];
    for (std::size_t i = 0; i < s.hunters.size(); ++i) {
      const double d = (s.hunters[i].pose.position() - ob.center).norm();
      if (d < ob.radius_m + r_u) {
        bad(marks_.hunter_poses[i], "hunter " + std::to_string(s.hunters[i].id) +
                                        " starts inside obstacles[" + std::to_string(o) +
                                        "] (centre " + number_text(d) + " m away, under radius " +
                                        number_text(ob.radius_m) + " + body " + number_text(r_u) +
                                        " m): a collision at the start");
      }
    }
    const double d = (s.target.pose.position() - ob.center).norm();
    if (d < ob.radius_m + r_u) {
      warn(*marks_.target_pose, "the target starts inside obstacles[" + std::to_string(o) +
                                    "] (centre " + number_text(d) + " m away)");
    }
  }
}

// A `miss` is the record of a hunter lost while a tick was computed (docs/FAULTS.md): its
// kill follows at the next tick. Alone, every process that expects the hunter's samples of
// that tick would wait for them, so a scenario may hold a miss only with that kill.
void Loader::check_events(const Scenario& s) const {
  std::set<std::pair<int, std::int64_t>> kills;  // (hunter, tick)
  for (const EventSpec& e : s.events)
    if (e.kind == EventKind::kill) kills.insert({e.hunter, ticks(e.at_s, s.dt_s)});
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const EventSpec& e = s.events[i];
    if (e.at_s > s.duration_s) {
      warn(marks_.event_at[i], number_text(e.at_s) + " s is after the run's end (duration " +
                                   number_text(s.duration_s) + " s): it never happens");
    }
    const std::int64_t k = ticks(e.at_s, s.dt_s);
    if (e.kind == EventKind::miss && !kills.count({e.hunter, k + 1})) {
      bad(marks_.event_action[i],
          "hunter " + std::to_string(e.hunter) + " misses tick " + std::to_string(k) +
              ", so a kill of it must follow at tick " + std::to_string(k + 1) +
              " (a miss records a hunter lost during a tick; it is never alone)");
    }
  }
}

Scenario load_tree(const std::string& text, const std::string& origin,
                   const std::vector<Override>& overrides, const std::string& base_dir,
                   std::vector<std::string>* warnings) {
  YAML::Node root;
  const std::string at_start = origin + ":1:1: ";
  try {
    const Census scan =
        take_census(text, {schema::kMaxNodes, schema::kMaxDepth, schema::kMaxHunters});
    if (scan.refused) {
      throw ScenarioError(one_line(origin + ":" + std::to_string(scan.refused->line + 1) + ":" +
                                   std::to_string(scan.refused->column + 1) + ": " +
                                   (scan.syntax ? "YAML syntax error: " : "") + scan.why));
    }
    if (scan.documents == 0) throw ScenarioError(at_start + "empty scenario (no YAML document)");
    if (scan.documents > 1) {
      throw ScenarioError(origin + ":" + std::to_string(scan.second.line + 1) + ":" +
                          std::to_string(scan.second.column + 1) +
                          ": a second YAML document; a scenario file holds exactly one");
    }
    root = YAML::Load(text);  // the one document
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(one_line(origin + ":" + std::to_string(e.mark.line + 1) + ":" +
                                 std::to_string(e.mark.column + 1) +
                                 ": YAML syntax error: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(one_line(at_start + "cannot read YAML: " + e.msg));
  }
  Loader loader(origin, text, base_dir, warnings);
  for (const Override& o : overrides) loader.apply(root, o);
  return loader.load(root);
}

}  // namespace

Override parse_override(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos)
    throw ScenarioError(one_line("--set " + arg + ": expected KEY=VALUE (no '=')"));
  Override o{arg.substr(0, eq), arg.substr(eq + 1)};
  if (o.key.empty()) throw ScenarioError(one_line("--set " + arg + ": empty KEY in KEY=VALUE"));
  for (const std::string& part : split_key(o.key)) {
    if (part.empty())
      throw ScenarioError(one_line("--set " + arg + ": empty component in the key path"));
  }
  return o;
}

Scenario load_string(const std::string& text, const std::string& origin,
                     const std::vector<Override>& overrides, const std::string& base_dir,
                     std::vector<std::string>* warnings) {
  if (text.size() > schema::kMaxFileBytes) {
    throw ScenarioError(one_line(origin + ": larger than " +
                                 std::to_string(schema::kMaxFileBytes >> 20) + " MiB (" +
                                 std::to_string(text.size()) + " bytes)"));
  }
  return load_tree(text, origin, overrides, base_dir, warnings);
}

Scenario load_file(const std::string& path, const std::vector<Override>& overrides,
                   std::vector<std::string>* warnings) {
  std::string why;
  const auto text = read_regular_file(path, schema::kMaxFileBytes, why);
  if (!text) throw ScenarioError(one_line(path + ": cannot read the scenario file: " + why));
  return load_tree(*text, path, overrides, fs::path(path).parent_path().string(), warnings);
}

Scenario load_default(const std::vector<Override>& overrides, std::vector<std::string>* warnings) {
  return load_tree(default_scenario_text(), "(built-in paper-5.2.yaml)", overrides, ".", warnings);
}

}  // namespace corral::scenario
