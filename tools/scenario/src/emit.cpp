// SPDX-License-Identifier: Apache-2.0
/// @file emit.cpp
/// The resolved scenario written out: as YAML that the strict loader reads back to an
/// equal Scenario, and as JSON for run.json.
///
/// The YAML is written by hand rather than with YAML::Emitter so that the layout follows
/// scenario-format.md section by section and every number is exactly "%.17g".
#include <cmath>
#include <cstdio>
#include <string>

#include "corral/decision/fuzzy.h"
#include "corral/scenario/json.h"
#include "corral/scenario/loader.h"

namespace corral::scenario {
namespace {

/// Round-trip precision (scenario-format.md: "%.17g"); YAML's spellings of infinity.
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  std::string s(buf);
  // "1e+21" is a float in YAML 1.2 but a string to YAML 1.1 readers: give it a dot.
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

std::string vec(const Vec2& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + "]";
}

std::string pose(const Pose& p) {
  return "[" + num(p.x) + ", " + num(p.y) + ", " + num(p.theta) + "]";
}

std::string set(const FuzzySet& f) {
  return "[" + num(f.a) + ", " + num(f.b) + ", " + num(f.c) + ", " + num(f.d) + "]";
}

/// A double-quoted YAML string: always safe, whatever the text.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\x%02x", u);
          out += buf;
        } else {
          out += c;  // UTF-8 passes through
        }
    }
  }
  return out + "\"";
}

/// True when `s` reads back unchanged from a literal block at some indentation: no
/// control characters but tab, and a first line that does not start with white space
/// (which would be taken for indentation).
bool literal_safe(const std::string& s) {
  if (s.empty() || s[0] == ' ' || s[0] == '\t' || s[0] == '\n') return false;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) return false;
  }
  return true;
}

/// `key: |` with the text indented by `indent` spaces, the chomping indicator chosen so
/// the trailing newlines come back exactly; falls back to a quoted string.
std::string block(const std::string& key, const std::string& s, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (!literal_safe(s)) return key + ": " + quoted(s) + "\n";
  std::string body = s;
  std::string chomp;
  if (body.back() != '\n') {
    chomp = "-";  // no final newline
  } else if (body.size() >= 2 && body[body.size() - 2] == '\n') {
    chomp = "+";  // several: keep them all
  }
  if (body.back() == '\n') body.pop_back();
  std::string out = key + ": |" + chomp + "\n";
  std::size_t start = 0;
  for (;;) {
    const std::size_t stop = body.find('\n', start);
    const std::string line = body.substr(start, stop == std::string::npos ? stop : stop - start);
    out += line.empty() ? "\n" : pad + line + "\n";
    if (stop == std::string::npos) break;
    start = stop + 1;
  }
  return out;
}

std::string edge_params_yaml(const EdgeParamsSpec& p) {
  std::string s;
  if (p.delay_s) s += ", delay: " + num(*p.delay_s);
  if (p.loss) s += ", loss: " + num(*p.loss);
  if (p.jitter_s) s += ", jitter: " + num(*p.jitter_s);
  return s;
}

std::string b(bool v) {
  return v ? "true" : "false";
}

/// The rule table is written as `rules: default` when it is the built-in one.
bool default_rules(const DecisionSpec& d) {
  return d.rules_text == decision::default_rules_text();
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  std::string y;
  auto line = [&y](const std::string& l) { y += l + "\n"; };
  line("# Resolved scenario written by corral: every default filled in.");
  line("name: " + quoted(s.name));
  line("seed: " + std::to_string(s.seed));
  line("duration: " + num(s.duration_s));
  line("dt: " + num(s.dt_s));
  line(std::string("clock: ") + to_string(s.clock));
  line("arena:");
  line("  min: " + vec(s.arena.min));
  line("  max: " + vec(s.arena.max));
  line("hunters:");
  for (const auto& h : s.hunters)
    line("  - {id: " + std::to_string(h.id) + ", pose: " + pose(h.pose) + "}");
  line("target:");
  line("  pose: " + pose(s.target.pose));
  line(std::string("  behavior: ") + to_string(s.target.behavior));
  line("  speed: " + num(s.target.speed_mps));
  if (s.target.waypoints.empty()) {
    line("  waypoints: []");
  } else {
    line("  waypoints:");
    for (const auto& w : s.target.waypoints) line("    - " + vec(w));
  }
  if (s.obstacles.empty()) {
    line("obstacles: []");
  } else {
    line("obstacles:");
    for (const auto& o : s.obstacles) {
      line("  - {center: " + vec(o.center) + ", radius: " + num(o.radius_m) +
           ", detection_radius: " + num(o.detection_radius_m) +
           ", velocity: " + vec(o.velocity_mps) + "}");
    }
  }
  const TopologySpec& t = s.topology;
  line("topology:");
  line("  delay: " + num(t.delay_s));
  line("  loss: " + num(t.loss));
  line("  jitter: " + num(t.jitter_s));
  line("  decision_delay: " + num(t.decision_delay_s));
  if (!t.links) {
    // Kept implicit so the scenario reads back equal (links == nullopt).
    line("  # links omitted: the undirected ring over the hunters in the listed order");
  } else if (t.links->empty()) {
    line("  links: []");
  } else {
    line("  links:");
    for (const auto& [a, c] : *t.links)
      line("    - [" + std::to_string(a) + ", " + std::to_string(c) + "]");
  }
  if (t.edges.empty()) {
    line("  edges: []");
  } else {
    line("  edges:");
    for (const auto& e : t.edges) {
      line("    - {from: " + std::to_string(e.from) + ", to: " + std::to_string(e.to) +
           edge_params_yaml(e.params) + "}");
    }
  }
  line(std::string("strategy: ") + to_string(s.strategy));
  line("capture:");
  line("  radius: " + num(s.capture.radius_m));
  line("  tolerance: " + num(s.capture.tolerance_m));
  line("  hold: " + num(s.capture.hold_s));
  line("randomize:");
  line("  position_jitter: " + num(s.randomize.position_jitter_m));
  line("  heading: " + b(s.randomize.heading));
  line("  target_heading: " + b(s.randomize.target_heading));
  line("noise:");
  line("  position: " + num(s.noise.position_m));
  line("  heading: " + num(s.noise.heading_rad));
  line("  sighting: " + num(s.noise.sighting_m));
  line("  wheel: " + num(s.noise.wheel_mps));
  if (s.events.empty()) {
    line("events: []");
  } else {
    line("events:");
    for (const auto& e : s.events) {
      std::string ev = "  - {at: " + num(e.at_s) + ", " + to_string(e.kind) + ": ";
      switch (e.kind) {
        case EventKind::edge:
          ev += "{from: " + std::to_string(e.edge.from) + ", to: " + std::to_string(e.edge.to) +
                edge_params_yaml(e.edge.params) + "}";
          break;
        case EventKind::all_edges: {
          const std::string params = edge_params_yaml(e.edge.params);  // ", delay: ..."
          ev += "{" + (params.empty() ? params : params.substr(2)) + "}";
        } break;
        default: ev += std::to_string(e.hunter);
      }
      line(ev + "}");
    }
  }
  const VehicleSpec& v = s.vehicle;
  line("vehicle:");
  line("  wheel_base: " + num(v.wheel_base_m));
  line("  radius: " + num(v.radius_m));
  line("  max_wheel_speed: " + num(v.max_wheel_speed_mps));
  line("  max_turn_rate: " + num(v.max_turn_rate_radps));
  line("  sensing_range: " + num(v.sensing_range_m));
  line("  line_of_sight: " + b(v.line_of_sight));
  const ControllerSpec& c = s.controller;
  line("controller:");
  line("  w_p: " + num(c.w_p));
  line("  w_c: " + num(c.w_c));
  line("  kappa: " + num(c.kappa));
  line("  phi: " + num(c.phi));
  line("  d_goal: " + num(c.d_goal_m));
  line("  mu: " + num(c.mu));
  line("  c: " + num(c.c_m));
  line("  delta: " + num(c.delta_m));
  line("  k_v: " + num(c.k_v_s));
  line("  k_eta: " + num(c.k_eta_m));
  line("  vortex: " + b(c.vortex));
  line("  k_vehicle: " + num(c.k_vehicle));
  line("  gap_safe: " + num(c.gap_safe_m));
  line("  lookahead: " + num(c.lookahead_m));
  line(std::string("  delay_model: ") + to_string(c.delay_model));
  line("  predict_target: " + b(c.predict_target));
  const DecisionSpec& d = s.decision;
  line("decision:");
  line("  sets:");
  line("    S: " + set(d.S));
  line("    M: " + set(d.M));
  line("    L: " + set(d.L));
  line("  hunt_hold: " + num(d.hunt_hold));
  if (default_rules(d)) {
    line("  rules: default");
  } else {
    // `rules` as written (for the record); the inline text wins when read back, so the
    // file need not exist where the YAML is read.
    line("  rules: " + (d.rules == "default" ? std::string("default") : quoted(d.rules)));
    if (!d.rules_text.empty()) y += "  " + block("rules_text", d.rules_text, 4);
  }
  return y;
}

namespace {

/// JSON has no infinity: the contract's run.json writes it as the string "inf".
nlohmann::json jnum(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return nullptr;
  return v;
}

nlohmann::json jvec(const Vec2& v) {
  return nlohmann::json::array({jnum(v.x()), jnum(v.y())});
}

nlohmann::json jpose(const Pose& p) {
  return nlohmann::json::array({jnum(p.x), jnum(p.y), jnum(p.theta)});
}

nlohmann::json jset(const FuzzySet& f) {
  return nlohmann::json::array({jnum(f.a), jnum(f.b), jnum(f.c), jnum(f.d)});
}

/// Only the parameters that are set (an event's unset ones mean "unchanged").
void put_params(nlohmann::json& j, const EdgeParamsSpec& p) {
  if (p.delay_s) j["delay"] = jnum(*p.delay_s);
  if (p.loss) j["loss"] = jnum(*p.loss);
  if (p.jitter_s) j["jitter"] = jnum(*p.jitter_s);
}

}  // namespace

nlohmann::json to_json(const Scenario& s) {
  using nlohmann::json;
  json j = json::object();
  j["name"] = s.name;
  j["seed"] = s.seed;
  j["duration"] = jnum(s.duration_s);
  j["dt"] = jnum(s.dt_s);
  j["clock"] = to_string(s.clock);
  j["arena"] = {{"min", jvec(s.arena.min)}, {"max", jvec(s.arena.max)}};

  json hunters = json::array();
  for (const auto& h : s.hunters) hunters.push_back({{"id", h.id}, {"pose", jpose(h.pose)}});
  j["hunters"] = hunters;

  json waypoints = json::array();
  for (const auto& w : s.target.waypoints) waypoints.push_back(jvec(w));
  j["target"] = {{"pose", jpose(s.target.pose)},
                 {"behavior", to_string(s.target.behavior)},
                 {"speed", jnum(s.target.speed_mps)},
                 {"waypoints", waypoints}};

  json obstacles = json::array();
  for (const auto& o : s.obstacles) {
    obstacles.push_back({{"center", jvec(o.center)},
                         {"radius", jnum(o.radius_m)},
                         {"detection_radius", jnum(o.detection_radius_m)},
                         {"velocity", jvec(o.velocity_mps)}});
  }
  j["obstacles"] = obstacles;

  const TopologySpec& t = s.topology;
  json links = json::array();
  if (t.links) {
    for (const auto& [a, c] : *t.links) links.push_back({a, c});
  } else {
    // Resolved: the undirected ring over the hunters in the listed order.
    const auto ids = s.hunter_ids();
    for (std::size_t i = 0; i < ids.size() && ids.size() > 1; ++i)
      links.push_back({ids[i], ids[(i + 1) % ids.size()]});
  }
  json edges = json::array();
  for (const auto& e : t.edges) {
    // Resolved: an unset parameter of a listed edge is the topology default.
    edges.push_back({{"from", e.from},
                     {"to", e.to},
                     {"delay", jnum(e.params.delay_s.value_or(t.delay_s))},
                     {"loss", jnum(e.params.loss.value_or(t.loss))},
                     {"jitter", jnum(e.params.jitter_s.value_or(t.jitter_s))}});
  }
  j["topology"] = {{"delay", jnum(t.delay_s)},
                   {"loss", jnum(t.loss)},
                   {"jitter", jnum(t.jitter_s)},
                   {"decision_delay", jnum(t.decision_delay_s)},
                   {"links", links},
                   {"edges", edges}};

  j["strategy"] = to_string(s.strategy);
  j["capture"] = {{"radius", jnum(s.capture.radius_m)},
                  {"tolerance", jnum(s.capture.tolerance_m)},
                  {"hold", jnum(s.capture.hold_s)}};
  j["randomize"] = {{"position_jitter", jnum(s.randomize.position_jitter_m)},
                    {"heading", s.randomize.heading},
                    {"target_heading", s.randomize.target_heading}};
  j["noise"] = {{"position", jnum(s.noise.position_m)},
                {"heading", jnum(s.noise.heading_rad)},
                {"sighting", jnum(s.noise.sighting_m)},
                {"wheel", jnum(s.noise.wheel_mps)}};

  json events = json::array();
  for (const auto& e : s.events) {
    json ev = {{"at", jnum(e.at_s)}};
    switch (e.kind) {
      case EventKind::edge: {
        json edge = {{"from", e.edge.from}, {"to", e.edge.to}};
        put_params(edge, e.edge.params);
        ev["edge"] = edge;
        break;
      }
      case EventKind::all_edges: {
        json params = json::object();
        put_params(params, e.edge.params);
        ev["all_edges"] = params;
        break;
      }
      default: ev[to_string(e.kind)] = e.hunter;
    }
    events.push_back(ev);
  }
  j["events"] = events;

  const VehicleSpec& v = s.vehicle;
  j["vehicle"] = {{"wheel_base", jnum(v.wheel_base_m)},
                  {"radius", jnum(v.radius_m)},
                  {"max_wheel_speed", jnum(v.max_wheel_speed_mps)},
                  {"max_turn_rate", jnum(v.max_turn_rate_radps)},
                  {"sensing_range", jnum(v.sensing_range_m)},
                  {"line_of_sight", v.line_of_sight}};
  const ControllerSpec& c = s.controller;
  j["controller"] = {{"w_p", jnum(c.w_p)},
                     {"w_c", jnum(c.w_c)},
                     {"kappa", jnum(c.kappa)},
                     {"phi", jnum(c.phi)},
                     {"d_goal", jnum(c.d_goal_m)},
                     {"mu", jnum(c.mu)},
                     {"c", jnum(c.c_m)},
                     {"delta", jnum(c.delta_m)},
                     {"k_v", jnum(c.k_v_s)},
                     {"k_eta", jnum(c.k_eta_m)},
                     {"vortex", c.vortex},
                     {"k_vehicle", jnum(c.k_vehicle)},
                     {"gap_safe", jnum(c.gap_safe_m)},
                     {"lookahead", jnum(c.lookahead_m)},
                     {"delay_model", to_string(c.delay_model)},
                     {"predict_target", c.predict_target}};
  const DecisionSpec& d = s.decision;
  j["decision"] = {{"sets", {{"S", jset(d.S)}, {"M", jset(d.M)}, {"L", jset(d.L)}}},
                   {"hunt_hold", jnum(d.hunt_hold)},
                   {"rules", d.rules},
                   {"rules_text", d.rules_text}};
  return j;
}

}  // namespace corral::scenario
