// SPDX-License-Identifier: Apache-2.0
/// @file scenario_schema.h
/// The scenario schema, written once: every key of a scenario file with the member of
/// `Scenario` it fills, its default (the struct's own), range, unit and one-line
/// meaning. The strict loader (scenario/), both emitters (to_yaml, to_json), the checks
/// of `corral inject` (bus/inject.cpp) and the reference page docs/SCENARIO.md
/// (`corral scenario keys --markdown`) all read this table; no other file lists keys or
/// ranges. Pure data, no YAML (style.md: pure cores). It is read at load and emit time
/// only, never per tick: the model's cores see the resolved `Scenario` structs.
///
/// A section is a mapping of the file (`controller`, `hunters[]` for each entry of the
/// `hunters` list, "" for the top level) and holds its fields in the order the file
/// and the emitters write them. A field is either a plain value that the table reads
/// and writes through its accessor (a number, an integer, a word, a point, ...), or a
/// `Code` field: a nested mapping or list that the loader and emitters handle with code
/// of their own (named here so that its key, meaning and bounds still come from here).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "corral/common/scenario.h"

namespace corral::schema {

// ---------------------------------------------------------------------------------------
// Limits: what a scenario may ask for. Each is stated in docs/SCENARIO.md (generated).

inline constexpr std::size_t kMinHunters = 3;
/// The most hunters a scenario may hold (issue 20 aims at 10,000).
inline constexpr std::size_t kMaxHunters = 10000;
/// Hunter ids are in [1, kMaxHunterId]: what the loader, `corral vehicle --id` and the
/// sample validation (bus/validate.cpp: only the scenario's ids) all accept.
inline constexpr int kMaxHunterId = 1000000;
inline constexpr std::size_t kMaxObstacles = 1000;
inline constexpr std::size_t kMaxEvents = 10000;
inline constexpr std::size_t kMaxWaypoints = 10000;
inline constexpr std::size_t kMaxLinks = 100000;
inline constexpr std::size_t kMaxEdges = 100000;
/// `name` (it names the output folder runs/NAME-DATE, within the 255-byte file names).
inline constexpr std::size_t kMaxNameBytes = 100;
/// A rule file's path (`decision.rules`), and the inline `decision.rules_text`.
inline constexpr std::size_t kMaxPathBytes = 4096;
inline constexpr std::size_t kMaxRulesBytes = 1 << 20;
/// Every position coordinate (starts, centres, waypoints, arena corners), m.
inline constexpr double kMaxCoordinate_m = 10000.0;
/// Each side of the arena, given or derived, m: every hunter keeps a 3 m search grid of
/// it (docs/SCENARIO.md "Limits").
inline constexpr double kMaxArenaSide_m = 5000.0;
/// Wheel, target, obstacle and noise speeds, m/s.
inline constexpr double kMaxSpeed_mps = 20.0;
/// A start heading before it is wrapped into (-pi, pi], rad.
inline constexpr double kMaxHeading_rad = 100.0;
/// The longest run, s (`duration`, and `events[].at`).
inline constexpr double kMaxDuration_s = 3600.0;

/// What the loader accepts of a file before it reads any key (scenario/loader.cpp).
inline constexpr std::size_t kMaxFileBytes = 16u << 20;  ///< 16 MiB
/// YAML nodes in the file, every alias counted as the nodes it stands for: 10,000
/// hunters take 80,000; yaml-cpp's tree costs some 460 bytes a node, so this also bounds
/// the memory a file can take to about 115 MB.
inline constexpr std::size_t kMaxNodes = 250000;
/// Nested mappings and sequences; a scenario needs 5.
inline constexpr std::size_t kMaxDepth = 32;

// ---------------------------------------------------------------------------------------
// Ranges as the reference writes them: "(0, 100]", "[0, 1)", ">= 0"

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  constexpr bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  /// "(0, 100]", "[0, 1)", ">= 0", "any".
  std::string text() const;
};

constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
constexpr Range open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}
constexpr Range closed_open(double lo, double hi) {
  return {lo, hi, false, true};
}
constexpr Range count(std::size_t lo, std::size_t hi) {
  return {static_cast<double>(lo), static_cast<double>(hi), false, false};
}

/// The shortest text that reads back to exactly v ("0.05", "1e-300", ".inf"): how the
/// emitters and the reference write numbers.
std::string number_text(double v);

// ---------------------------------------------------------------------------------------
// Words: the values of each enum, in the order the reference lists them

template <class E>
struct Choices;
template <>
struct Choices<ClockMode> {
  static constexpr std::array<ClockMode, 2> values{ClockMode::realtime, ClockMode::lockstep};
};
template <>
struct Choices<TargetBehavior> {
  static constexpr std::array<TargetBehavior, 4> values{
      TargetBehavior::static_target, TargetBehavior::constant_velocity, TargetBehavior::waypoints,
      TargetBehavior::evasive};
};
template <>
struct Choices<StrategyKind> {
  static constexpr std::array<StrategyKind, 4> values{
      StrategyKind::improved_apf, StrategyKind::classic_apf, StrategyKind::parallel_guidance,
      StrategyKind::contract_net};
};
template <>
struct Choices<DelayModel> {
  static constexpr std::array<DelayModel, 2> values{DelayModel::neighbour, DelayModel::full};
};
template <>
struct Choices<SearchKind> {
  static constexpr std::array<SearchKind, 2> values{SearchKind::cooperative, SearchKind::own_cells};
};
template <>
struct Choices<SafetyKind> {
  static constexpr std::array<SafetyKind, 2> values{SafetyKind::cbf, SafetyKind::none};
};

/// The enum value spelled `word`, if any.
template <class E>
std::optional<E> parse_choice(std::string_view word) {
  for (E v : Choices<E>::values)
    if (word == to_string(v)) return v;
  return std::nullopt;
}
/// "a | b | c".
template <class E>
std::string choice_list(const char* sep = " | ") {
  std::string s;
  for (E v : Choices<E>::values) s += (s.empty() ? "" : sep) + std::string(to_string(v));
  return s;
}

// ---------------------------------------------------------------------------------------
// Fields

/// A key that the loader and the emitters read and write with code of their own (a
/// nested mapping or a list); the table holds its name, meaning and bounds.
struct Code {};

/// Reads and writes one member of a record R of type T.
template <class R, class T>
struct Acc {
  T& (*ref)(R&);
  const T& (*get)(const R&);
};

template <class R>
using Access =
    std::variant<Code, Acc<R, double>, Acc<R, std::optional<double>>, Acc<R, int>,
                 Acc<R, std::uint64_t>, Acc<R, bool>, Acc<R, std::string>, Acc<R, Vec2>,
                 Acc<R, Pose>, Acc<R, FuzzySet>, Acc<R, ClockMode>, Acc<R, TargetBehavior>,
                 Acc<R, StrategyKind>, Acc<R, DelayModel>, Acc<R, SearchKind>, Acc<R, SafetyKind>>;

template <class R>
struct Field {
  std::string_view key;  ///< as written in the file
  Access<R> access;
  /// Numbers: each number (of a point: x and y; of a trapezoid: a to d). Integers: the
  /// integer. Code lists: the number of entries.
  Range range;
  Range angle;            ///< a pose's theta
  std::string_view unit;  ///< SI, "" for none
  std::string_view doc;   ///< one line
  bool required = false;
  bool hunter = false;         ///< an integer that must name one of the scenario's hunters
  std::size_t max_bytes = 0;   ///< strings: printable UTF-8 of at most this many bytes
  std::string note;            ///< bounds that depend on other keys, e.g. "< capture.radius"
  std::string_view shown;      ///< the default as the reference shows it (else the struct's)
  std::string_view type_text;  ///< Code fields: what the value is

  Field need() const {
    Field f = *this;
    f.required = true;
    return f;
  }
  Field names_hunter() const {
    Field f = *this;
    f.hunter = true;
    return f;
  }
  Field bytes(std::size_t n) const {
    Field f = *this;
    f.max_bytes = n;
    return f;
  }
  Field also(std::string text) const {
    Field f = *this;
    f.note = std::move(text);
    return f;
  }
  Field shows(std::string_view text) const {
    Field f = *this;
    f.shown = text;
    return f;
  }
  Field heading(Range r) const {
    Field f = *this;
    f.angle = r;
    return f;
  }
  bool is_code() const { return std::holds_alternative<Code>(access); }
};

namespace detail {
template <class M>
struct MemberOf;
template <class R, class T>
struct MemberOf<T R::*> {
  using record = R;
  using type = T;
};
template <auto M>
using record_of = typename MemberOf<decltype(M)>::record;

template <auto M>
auto& ref1(record_of<M>& r) {
  return r.*M;
}
template <auto M>
const auto& get1(const record_of<M>& r) {
  return r.*M;
}
template <auto M1, auto M2>
auto& ref2(record_of<M1>& r) {
  return (r.*M1).*M2;
}
template <auto M1, auto M2>
const auto& get2(const record_of<M1>& r) {
  return (r.*M1).*M2;
}
template <class R>
Field<R> make_field(std::string_view key, Access<R> access, Range range, std::string_view unit,
                    std::string_view doc) {
  Field<R> f;
  f.key = key;
  f.access = std::move(access);
  f.range = range;
  f.unit = unit;
  f.doc = doc;
  return f;
}
}  // namespace detail

/// A plain field for member M of its record.
template <auto M>
Field<detail::record_of<M>> key(std::string_view name, Range range, std::string_view unit,
                                std::string_view doc) {
  using R = detail::record_of<M>;
  using T = typename detail::MemberOf<decltype(M)>::type;
  return detail::make_field<R>(name, Acc<R, T>{&detail::ref1<M>, &detail::get1<M>}, range, unit,
                               doc);
}
/// A plain field for member M2 of member M1 of its record (e.g. an edge's params.delay_s).
template <auto M1, auto M2>
Field<detail::record_of<M1>> key(std::string_view name, Range range, std::string_view unit,
                                 std::string_view doc) {
  using R = detail::record_of<M1>;
  using T = typename detail::MemberOf<decltype(M2)>::type;
  return detail::make_field<R>(name, Acc<R, T>{&detail::ref2<M1, M2>, &detail::get2<M1, M2>}, range,
                               unit, doc);
}
/// A Code field of record R.
template <class R>
Field<R> code(std::string_view name, std::string_view type_text, std::string_view doc,
              Range range = {}) {
  Field<R> f = detail::make_field<R>(name, Code{}, range, {}, doc);
  f.type_text = type_text;
  return f;
}

// ---------------------------------------------------------------------------------------
// Sections

template <class R>
struct Section {
  std::string_view path;  ///< "" (top), "controller", "hunters[]", "events[].edge"
  std::string_view doc;
  std::vector<Field<R>> fields;

  /// The field `key`. @throws std::logic_error when the table has none (a code bug).
  const Field<R>& at(std::string_view key) const {
    for (const Field<R>& f : fields)
      if (f.key == key) return f;
    throw std::logic_error("scenario schema: no key '" + std::string(key) + "' in section '" +
                           std::string(path) + "'");
  }
  /// Every key, in order (what the loader accepts in this mapping).
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const Field<R>& f : fields) k.emplace_back(f.key);
    return k;
  }
};

const Section<Scenario>& top();
const Section<ArenaSpec>& arena();
const Section<HunterSpec>& hunter();
const Section<TargetSpec>& target();
const Section<ObstacleSpec>& obstacle();
const Section<TopologySpec>& topology();
/// `topology.edges[]`: an unset parameter is the topology's default.
const Section<EdgeSpec>& topology_edge();
const Section<CaptureSpec>& capture();
const Section<RandomizeSpec>& randomize();
const Section<NoiseSpec>& noise();
const Section<EventSpec>& event();
/// `events[].edge`: an unset parameter is left as it is.
const Section<EdgeSpec>& event_edge();
/// `events[].all_edges`.
const Section<EdgeParamsSpec>& event_all_edges();
const Section<VehicleSpec>& vehicle();
const Section<ControllerSpec>& controller();
const Section<DecisionSpec>& decision();
/// `decision.sets`: the three trapezoids.
const Section<DecisionSpec>& decision_sets();

/// Calls f(section) for every section, in the order of the reference page.
template <class F>
void for_each_section(F&& f) {
  f(top());
  f(arena());
  f(hunter());
  f(target());
  f(obstacle());
  f(topology());
  f(topology_edge());
  f(capture());
  f(randomize());
  f(noise());
  f(event());
  f(event_edge());
  f(event_all_edges());
  f(vehicle());
  f(controller());
  f(decision());
  f(decision_sets());
}

/// One row of the reference: a key with its full path and everything the page says.
struct KeyDoc {
  std::string path;  ///< e.g. "controller.kappa", "hunters[].pose"
  std::string type;  ///< "number", "integer", "[x, y]", "improved_apf | ...", ...
  std::string default_text;
  bool default_is_value = false;  ///< a value as the file writes it (not "required", ...)
  std::string range;              ///< the table's range and any dependent bound
  std::string unit;
  std::string doc;
};
struct SectionDoc {
  std::string path;
  std::string doc;
  std::vector<KeyDoc> keys;
};
/// The whole schema as text, for `corral scenario keys`.
std::vector<SectionDoc> reference();

/// What is wrong with one value of a numeric key (empty: nothing), as the reference
/// states it: "delay must be in [0, 10] s". For checks of values that arrive other than
/// in a file (`corral inject`).
template <class R>
std::string check_number(const Section<R>& sec, std::string_view key, double v) {
  const Field<R>& f = sec.at(key);
  if (f.range.contains(v)) return {};
  return std::string(key) + " must be " + (f.range.hi == kInf ? "" : "in ") + f.range.text() +
         (f.unit.empty() ? "" : " " + std::string(f.unit)) + ", got " + number_text(v);
}

}  // namespace corral::schema
