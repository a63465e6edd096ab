// SPDX-License-Identifier: Apache-2.0
/// @file emit.cpp
/// The resolved scenario written out: as YAML that the strict loader reads back to an
/// equal Scenario, and as JSON for run.json. Both walk the schema (scenario_schema.h):
/// every plain key is written from its accessor in the table's order; the Code keys
/// (nested sections and lists) by the writers below, and a Code key with no writer is a
/// logic_error, so a key added to the table cannot be left out silently.
///
/// The YAML is written by hand rather than with YAML::Emitter so that the layout follows
/// the reference section by section, lists of small mappings one per line, and every
/// number in its shortest round-trip form.
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "corral/common/scenario_schema.h"
#include "corral/decision/fuzzy.h"
#include "corral/scenario/json.h"
#include "corral/scenario/loader.h"

namespace corral::scenario {
namespace {

using schema::Field;
using schema::number_text;
using schema::Section;

// ---------------------------------------------------------------------------------------
// YAML values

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

std::string yaml_value(double v) {
  return number_text(v);
}
std::string yaml_value(int v) {
  return std::to_string(v);
}
std::string yaml_value(std::uint64_t v) {
  return std::to_string(v);
}
std::string yaml_value(bool v) {
  return v ? "true" : "false";
}
std::string yaml_value(const std::string& v) {
  return quoted(v);
}
std::string yaml_value(const Vec2& v) {
  return "[" + number_text(v.x()) + ", " + number_text(v.y()) + "]";
}
std::string yaml_value(const Pose& p) {
  return "[" + number_text(p.x) + ", " + number_text(p.y) + ", " + number_text(p.theta) + "]";
}
std::string yaml_value(const FuzzySet& f) {
  return "[" + number_text(f.a) + ", " + number_text(f.b) + ", " + number_text(f.c) + ", " +
         number_text(f.d) + "]";
}
template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
std::string yaml_value(E v) {
  return to_string(v);
}

/// The text of a plain field of `rec`, or nullopt when it has nothing to write (an
/// unset optional: an edge parameter left to the default).
template <class R>
std::optional<std::string> yaml_text(const Field<R>& f, const R& rec) {
  return std::visit(
      [&](const auto& acc) -> std::optional<std::string> {
        using A = std::decay_t<decltype(acc)>;
        if constexpr (std::is_same_v<A, schema::Code>) {
          return std::nullopt;
        } else {
          const auto& v = acc.get(rec);
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::optional<double>>) {
            if (!v) return std::nullopt;
            return yaml_value(*v);
          } else {
            return yaml_value(v);
          }
        }
      },
      f.access);
}

/// Writes a Code key (or takes over a plain one); false: not handled.
using Custom = std::function<bool(std::string_view key)>;

[[noreturn]] void no_writer(std::string_view section, std::string_view key) {
  throw std::logic_error("scenario emitter: no writer for '" + std::string(section) +
                         (section.empty() ? "" : ".") + std::string(key) + "'");
}

struct Yaml {
  std::string out;
  void line(const std::string& l) { out += l + "\n"; }

  /// `key:` and one line per field, indented.
  template <class R>
  void block(const std::string& key, const Section<R>& sec, const R& rec, int indent,
             const Custom& custom = nullptr) {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    line(pad + key + ":");
    fields(sec, rec, indent + 2, custom);
  }
  template <class R>
  void fields(const Section<R>& sec, const R& rec, int indent, const Custom& custom = nullptr) {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    for (const Field<R>& f : sec.fields) {
      if (custom && custom(f.key)) continue;
      if (f.is_code()) no_writer(sec.path, f.key);
      if (auto t = yaml_text(f, rec)) line(pad + std::string(f.key) + ": " + *t);
    }
  }
};

/// `{k: v, k: v}`: every plain field that has a value (no Code fields).
template <class R>
std::string flow(const Section<R>& sec, const R& rec) {
  std::string s;
  for (const Field<R>& f : sec.fields) {
    if (f.is_code()) no_writer(sec.path, f.key);
    if (auto t = yaml_text(f, rec)) s += (s.empty() ? "" : ", ") + std::string(f.key) + ": " + *t;
  }
  return "{" + s + "}";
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
std::string block_scalar(const std::string& key, const std::string& s, int indent) {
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

/// The rule table is written as `rules: default` when it is the built-in one.
bool default_rules(const DecisionSpec& d) {
  return d.rules_text == decision::default_rules_text();
}

template <class T, class F>
void yaml_list(Yaml& y, const std::string& key, const std::vector<T>& items, int indent, F&& item) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (items.empty()) {
    y.line(pad + key + ": []");
    return;
  }
  y.line(pad + key + ":");
  for (const T& v : items) y.line(pad + "  - " + item(v));
}

std::string yaml_event(const EventSpec& e) {
  std::string ev = "{at: " + number_text(e.at_s) + ", " + to_string(e.kind) + ": ";
  switch (e.kind) {
    case EventKind::edge: ev += flow(schema::event_edge(), e.edge); break;
    case EventKind::all_edges: ev += flow(schema::event_all_edges(), e.edge.params); break;
    default: ev += std::to_string(e.hunter);
  }
  return ev + "}";
}

void yaml_topology(Yaml& y, const TopologySpec& t) {
  y.block("topology", schema::topology(), t, 0, [&](std::string_view key) {
    if (key == "links") {
      if (!t.links) {
        // Kept implicit so the scenario reads back equal (links == nullopt).
        y.line("  # links omitted: the undirected ring over the hunters in the listed order");
      } else {
        yaml_list(y, "links", *t.links, 2, [](const std::pair<int, int>& l) {
          return "[" + std::to_string(l.first) + ", " + std::to_string(l.second) + "]";
        });
      }
      return true;
    }
    if (key == "edges") {
      yaml_list(y, "edges", t.edges, 2,
                [](const EdgeSpec& e) { return flow(schema::topology_edge(), e); });
      return true;
    }
    return false;
  });
}

void yaml_decision(Yaml& y, const DecisionSpec& d) {
  y.block("decision", schema::decision(), d, 0, [&](std::string_view key) {
    if (key == "sets") {
      y.block("sets", schema::decision_sets(), d, 2);
      return true;
    }
    if (key == "rules") {
      // `rules` as written (for the record); the inline text wins when read back, so the
      // file need not exist where the YAML is read.
      y.line("  rules: " +
             (default_rules(d) || d.rules == "default" ? std::string("default") : quoted(d.rules)));
      return true;
    }
    if (key == "rules_text") {
      if (!default_rules(d) && !d.rules_text.empty())
        y.out += "  " + block_scalar("rules_text", d.rules_text, 4);
      return true;
    }
    return false;
  });
}

/// A section of the top level, by key.
bool yaml_section(Yaml& y, const Scenario& s, std::string_view key) {
  if (key == "arena") {
    y.block("arena", schema::arena(), s.arena, 0);
  } else if (key == "hunters") {
    yaml_list(y, "hunters", s.hunters, 0,
              [](const HunterSpec& h) { return flow(schema::hunter(), h); });
  } else if (key == "target") {
    y.block("target", schema::target(), s.target, 0, [&](std::string_view k) {
      if (k != "waypoints") return false;
      yaml_list(y, "waypoints", s.target.waypoints, 2, [](const Vec2& w) { return yaml_value(w); });
      return true;
    });
  } else if (key == "obstacles") {
    yaml_list(y, "obstacles", s.obstacles, 0,
              [](const ObstacleSpec& o) { return flow(schema::obstacle(), o); });
  } else if (key == "topology") {
    yaml_topology(y, s.topology);
  } else if (key == "capture") {
    y.block("capture", schema::capture(), s.capture, 0);
  } else if (key == "randomize") {
    y.block("randomize", schema::randomize(), s.randomize, 0);
  } else if (key == "noise") {
    y.block("noise", schema::noise(), s.noise, 0);
  } else if (key == "events") {
    yaml_list(y, "events", s.events, 0, yaml_event);
  } else if (key == "vehicle") {
    y.block("vehicle", schema::vehicle(), s.vehicle, 0);
  } else if (key == "controller") {
    y.block("controller", schema::controller(), s.controller, 0);
  } else if (key == "decision") {
    yaml_decision(y, s.decision);
  } else {
    return false;
  }
  return true;
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  Yaml y;
  y.line("# Resolved scenario written by corral: every default filled in.");
  y.fields(schema::top(), s, 0, [&](std::string_view key) { return yaml_section(y, s, key); });
  return y.out;
}

namespace {

// ---------------------------------------------------------------------------------------
// JSON

using nlohmann::json;

/// JSON has no infinity: the contract's run.json writes it as the string "inf".
json jnum(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return nullptr;
  return v;
}

json json_value(double v) {
  return jnum(v);
}
json json_value(int v) {
  return v;
}
json json_value(std::uint64_t v) {
  return v;
}
json json_value(bool v) {
  return v;
}
json json_value(const std::string& v) {
  return v;
}
json json_value(const Vec2& v) {
  return json::array({jnum(v.x()), jnum(v.y())});
}
json json_value(const Pose& p) {
  return json::array({jnum(p.x), jnum(p.y), jnum(p.theta)});
}
json json_value(const FuzzySet& f) {
  return json::array({jnum(f.a), jnum(f.b), jnum(f.c), jnum(f.d)});
}
template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
json json_value(E v) {
  return to_string(v);
}

/// Writes a Code key into `j` (or takes over a plain one); false: not handled.
using JCustom = std::function<bool(std::string_view key, json& j)>;

/// The section as an object: every plain field that has a value, Code ones by `custom`.
template <class R>
json object(const Section<R>& sec, const R& rec, const JCustom& custom = nullptr) {
  json j = json::object();
  for (const Field<R>& f : sec.fields) {
    if (custom && custom(f.key, j)) continue;
    if (f.is_code()) no_writer(sec.path, f.key);
    std::visit(
        [&](const auto& acc) {
          using A = std::decay_t<decltype(acc)>;
          if constexpr (!std::is_same_v<A, schema::Code>) {
            const auto& v = acc.get(rec);
            if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::optional<double>>) {
              if (v) j[std::string(f.key)] = jnum(*v);
            } else {
              j[std::string(f.key)] = json_value(v);
            }
          }
        },
        f.access);
  }
  return j;
}

template <class T, class F>
json json_list(const std::vector<T>& items, F&& item) {
  json a = json::array();
  for (const T& v : items) a.push_back(item(v));
  return a;
}

json json_event(const EventSpec& e) {
  json ev = {{"at", jnum(e.at_s)}};
  switch (e.kind) {
    case EventKind::edge: ev["edge"] = object(schema::event_edge(), e.edge); break;
    case EventKind::all_edges:
      ev["all_edges"] = object(schema::event_all_edges(), e.edge.params);
      break;
    default: ev[to_string(e.kind)] = e.hunter;
  }
  return ev;
}

json json_topology(const Scenario& s) {
  const TopologySpec& t = s.topology;
  return object(schema::topology(), t, [&](std::string_view key, json& j) {
    if (key == "links") {
      json links = json::array();
      if (t.links) {
        for (const auto& [a, c] : *t.links) links.push_back({a, c});
      } else {
        // Resolved: the undirected ring over the hunters in the listed order.
        const auto ids = s.hunter_ids();
        for (std::size_t i = 0; i < ids.size() && ids.size() > 1; ++i)
          links.push_back({ids[i], ids[(i + 1) % ids.size()]});
      }
      j["links"] = links;
      return true;
    }
    if (key == "edges") {
      j["edges"] = json_list(t.edges, [&](EdgeSpec e) {
        // Resolved: an unset parameter of a listed edge is the topology default.
        e.params.delay_s = e.params.delay_s.value_or(t.delay_s);
        e.params.loss = e.params.loss.value_or(t.loss);
        e.params.jitter_s = e.params.jitter_s.value_or(t.jitter_s);
        return object(schema::topology_edge(), e);
      });
      return true;
    }
    return false;
  });
}

json json_decision(const DecisionSpec& d) {
  return object(schema::decision(), d, [&](std::string_view key, json& j) {
    if (key == "sets") {
      j["sets"] = object(schema::decision_sets(), d);
      return true;
    }
    if (key == "rules_text") {
      j["rules_text"] = d.rules_text;
      return true;
    }
    return false;
  });
}

bool json_section(const Scenario& s, std::string_view key, json& j) {
  const std::string k(key);
  if (key == "arena") {
    j[k] = object(schema::arena(), s.arena);
  } else if (key == "hunters") {
    j[k] = json_list(s.hunters, [](const HunterSpec& h) { return object(schema::hunter(), h); });
  } else if (key == "target") {
    j[k] = object(schema::target(), s.target, [&](std::string_view w, json& t) {
      if (w != "waypoints") return false;
      t["waypoints"] = json_list(s.target.waypoints, [](const Vec2& v) { return json_value(v); });
      return true;
    });
  } else if (key == "obstacles") {
    j[k] =
        json_list(s.obstacles, [](const ObstacleSpec& o) { return object(schema::obstacle(), o); });
  } else if (key == "topology") {
    j[k] = json_topology(s);
  } else if (key == "capture") {
    j[k] = object(schema::capture(), s.capture);
  } else if (key == "randomize") {
    j[k] = object(schema::randomize(), s.randomize);
  } else if (key == "noise") {
    j[k] = object(schema::noise(), s.noise);
  } else if (key == "events") {
    j[k] = json_list(s.events, json_event);
  } else if (key == "vehicle") {
    j[k] = object(schema::vehicle(), s.vehicle);
  } else if (key == "controller") {
    j[k] = object(schema::controller(), s.controller);
  } else if (key == "decision") {
    j[k] = json_decision(s.decision);
  } else {
    return false;
  }
  return true;
}

}  // namespace

nlohmann::json to_json(const Scenario& s) {
  return object(schema::top(), s,
                [&](std::string_view key, json& j) { return json_section(s, key, j); });
}

}  // namespace corral::scenario
