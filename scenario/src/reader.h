// SPDX-License-Identifier: Apache-2.0
/// @file reader.h
/// The strict reader of a yaml-cpp tree (internal to corral_scenario): paths, positions,
/// strict mappings and the typed values of the schema (scenario_schema.h), each error
/// naming the file position of the offending node or the `--set` argument that put it
/// there. loader.cpp reads the scenario's sections with it.
///
/// yaml-cpp's typed accessors are far too lenient for a contract that says "unknown keys,
/// duplicate keys, wrong types ... are errors" (`as<double>` takes "inf", `as<bool>` takes
/// "yes", `node["k"]` silently returns the first of two equal keys), so this reads only
/// the raw tree: node types, scalar text, tags and marks, and does all conversions itself.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"

namespace corral::scenario {

// ---------------------------------------------------------------------------------------
// Paths: where a node sits in the scenario, e.g. hunters[2].id

struct Seg {
  std::string key;  ///< mapping key (index < 0)
  long index = -1;  ///< sequence index (>= 0)
  bool operator==(const Seg& o) const { return index == o.index && key == o.key; }
};
using Path = std::vector<Seg>;

Path child(Path p, const std::string& key);
Path child(Path p, long index);
std::string dotted(const Path& p);
bool is_prefix(const Path& prefix, const Path& p);

/// "a.b.c" -> {"a", "b", "c"} (empty parts kept, for the caller to refuse).
std::vector<std::string> split_key(const std::string& key);

/// "1, 2, 3" (the first 10, then "... (N in all)").
std::string id_list(const std::vector<int>& ids);
std::string join(const std::vector<std::string>& items, const char* sep = ", ");

/// Numbers in YAML 1.2 core schema form only: no hex, octal, '_' separators, bare "inf".
enum class NumberForm { not_a_number, integer, decimal };
NumberForm parse_number(const std::string& s, double& out);

/// A plain (unquoted, untagged) scalar: only those can be numbers or booleans.
bool is_plain(const YAML::Node& n);
/// What a node is, for "must be X, got Y".
std::string describe(const YAML::Node& n);

/// A node of the tree with its path and the position to report for it.
struct Ref {
  YAML::Node node;
  Path path;
  YAML::Mark mark;      ///< the node's own position, or the best substitute
  YAML::Mark key_mark;  ///< the key's position when the node is a mapping value

  Ref(YAML::Node n, Path p, YAML::Mark m, YAML::Mark k)
      : node(std::move(n)), path(std::move(p)), mark(m), key_mark(k) {}
  Ref(const Ref&) = default;
  // YAML::Node's operator= writes into the referenced node (it would edit the tree), so
  // a Ref is never reassigned.
  Ref& operator=(const Ref&) = delete;
};

struct Entry {
  std::string key;
  Ref value;
};

/// An override as applied: its text and the shallowest path it replaced or created.
struct Applied {
  std::string text;
  Path root;
};

class Reader;

/// A mapping read strictly: keys are plain scalars, unique, and all among `known`.
class Map {
 public:
  Map(const Reader& reader, const Ref& ref, const std::vector<std::string>& known);
  template <class R>
  Map(const Reader& reader, const Ref& ref, const schema::Section<R>& sec)
      : Map(reader, ref, sec.keys()) {}

  std::optional<Ref> get(const std::string& key) const {
    for (const Entry& e : entries_)
      if (e.key == key) return e.value;
    return std::nullopt;
  }
  bool has(const std::string& key) const { return get(key).has_value(); }
  /// @throws ScenarioError at the mapping itself when the key is missing.
  Ref require(const std::string& key, const std::string& why = "") const;
  const Ref& self() const { return ref_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  const Reader& reader_;
  Ref ref_;
  std::vector<Entry> entries_;
};

/// Reporting and typed values.
class Reader {
 public:
  Reader(std::string origin, const std::string& text, std::vector<std::string>* warnings)
      : origin_(std::move(origin)), text_(text), warnings_(warnings) {}

  /// Applies one `--set` override to the tree (before anything is read).
  void apply(YAML::Node& root, const Override& o);

  // --- reporting
  [[noreturn]] void fail(const Path& path, const YAML::Mark& mark, const std::string& msg) const;
  [[noreturn]] void fail(const Ref& r, const std::string& msg) const { fail(r.path, r.mark, msg); }
  /// An error about a field's value: "path: msg".
  [[noreturn]] void bad(const Ref& r, const std::string& msg) const {
    fail(r, dotted(r.path) + ": " + msg);
  }
  /// A warning about a field's value, "FILE:LINE:COLUMN: warning: path: msg" (or the
  /// `--set` argument), kept for the caller; `corral check --strict` makes it an error.
  void warn(const Ref& r, const std::string& msg) const;
  /// Where a node came from, for "(first at ...)": "line 9" or "--set KEY=VALUE".
  std::string where(const Ref& r) const;
  std::string at(const YAML::Mark& m) const;
  const std::string& origin() const { return origin_; }
  const std::string& text() const { return text_; }

  /// The Ref of a mapping value or sequence element.
  Ref make(const YAML::Node& node, Path path, const YAML::Mark& parent,
           const YAML::Mark* key) const;

  // --- typed values
  std::vector<Ref> sequence(const Ref& r, const std::string& of) const;
  double number(const Ref& r, const schema::Range& range, bool allow_inf = false) const;
  /// An integer in [lo, hi] written as digits (with sign); "2.0" or "1e3" are not.
  std::int64_t integer(const Ref& r, std::int64_t lo, std::int64_t hi) const;
  std::uint64_t seed(const Ref& r) const;
  bool boolean(const Ref& r) const;
  /// A scalar, plain or quoted. max_bytes > 0: also printable UTF-8, 1 to max_bytes bytes.
  std::string string(const Ref& r, std::size_t max_bytes = 0) const;
  /// A word among the values of enum E (plain or quoted, as JSON writes it).
  template <class E>
  E choice(const Ref& r) const {
    if (r.node.IsScalar() && untagged(r.node)) {
      if (auto v = schema::parse_choice<E>(r.node.Scalar())) return *v;
    }
    bad(r, "must be one of " + schema::choice_list<E>(", ") + ", got " + describe(r.node));
  }
  /// A sequence of exactly n numbers in `range`; `shape` names them, e.g. "[x, y, theta]".
  std::vector<double> numbers(const Ref& r, std::size_t n, const std::string& shape,
                              const schema::Range& range) const;
  Vec2 vec2(const Ref& r, const schema::Range& range) const;
  /// [x, y, theta]: x and y in `range`, theta in `angle`, wrapped into (-pi, pi].
  Pose pose(const Ref& r, const schema::Range& range, const schema::Range& angle) const;
  /// [a, b, c, d], a <= b <= c <= d, each in `range`; c and d may also be .inf (or the
  /// string "inf", as JSON writes it).
  FuzzySet trapezoid(const Ref& r, const schema::Range& range) const;
  /// A hunter id that must name one of the scenario's hunters (set_hunters first).
  int hunter_ref(const Ref& r) const;
  /// A list's length within `count` (checked before its entries are read).
  void check_count(const Ref& r, const schema::Range& count, const std::string& what) const;

  /// The hunter ids, once read (for hunter_ref).
  void set_hunters(const std::vector<int>& ids);

  /// Reads every plain field of `sec` present in `m` into `rec` (Code fields are the
  /// caller's); a required one that is missing is an error at the mapping.
  template <class R>
  void read_fields(const Map& m, const schema::Section<R>& sec, R& rec) const {
    for (const schema::Field<R>& f : sec.fields) {
      if (f.is_code()) continue;
      const std::string key(f.key);
      const std::optional<Ref> x = f.required ? std::optional<Ref>(m.require(key)) : m.get(key);
      if (!x) continue;
      std::visit(
          [&](const auto& acc) {
            if constexpr (!std::is_same_v<std::decay_t<decltype(acc)>, schema::Code>)
              value(*x, f, acc.ref(rec));
          },
          f.access);
    }
  }

 private:
  bool untagged(const YAML::Node& n) const;

  template <class F>
  void value(const Ref& r, const F& f, double& v) const {
    v = number(r, f.range);
  }
  template <class F>
  void value(const Ref& r, const F& f, std::optional<double>& v) const {
    v = number(r, f.range);
  }
  template <class F>
  void value(const Ref& r, const F& f, int& v) const {
    v = f.hunter ? hunter_ref(r)
                 : static_cast<int>(integer(r, static_cast<std::int64_t>(f.range.lo),
                                            static_cast<std::int64_t>(f.range.hi)));
  }
  template <class F>
  void value(const Ref& r, const F&, std::uint64_t& v) const {
    v = seed(r);
  }
  template <class F>
  void value(const Ref& r, const F&, bool& v) const {
    v = boolean(r);
  }
  template <class F>
  void value(const Ref& r, const F& f, std::string& v) const {
    v = string(r, f.max_bytes);
  }
  template <class F>
  void value(const Ref& r, const F& f, Vec2& v) const {
    v = vec2(r, f.range);
  }
  template <class F>
  void value(const Ref& r, const F& f, Pose& v) const {
    v = pose(r, f.range, f.angle);
  }
  template <class F>
  void value(const Ref& r, const F& f, FuzzySet& v) const {
    v = trapezoid(r, f.range);
  }
  template <class F, class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void value(const Ref& r, const F&, E& v) const {
    v = choice<E>(r);
  }

  /// Whether `~` or null / Null / NULL is written at m (rather than nothing at all).
  bool written_null(const YAML::Mark& m) const;

  std::string origin_;
  const std::string& text_;
  std::vector<std::string>* warnings_;
  std::vector<Applied> applied_;
  std::vector<int> ids_;         ///< hunter ids, in file order
  std::vector<int> sorted_ids_;  ///< the same, sorted (hunter_ref: a binary search)
};

}  // namespace corral::scenario
