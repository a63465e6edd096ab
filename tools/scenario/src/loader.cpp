// SPDX-License-Identifier: Apache-2.0
/// @file loader.cpp
/// The strict scenario loader: a yaml-cpp tree checked against every rule of
/// shared/docs/scenario-format.md and turned into a `Scenario`.
///
/// yaml-cpp's typed accessors are far too lenient for a contract that says "unknown keys,
/// duplicate keys, wrong types ... are errors" (`as<double>` takes "inf", `as<bool>` takes
/// "yes", `node["k"]` silently returns the first of two equal keys), so this file reads
/// only the raw tree: node types, scalar text, tags and marks, and does all conversions
/// itself. Every error names the full dotted path of the field and the file position
/// of the offending node, or the `--set` argument that put it there.
#include "corral/scenario/loader.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "corral/decision/fuzzy.h"

namespace corral::scenario {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Paths: where a node sits in the scenario, e.g. hunters[2].id

struct Seg {
  std::string key;  ///< mapping key (index < 0)
  long index = -1;  ///< sequence index (>= 0)
  bool operator==(const Seg& o) const { return index == o.index && key == o.key; }
};
using Path = std::vector<Seg>;

Path child(Path p, const std::string& key) {
  p.push_back({key, -1});
  return p;
}

Path child(Path p, long index) {
  p.push_back({"", index});
  return p;
}

std::string dotted(const Path& p) {
  std::string s;
  for (const Seg& g : p) {
    if (g.index >= 0) {
      s += "[" + std::to_string(g.index) + "]";
    } else {
      if (!s.empty()) s += '.';
      s += g.key;
    }
  }
  return s;
}

bool is_prefix(const Path& prefix, const Path& p) {
  return prefix.size() <= p.size() && std::equal(prefix.begin(), prefix.end(), p.begin());
}

// ---------------------------------------------------------------------------------------
// Text helpers

/// Shortest text that reads back to v (for bounds and values in messages).
std::string show(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

/// A message must stay one line: control characters are shown escaped.
std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += '?';
    } else {
      out += c;
    }
  }
  return out;
}

/// A scalar as quoted in a message; long ones are cut.
std::string quote(const std::string& s) {
  constexpr std::size_t kMaxShown = 40;
  if (s.size() <= kMaxShown) return "'" + s + "'";
  return "'" + s.substr(0, kMaxShown) + "...'";
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) s += sep;
    s += items[i];
  }
  return s;
}

std::string id_list(const std::vector<int>& ids) {
  std::vector<std::string> parts;
  for (int id : ids) parts.push_back(std::to_string(id));
  return join(parts);
}

/// A plain (unquoted, untagged) scalar: only those can be numbers or booleans.
bool is_plain(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() == "?";
}

/// What a node is, for "must be X, got Y".
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsSequence()) return n.size() == 0 ? "an empty sequence" : "a sequence";
  if (n.IsMap()) return "a mapping";
  if (is_plain(n)) return quote(n.Scalar());
  return quote(n.Scalar()) + " (a quoted string)";
}

// ---------------------------------------------------------------------------------------
// Numbers in YAML 1.2 core schema form only: no hex, octal, '_' separators, bare "inf".

enum class NumberForm { not_a_number, integer, decimal };

/// Parses a float or int as the core schema writes it; NumberForm::integer for digits
/// only (with sign). Out-of-range magnitudes come back as +-inf or 0.
NumberForm parse_number(const std::string& s, double& out) {
  std::size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) {
    negative = s[i] == '-';
    ++i;
  }
  const std::string rest = s.substr(i);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
    out = negative ? -kInf : kInf;
    return NumberForm::decimal;
  }
  if (i == 0 && (rest == ".nan" || rest == ".NaN" || rest == ".NAN")) {
    out = std::numeric_limits<double>::quiet_NaN();
    return NumberForm::decimal;
  }
  // [0-9]* ( '.' [0-9]* )? ( [eE] [-+]? [0-9]+ )?, at least one mantissa digit.
  std::size_t j = 0, mantissa_digits = 0;
  bool integer = true;
  while (j < rest.size() && std::isdigit(static_cast<unsigned char>(rest[j])))
    ++j, ++mantissa_digits;
  if (j < rest.size() && rest[j] == '.') {
    integer = false;
    ++j;
    while (j < rest.size() && std::isdigit(static_cast<unsigned char>(rest[j])))
      ++j, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return NumberForm::not_a_number;
  if (j < rest.size() && (rest[j] == 'e' || rest[j] == 'E')) {
    integer = false;
    ++j;
    if (j < rest.size() && (rest[j] == '+' || rest[j] == '-')) ++j;
    const std::size_t exp_start = j;
    while (j < rest.size() && std::isdigit(static_cast<unsigned char>(rest[j]))) ++j;
    if (j == exp_start) return NumberForm::not_a_number;
  }
  if (j != rest.size()) return NumberForm::not_a_number;
  // from_chars: locale independent and exact (correctly rounded).
  double v = 0.0;
  const auto r = std::from_chars(rest.data(), rest.data() + rest.size(), v);
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow or underflow; strtod tells which (HUGE_VAL or a tiny value).
    v = std::strtod(rest.c_str(), nullptr);
  } else if (r.ec != std::errc() || r.ptr != rest.data() + rest.size()) {
    return NumberForm::not_a_number;
  }
  out = negative ? -v : v;
  return integer ? NumberForm::integer : NumberForm::decimal;
}

/// Parses [-+]?[0-9]+ into sign and magnitude; false on any other form or if the
/// magnitude does not fit 64 bits.
bool parse_integer(const std::string& s, bool& negative, std::uint64_t& magnitude) {
  std::size_t i = 0;
  negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  if (i == s.size()) return false;
  magnitude = 0;
  for (; i < s.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    const std::uint64_t d = static_cast<std::uint64_t>(s[i] - '0');
    if (magnitude > (std::numeric_limits<std::uint64_t>::max() - d) / 10) return false;
    magnitude = magnitude * 10 + d;
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Ranges as the contract writes them: "(0, 100]", "[0, 1)", ">= 0"

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const {
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + show(lo);
    return std::string(lo_open ? "(" : "[") + show(lo) + ", " + show(hi) + (hi_open ? ")" : "]");
  }
};

Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
Range open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}
Range closed_open(double lo, double hi) {
  return {lo, hi, false, true};
}
Range open_open(double lo, double hi) {
  return {lo, hi, true, true};
}
Range at_least(double lo) {
  return {lo, kInf, false, false};
}

// ---------------------------------------------------------------------------------------
// Documents

/// What a document starts with: its first node's position, and whether it is nothing
/// but a null (for the stuck-parser check in scan_documents).
class Outline : public YAML::EventHandler {
 public:
  YAML::Mark first;
  int nodes = 0;
  bool lone_null() const { return nodes == 1 && null_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m, true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m, false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(m, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(m, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(m, false);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& m, bool null) {
    if (nodes++ == 0) {
      first = m;
      null_ = null;
    }
  }
  bool null_ = false;
};

std::string position(const std::string& origin, const YAML::Mark& m) {
  return origin + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

/// How many YAML documents a text holds (0, 1 or 2 meaning "more than one"), or where the
/// parser got stuck.
struct DocumentScan {
  std::size_t documents = 0;
  YAML::Mark second;                ///< where the second document starts
  std::optional<YAML::Mark> stuck;  ///< where the parser stopped making progress
  std::string stuck_on;             ///< the character there, quoted
};

/// Counts the documents without YAML::LoadAll: in yaml-cpp 0.7, a document that starts
/// with a token the parser cannot use (a stray ',' for one) makes HandleNextDocument
/// return an empty document at the same place forever, so LoadAll never ends and eats all
/// memory (jbeder/yaml-cpp#1040, fixed upstream in 2024 by #1319, after 0.8.0). Here at
/// most three documents are read, and two lone nulls at one position are that stuck
/// state. @throws YAML::ParserException as the parser does.
DocumentScan scan_documents(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentScan scan;
  std::optional<Outline> previous;
  constexpr std::size_t kEnough = 3;  // one, a second one, and the stuck check
  for (std::size_t n = 0; n < kEnough; ++n) {
    Outline doc;
    if (!parser.HandleNextDocument(doc)) break;
    if (previous && previous->lone_null() && doc.lone_null() &&
        previous->first.pos == doc.first.pos) {
      const auto pos = static_cast<std::size_t>(std::max(doc.first.pos, 0));
      scan.stuck = doc.first;
      scan.stuck_on = pos < text.size() ? quote(std::string(1, text[pos])) : "end of input";
      return scan;
    }
    if (++scan.documents == 2) scan.second = doc.first;
    previous = doc;
  }
  scan.documents = std::min<std::size_t>(scan.documents, 2);
  return scan;
}

// ---------------------------------------------------------------------------------------
// The loader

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

class Loader;

/// A mapping read strictly: keys are scalars, unique, and all among `known`.
class Map {
 public:
  Map(const Loader& loader, const Ref& ref, const std::vector<std::string>& known);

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
  const Loader& loader_;
  Ref ref_;
  std::vector<Entry> entries_;
};

class Loader {
 public:
  Loader(std::string origin, const std::string& text, std::string base_dir)
      : origin_(std::move(origin)), text_(text), base_dir_(std::move(base_dir)) {}

  void apply(YAML::Node& root, const Override& o);
  Scenario load(const YAML::Node& root);

  // --- reporting
  [[noreturn]] void fail(const Path& path, const YAML::Mark& mark, const std::string& msg) const {
    // The last override that covers the path put the node there (a later one wins).
    for (auto it = applied_.rbegin(); it != applied_.rend(); ++it) {
      if (is_prefix(it->root, path))
        throw ScenarioError(one_line("--set " + it->text + ": " + msg));
    }
    throw ScenarioError(one_line(at(mark) + msg));
  }
  [[noreturn]] void fail(const Ref& r, const std::string& msg) const { fail(r.path, r.mark, msg); }
  /// An error about a field's value: "path: msg".
  [[noreturn]] void bad(const Ref& r, const std::string& msg) const {
    fail(r, dotted(r.path) + ": " + msg);
  }

  /// Where a node came from, for "(first at ...)": "line 9" or "--set KEY=VALUE".
  std::string where(const Ref& r) const {
    for (auto it = applied_.rbegin(); it != applied_.rend(); ++it)
      if (is_prefix(it->root, r.path)) return "--set " + it->text;
    return r.mark.is_null() ? "an earlier entry" : "line " + std::to_string(r.mark.line + 1);
  }

  std::string at(const YAML::Mark& m) const {
    const int line = m.is_null() ? 1 : m.line + 1;
    const int column = m.is_null() ? 1 : m.column + 1;
    return origin_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  }

  /// The Ref of a mapping value or sequence element.
  Ref make(const YAML::Node& node, Path path, const YAML::Mark& parent,
           const YAML::Mark* key) const {
    Ref r(node, std::move(path), node.Mark(), key ? *key : YAML::Mark::null_mark());
    // yaml-cpp marks an empty value (`kappa:` with nothing after it) at the next token,
    // often on the next line: point at the key instead unless `~`/`null` is written.
    if (node.IsNull() && key && !key->is_null() && !written_null(r.mark)) r.mark = *key;
    if (r.mark.is_null()) r.mark = key && !key->is_null() ? *key : parent;
    return r;
  }

  // --- typed values
  std::vector<Ref> sequence(const Ref& r, const std::string& of) const {
    if (!r.node.IsSequence()) bad(r, "must be a sequence of " + of + ", got " + describe(r.node));
    std::vector<Ref> out;
    for (std::size_t i = 0; i < r.node.size(); ++i)
      out.push_back(make(r.node[i], child(r.path, static_cast<long>(i)), r.mark, nullptr));
    return out;
  }

  double number(const Ref& r, const Range& range, bool allow_inf = false) const {
    double v = 0.0;
    // JSON has no infinity: run.json writes one as the string "inf" (emit.cpp jnum).
    if (allow_inf && r.node.IsScalar() && r.node.Tag() == "!" && r.node.Scalar() == "inf")
      return kInf;
    if (!is_plain(r.node) || parse_number(r.node.Scalar(), v) == NumberForm::not_a_number)
      bad(r, "must be a number, got " + describe(r.node));
    if (std::isnan(v) || (std::isinf(v) && !allow_inf))
      bad(r, "must be finite, got " + r.node.Scalar());
    if (!range.contains(v)) bad(r, "must be " + in(range) + ", got " + r.node.Scalar());
    return v;
  }

  /// An integer in [lo, hi] written as digits (with sign); "2.0" or "1e3" are not.
  std::int64_t integer(const Ref& r, std::int64_t lo, std::int64_t hi) const {
    const std::string range = hi == std::numeric_limits<int>::max() && lo > 0
                                  ? ">= " + std::to_string(lo)
                                  : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    bool negative = false;
    std::uint64_t magnitude = 0;
    if (!is_plain(r.node) || !parse_integer(r.node.Scalar(), negative, magnitude)) {
      double v = 0.0;
      const NumberForm form =
          is_plain(r.node) ? parse_number(r.node.Scalar(), v) : NumberForm::not_a_number;
      if (form == NumberForm::integer) bad(r, "must be " + range + ", got " + r.node.Scalar());
      if (form == NumberForm::decimal) bad(r, "must be an integer, got " + r.node.Scalar());
      bad(r, "must be an integer, got " + describe(r.node));
    }
    constexpr std::uint64_t kMin64Magnitude = std::uint64_t{1} << 63;  // |INT64_MIN|
    const bool fits = negative ? magnitude <= kMin64Magnitude : magnitude < kMin64Magnitude;
    std::int64_t v = 0;
    if (fits) {
      v = !negative                      ? static_cast<std::int64_t>(magnitude)
          : magnitude == kMin64Magnitude ? std::numeric_limits<std::int64_t>::min()
                                         : -static_cast<std::int64_t>(magnitude);
    }
    if (!fits || v < lo || v > hi) bad(r, "must be " + range + ", got " + r.node.Scalar());
    return v;
  }

  std::uint64_t seed(const Ref& r) const {
    bool negative = false;
    std::uint64_t magnitude = 0;
    if (is_plain(r.node) && parse_integer(r.node.Scalar(), negative, magnitude)) {
      if (negative && magnitude > 0) bad(r, "must be an integer >= 0, got " + r.node.Scalar());
      return magnitude;
    }
    double v = 0.0;
    if (is_plain(r.node) && parse_number(r.node.Scalar(), v) == NumberForm::integer)
      bad(r, "must be an integer in [0, 18446744073709551615], got " + r.node.Scalar());
    bad(r, "must be an integer >= 0, got " + describe(r.node));
  }

  bool boolean(const Ref& r) const {
    // Only the two YAML 1.2 spellings the contract writes; not yes/no/on/off.
    if (is_plain(r.node) && r.node.Scalar() == "true") return true;
    if (is_plain(r.node) && r.node.Scalar() == "false") return false;
    bad(r, "must be true or false, got " + describe(r.node));
  }

  std::string string(const Ref& r) const {
    if (!r.node.IsScalar()) bad(r, "must be a string, got " + describe(r.node));
    return r.node.Scalar();
  }

  /// A plain word among `names`, mapped by `from`.
  template <typename E, typename F>
  E choice(const Ref& r, const std::vector<std::string>& names, F from) const {
    if (r.node.IsScalar()) {
      if (auto v = from(r.node.Scalar())) return *v;
    }
    bad(r, "must be one of " + join(names) + ", got " + describe(r.node));
  }

  /// A sequence of exactly n finite numbers; `shape` names them, e.g. "[x, y, theta]".
  std::vector<double> numbers(const Ref& r, std::size_t n, const std::string& shape) const {
    const std::string want = "a sequence of " + std::to_string(n) + " numbers " + shape;
    if (!r.node.IsSequence()) bad(r, "must be " + want + ", got " + describe(r.node));
    if (r.node.size() != n)
      bad(r, "must be " + want + ", got " + std::to_string(r.node.size()) + " entries");
    std::vector<double> out;
    for (const Ref& e : sequence(r, "numbers")) out.push_back(number(e, Range{}));
    return out;
  }

  Vec2 vec2(const Ref& r) const {
    const auto v = numbers(r, 2, "[x, y]");
    return Vec2(v[0], v[1]);
  }

  /// A hunter id that must name one of the scenario's hunters.
  int hunter_ref(const Ref& r) const {
    const std::int64_t id = integer(r, std::numeric_limits<std::int64_t>::min(),
                                    std::numeric_limits<std::int64_t>::max());
    if (std::find(ids_.begin(), ids_.end(), id) == ids_.end())
      bad(r, "unknown hunter " + std::to_string(id) + " (hunters: " + id_list(ids_) + ")");
    return static_cast<int>(id);
  }

 private:
  static std::string in(const Range& r) { return r.hi == kInf ? r.text() : "in " + r.text(); }

  /// Whether `~` or null / Null / NULL is written at m (rather than nothing at all).
  bool written_null(const YAML::Mark& m) const {
    if (m.is_null() || m.pos < 0 || static_cast<std::size_t>(m.pos) >= text_.size()) return false;
    const auto pos = static_cast<std::size_t>(m.pos);
    for (const char* word : {"~", "null", "Null", "NULL"}) {
      const std::size_t n = std::char_traits<char>::length(word);
      if (text_.compare(pos, n, word) != 0) continue;
      const std::size_t end = pos + n;
      if (end == text_.size() || !(std::isalnum(static_cast<unsigned char>(text_[end])) ||
                                   text_[end] == '_' || text_[end] == '-'))
        return true;
    }
    return false;
  }

  // --- sections
  void load_hunters(const Ref& r, Scenario& s);
  void load_target(const Ref& r, Scenario& s);
  void load_obstacles(const Ref& r, Scenario& s);
  void load_topology(const Ref& r, Scenario& s);
  void load_events(const Ref& r, Scenario& s);
  void load_decision(const Ref& r, Scenario& s);
  EdgeParamsSpec edge_params(const Map& m) const;
  std::pair<int, int> edge_ends(const Map& m) const;
  void load_rules(const Map* decision, Scenario& s) const;
  [[noreturn]] void rule_error_inline(const Ref& r, const decision::RuleError& e) const;

  std::string origin_;
  const std::string& text_;
  std::string base_dir_;
  std::vector<Applied> applied_;
  std::vector<int> ids_;  ///< hunter ids, once read
};

// ---------------------------------------------------------------------------------------
// Map

Map::Map(const Loader& loader, const Ref& ref, const std::vector<std::string>& known)
    : loader_(loader), ref_(ref) {
  const std::string where = dotted(ref.path);
  if (!ref.node.IsMap()) {
    if (where.empty())
      loader.fail(ref, "a scenario must be a mapping of keys, got " + describe(ref.node));
    loader.bad(ref, "must be a mapping, got " + describe(ref.node));
  }
  const std::string in_where = where.empty() ? "" : " in " + where;
  for (auto it = ref.node.begin(); it != ref.node.end(); ++it) {
    const YAML::Node k = it->first;  // a copy: `it->` yields a temporary
    const YAML::Node v = it->second;
    const YAML::Mark key_mark = k.Mark().is_null() ? ref.mark : k.Mark();
    if (!k.IsScalar()) {
      loader.fail(ref.path, key_mark, "keys must be plain words, got " + describe(k) + in_where);
    }
    const std::string key = k.Scalar();
    Ref value = loader.make(v, child(ref.path, key), ref.mark, &key_mark);
    for (const Entry& e : entries_) {
      if (e.key == key) {
        loader.fail(
            value.path, key_mark,
            "duplicate key " + quote(key) + in_where + " (first at " + loader.where(e.value) + ")");
      }
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      loader.fail(value.path, key_mark,
                  "unknown key " + quote(key) + in_where + " (known: " + join(known) + ")");
    }
    entries_.push_back({key, std::move(value)});
  }
}

Ref Map::require(const std::string& key, const std::string& why) const {
  if (auto r = get(key)) return *r;
  const std::string where = dotted(ref_.path);
  loader_.fail(ref_, (where.empty() ? "" : where + ": ") + "missing required key " + quote(key) +
                         (why.empty() ? "" : " (" + why + ")"));
}

// ---------------------------------------------------------------------------------------
// Overrides

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}

void Loader::apply(YAML::Node& root, const Override& o) {
  const std::string text = o.key + "=" + o.value;
  auto bad_override = [&](const std::string& m) {
    throw ScenarioError(one_line("--set " + text + ": " + m));
  };
  YAML::Node value;
  try {
    const DocumentScan scan = scan_documents(o.value);
    if (scan.stuck) bad_override("cannot read the value as YAML: unexpected " + scan.stuck_on);
    if (scan.documents > 1) bad_override("cannot read the value as YAML: more than one document");
    value = YAML::Load(o.value);  // no document at all (an empty VALUE) gives null
  } catch (const YAML::Exception& e) {
    bad_override("cannot read the value as YAML: " + e.msg);
  }
  if (!root.IsMap()) bad_override("the scenario is not a mapping of keys");

  const std::vector<std::string> parts = split_key(o.key);
  Path path;
  std::optional<Path> created;  // where the first missing key was added
  YAML::Node cur = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (part.empty()) bad_override("empty component in the key path");
    if (cur.IsNull() && !path.empty()) {
      // `section:` written with no value: the override makes it a mapping (and the
      // loader then reports the null if the override does not fill it in).
      if (all_digits(part)) bad_override(dotted(path) + " is null, it has no entry " + part);
      cur = YAML::Node(YAML::NodeType::Map);
      if (!created) created = path;
    }
    YAML::Node next;
    if (cur.IsSequence()) {
      if (!all_digits(part) || part.size() > 9 || std::stoul(part) >= cur.size()) {
        bad_override(dotted(path) + " is a sequence of " + std::to_string(cur.size()) +
                     " entries: " + quote(part) + " is not an index in [0, " +
                     std::to_string(cur.size()) + ")");
      }
      const auto index = static_cast<long>(std::stoul(part));
      path = child(path, index);
      next.reset(cur[static_cast<std::size_t>(index)]);
    } else if (cur.IsMap()) {
      path = child(path, part);
      bool found = false;
      for (auto it = cur.begin(); it != cur.end(); ++it) {
        if (it->first.IsScalar() && it->first.Scalar() == part) {
          next.reset(it->second);
          found = true;
          break;
        }
      }
      if (!found) {
        // A key the file omits: added here. Whether it is one the contract knows is
        // checked by the loader, which reports "unknown key" against this override.
        cur[part] = last ? value : YAML::Node(YAML::NodeType::Map);
        if (!created) created = path;
        if (last) break;
        next.reset(cur[part]);
      }
    } else {
      bad_override((path.empty() ? std::string("the scenario") : dotted(path)) +
                   " is a single value " + describe(cur) + ", it has no " + quote(part));
    }
    // yaml-cpp: `a = b` replaces the content of the node `a` refers to (in the tree),
    // `a.reset(b)` makes `a` refer to another node.
    if (last) {
      next = value;
    } else {
      cur.reset(next);
    }
  }
  applied_.push_back({text, created ? *created : path});
}

// ---------------------------------------------------------------------------------------
// Sections

const std::vector<std::string> kTopKeys = {
    "name",      "seed",   "duration",  "dt",       "clock",      "arena",
    "hunters",   "target", "obstacles", "topology", "strategy",   "capture",
    "randomize", "noise",  "events",    "vehicle",  "controller", "decision"};

Scenario Loader::load(const YAML::Node& root) {
  Scenario s;
  const Ref top = make(root, {}, YAML::Mark(), nullptr);
  const Map m(*this, top, kTopKeys);
  for (const char* key : {"name", "seed", "duration", "dt", "hunters", "target"}) m.require(key);

  s.name = string(m.require("name"));
  if (s.name.empty()) bad(m.require("name"), "must not be empty");
  s.seed = seed(m.require("seed"));
  s.duration_s = number(m.require("duration"), open_closed(0.0, 3600.0));
  s.dt_s = number(m.require("dt"), closed(0.001, 0.5));
  if (auto r = m.get("clock"))
    s.clock = choice<ClockMode>(*r, {"realtime", "lockstep"}, clock_from_string);

  // The vehicle first: the target's speed is checked against its max_wheel_speed,
  // wherever in the file the section is.
  if (auto r = m.get("vehicle")) {
    const Map v(*this, *r,
                {"wheel_base", "radius", "max_wheel_speed", "max_turn_rate", "sensing_range",
                 "line_of_sight"});
    VehicleSpec& o = s.vehicle;
    if (auto x = v.get("wheel_base")) o.wheel_base_m = number(*x, open_closed(0, 5));
    if (auto x = v.get("radius")) o.radius_m = number(*x, open_closed(0, 5));
    if (auto x = v.get("max_wheel_speed")) o.max_wheel_speed_mps = number(*x, open_closed(0, 20));
    if (auto x = v.get("max_turn_rate")) o.max_turn_rate_radps = number(*x, open_closed(0, 50));
    if (auto x = v.get("sensing_range")) o.sensing_range_m = number(*x, open_closed(0, 1000));
    if (auto x = v.get("line_of_sight")) o.line_of_sight = boolean(*x);
  }

  load_hunters(m.require("hunters"), s);
  load_target(m.require("target"), s);
  if (auto r = m.get("arena")) {
    const Map a(*this, *r, {"min", "max"});
    s.arena.min = vec2(a.require("min"));
    const Ref max = a.require("max");
    s.arena.max = vec2(max);
    if (!(s.arena.min.x() < s.arena.max.x() && s.arena.min.y() < s.arena.max.y())) {
      bad(max, "must exceed arena.min in x and in y, got min [" + show(s.arena.min.x()) + ", " +
                   show(s.arena.min.y()) + "], max [" + show(s.arena.max.x()) + ", " +
                   show(s.arena.max.y()) + "]");
    }
    s.arena.given = true;
  }
  if (auto r = m.get("obstacles")) load_obstacles(*r, s);
  if (auto r = m.get("topology")) load_topology(*r, s);
  if (auto r = m.get("strategy")) {
    s.strategy = choice<StrategyKind>(
        *r, {"improved_apf", "classic_apf", "parallel_guidance", "contract_net"},
        strategy_from_string);
  }
  if (auto r = m.get("capture")) {
    const Map c(*this, *r, {"radius", "tolerance", "hold"});
    CaptureSpec& o = s.capture;
    if (auto x = c.get("radius")) o.radius_m = number(*x, open_closed(0, 50));
    if (auto x = c.get("tolerance")) o.tolerance_m = number(*x, Range{});
    if (auto x = c.get("hold")) o.hold_s = number(*x, closed(0, 60));
    // (0, radius): checked against the radius as resolved, given or default.
    if (!open_open(0, o.radius_m).contains(o.tolerance_m)) {
      if (auto x = c.get("tolerance")) {
        bad(*x, "must be in (0, radius) = (0, " + show(o.radius_m) + "), got " + x->node.Scalar());
      }
      bad(*c.get("radius"), "must exceed tolerance (" + show(o.tolerance_m) +
                                ", the default), got " + c.get("radius")->node.Scalar());
    }
  }
  if (auto r = m.get("randomize")) {
    const Map z(*this, *r, {"position_jitter", "heading", "target_heading"});
    RandomizeSpec& o = s.randomize;
    if (auto x = z.get("position_jitter")) o.position_jitter_m = number(*x, closed(0, 20));
    if (auto x = z.get("heading")) o.heading = boolean(*x);
    if (auto x = z.get("target_heading")) o.target_heading = boolean(*x);
  }
  if (auto r = m.get("noise")) {
    // The contract gives no upper bounds: standard deviations, >= 0 and finite.
    const Map n(*this, *r, {"position", "heading", "sighting", "wheel"});
    NoiseSpec& o = s.noise;
    if (auto x = n.get("position")) o.position_m = number(*x, at_least(0));
    if (auto x = n.get("heading")) o.heading_rad = number(*x, at_least(0));
    if (auto x = n.get("sighting")) o.sighting_m = number(*x, at_least(0));
    if (auto x = n.get("wheel")) o.wheel_mps = number(*x, at_least(0));
  }
  if (auto r = m.get("events")) load_events(*r, s);
  if (auto r = m.get("controller")) {
    const Map c(*this, *r,
                {"w_p", "w_c", "kappa", "phi", "d_goal", "mu", "c", "delta", "k_v", "k_eta",
                 "vortex", "k_vehicle", "gap_safe", "lookahead", "delay_model", "predict_target"});
    ControllerSpec& o = s.controller;
    if (auto x = c.get("w_p")) o.w_p = number(*x, open_closed(0, 100));
    if (auto x = c.get("w_c")) o.w_c = number(*x, open_closed(0, 100));
    if (auto x = c.get("kappa")) o.kappa = number(*x, open_closed(0, 100));
    if (auto x = c.get("phi")) o.phi = number(*x, open_closed(0, 100));
    if (auto x = c.get("d_goal")) o.d_goal_m = number(*x, open_closed(0, 1000));
    if (auto x = c.get("mu")) o.mu = number(*x, open_closed(0, 1000));
    if (auto x = c.get("c")) o.c_m = number(*x, open_closed(0, 100));
    if (auto x = c.get("delta")) o.delta_m = number(*x, closed(0, 10));
    if (auto x = c.get("k_v")) o.k_v_s = number(*x, closed(0, 100));
    if (auto x = c.get("k_eta")) o.k_eta_m = number(*x, closed(0, 100));
    if (auto x = c.get("vortex")) o.vortex = boolean(*x);
    if (auto x = c.get("k_vehicle")) o.k_vehicle = number(*x, closed(0, 1000));
    if (auto x = c.get("gap_safe")) o.gap_safe_m = number(*x, open_closed(0, 10));
    if (auto x = c.get("lookahead")) o.lookahead_m = number(*x, open_closed(0, 1));
    if (auto x = c.get("delay_model"))
      o.delay_model = choice<DelayModel>(*x, {"neighbour", "full"}, delay_model_from_string);
    if (auto x = c.get("predict_target")) o.predict_target = boolean(*x);
  }
  if (auto r = m.get("decision")) {
    load_decision(*r, s);
  } else {
    load_rules(nullptr, s);
  }
  derive_arena(s);
  return s;
}

void Loader::load_hunters(const Ref& r, Scenario& s) {
  std::vector<Ref> id_refs;
  for (const Ref& e : sequence(r, "hunters")) {
    const Map h(*this, e, {"id", "pose"});
    HunterSpec spec;
    const Ref id = h.require("id");
    spec.id = static_cast<int>(integer(id, 1, std::numeric_limits<int>::max()));
    for (std::size_t i = 0; i < s.hunters.size(); ++i) {
      if (s.hunters[i].id == spec.id) {
        bad(id,
            "duplicate id " + std::to_string(spec.id) + " (first at " + where(id_refs[i]) + ")");
      }
    }
    const auto p = numbers(h.require("pose"), 3, "[x, y, theta]");
    // Pose keeps theta in (-pi, pi] (types.h); any finite heading is accepted and wrapped.
    spec.pose = Pose{p[0], p[1], wrap_angle(p[2])};
    s.hunters.push_back(spec);
    id_refs.push_back(id);
  }
  constexpr std::size_t kMinHunters = 3;  // scenario-format.md: "at least 3"
  if (s.hunters.size() < kMinHunters) {
    bad(r, "at least " + std::to_string(kMinHunters) + " hunters required, got " +
               std::to_string(s.hunters.size()));
  }
  ids_ = s.hunter_ids();
}

void Loader::load_target(const Ref& r, Scenario& s) {
  const Map t(*this, r, {"pose", "behavior", "speed", "waypoints"});
  TargetSpec& o = s.target;
  const auto p = numbers(t.require("pose"), 3, "[x, y, theta]");
  o.pose = Pose{p[0], p[1], wrap_angle(p[2])};
  if (auto x = t.get("behavior")) {
    o.behavior = choice<TargetBehavior>(*x, {"static", "constant_velocity", "waypoints", "evasive"},
                                        behavior_from_string);
  }
  if (auto x = t.get("speed")) {
    o.speed_mps = number(*x, at_least(0));
    if (o.speed_mps > s.vehicle.max_wheel_speed_mps) {
      bad(*x, "must be in [0, max_wheel_speed] = [0, " + show(s.vehicle.max_wheel_speed_mps) +
                  "] (vehicle.max_wheel_speed), got " + x->node.Scalar());
    }
  }
  if (auto x = t.get("waypoints")) {
    for (const Ref& w : sequence(*x, "[x, y] points")) o.waypoints.push_back(vec2(w));
    if (o.behavior == TargetBehavior::waypoints && o.waypoints.empty())
      bad(*x, "must not be empty with behavior waypoints");
  } else if (o.behavior == TargetBehavior::waypoints) {
    t.require("waypoints", "behavior waypoints");
  }
}

void Loader::load_obstacles(const Ref& r, Scenario& s) {
  for (const Ref& e : sequence(r, "obstacles")) {
    // Only velocity is marked optional in the contract; the geometry must be written.
    const Map m(*this, e, {"center", "radius", "detection_radius", "velocity"});
    ObstacleSpec o;
    o.center = vec2(m.require("center"));
    o.radius_m = number(m.require("radius"), open_closed(0, 10));
    const Ref det = m.require("detection_radius");
    o.detection_radius_m = number(det, Range{});
    if (o.detection_radius_m < o.radius_m) {
      bad(det, "must be >= radius (" + show(o.radius_m) + "), got " + det.node.Scalar());
    }
    if (auto v = m.get("velocity")) o.velocity_mps = vec2(*v);
    s.obstacles.push_back(o);
  }
}

EdgeParamsSpec Loader::edge_params(const Map& m) const {
  EdgeParamsSpec p;
  if (auto x = m.get("delay")) p.delay_s = number(*x, closed(0, 10));
  if (auto x = m.get("loss")) p.loss = number(*x, closed_open(0, 1));
  if (auto x = m.get("jitter")) p.jitter_s = number(*x, closed(0, 10));
  return p;
}

std::pair<int, int> Loader::edge_ends(const Map& m) const {
  const int from = hunter_ref(m.require("from"));
  const Ref to_ref = m.require("to");
  const int to = hunter_ref(to_ref);
  if (from == to) {
    bad(m.self(),
        "from and to are the same hunter " + std::to_string(from) + " (an edge joins two hunters)");
  }
  return {from, to};
}

void Loader::load_topology(const Ref& r, Scenario& s) {
  const Map t(*this, r, {"delay", "loss", "jitter", "decision_delay", "links", "edges"});
  TopologySpec& o = s.topology;
  if (auto x = t.get("delay")) o.delay_s = number(*x, closed(0, 10));
  if (auto x = t.get("loss")) o.loss = number(*x, closed_open(0, 1));
  if (auto x = t.get("jitter")) o.jitter_s = number(*x, closed(0, 10));
  if (auto x = t.get("decision_delay")) o.decision_delay_s = number(*x, closed(0, 10));
  if (auto x = t.get("links")) {
    std::vector<std::pair<int, int>> links;
    std::vector<Ref> link_refs;
    for (const Ref& e : sequence(*x, "hunter id pairs [a, b]")) {
      if (!e.node.IsSequence() || e.node.size() != 2)
        bad(e, "must be a pair of hunter ids [a, b], got " + describe(e.node));
      const auto ends = sequence(e, "hunter ids");
      const int a = hunter_ref(ends[0]);
      const int b = hunter_ref(ends[1]);
      if (a == b) bad(e, "a link from hunter " + std::to_string(a) + " to itself");
      for (std::size_t i = 0; i < links.size(); ++i) {
        // Undirected: [1, 2] and [2, 1] are the same link.
        if (std::minmax(a, b) == std::minmax(links[i].first, links[i].second)) {
          bad(e, "duplicate link " + std::to_string(a) + "-" + std::to_string(b) + " (first at " +
                     where(link_refs[i]) + ")");
        }
      }
      links.emplace_back(a, b);
      link_refs.push_back(e);
    }
    o.links = std::move(links);
  }
  if (auto x = t.get("edges")) {
    std::vector<Ref> edge_refs;
    for (const Ref& e : sequence(*x, "edges {from, to, delay, loss, jitter}")) {
      const Map m(*this, e, {"from", "to", "delay", "loss", "jitter"});
      EdgeSpec edge;
      std::tie(edge.from, edge.to) = edge_ends(m);
      for (std::size_t i = 0; i < o.edges.size(); ++i) {
        // Two entries for one directed edge would leave unclear which parameters hold.
        if (o.edges[i].from == edge.from && o.edges[i].to == edge.to) {
          bad(e, "duplicate edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                     " (first at " + where(edge_refs[i]) + ")");
        }
      }
      edge.params = edge_params(m);
      o.edges.push_back(edge);
      edge_refs.push_back(e);
    }
  }
}

void Loader::load_events(const Ref& r, Scenario& s) {
  const std::vector<std::string> actions = {"kill",      "revive", "edge",
                                            "all_edges", "cut",    "restore"};
  std::vector<std::string> known = {"at"};
  known.insert(known.end(), actions.begin(), actions.end());
  for (const Ref& e : sequence(r, "events {at: T, ACTION: ...}")) {
    const Map m(*this, e, known);
    EventSpec ev;
    ev.at_s = number(m.require("at"), at_least(0));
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
      const Map em(*this, v, {"from", "to", "delay", "loss", "jitter"});
      std::tie(ev.edge.from, ev.edge.to) = edge_ends(em);
      ev.edge.params = edge_params(em);
      if (!em.has("delay") && !em.has("loss") && !em.has("jitter"))
        bad(v, "needs at least one of delay, loss, jitter");
    } else if (action->key == "all_edges") {
      ev.kind = EventKind::all_edges;
      const Map em(*this, v, {"delay", "loss", "jitter"});
      ev.edge.params = edge_params(em);
      if (em.entries().empty()) bad(v, "needs at least one of delay, loss, jitter");
    } else {
      ev.kind = action->key == "kill"     ? EventKind::kill
                : action->key == "revive" ? EventKind::revive
                : action->key == "cut"    ? EventKind::cut
                                          : EventKind::restore;
      ev.hunter = hunter_ref(v);
    }
    s.events.push_back(ev);
  }
}

void Loader::load_decision(const Ref& r, Scenario& s) {
  // rules_text is corral's own key (the contract allows that): the table inline, which
  // wins over `rules`, so that to_yaml can write out a scenario with a custom table.
  const Map d(*this, r, {"sets", "hunt_hold", "rules", "rules_text"});
  DecisionSpec& o = s.decision;
  if (auto x = d.get("sets")) {
    const Map sets(*this, *x, {"S", "M", "L"});
    for (auto [name, set] :
         {std::pair<const char*, FuzzySet*>{"S", &o.S}, {"M", &o.M}, {"L", &o.L}}) {
      const auto ref = sets.get(name);
      if (!ref) continue;
      if (!ref->node.IsSequence() || ref->node.size() != 4) {
        bad(*ref, "must be a sequence of 4 numbers [a, b, c, d], got " +
                      (ref->node.IsSequence() ? std::to_string(ref->node.size()) + " entries"
                                              : describe(ref->node)));
      }
      const auto e = sequence(*ref, "numbers");
      double v[4];
      for (int i = 0; i < 4; ++i) {
        // .inf only for the right end: L = trap(8, 10, inf, inf) is "far and beyond".
        if (i < 2 && is_plain(e[i].node)) {
          double probe = 0.0;
          if (parse_number(e[i].node.Scalar(), probe) != NumberForm::not_a_number &&
              std::isinf(probe)) {
            bad(e[i],
                "must be finite (.inf is allowed only for c and d), got " + e[i].node.Scalar());
          }
        }
        v[i] = number(e[i], Range{}, /*allow_inf=*/i >= 2);
        if (i >= 2 && v[i] == -kInf) bad(e[i], "must be finite or .inf, got " + e[i].node.Scalar());
      }
      if (!(v[0] <= v[1] && v[1] <= v[2] && v[2] <= v[3])) {
        bad(*ref, "must satisfy a <= b <= c <= d, got [" + show(v[0]) + ", " + show(v[1]) + ", " +
                      show(v[2]) + ", " + show(v[3]) + "]");
      }
      *set = FuzzySet{v[0], v[1], v[2], v[3]};
    }
  }
  if (auto x = d.get("hunt_hold")) o.hunt_hold = number(*x, closed(0, 1));
  load_rules(&d, s);
}

/// Resolves and checks the rule table; `d` is the decision section (nullptr: absent).
void Loader::load_rules(const Map* d, Scenario& s) const {
  DecisionSpec& o = s.decision;
  const auto rules = d ? d->get("rules") : std::nullopt;
  if (rules) {
    o.rules = string(*rules);
    if (o.rules.empty()) bad(*rules, "must be 'default' or the path of a rule file, got ''");
  }
  const std::vector<int> ids = s.hunter_ids();
  if (auto x = d ? d->get("rules_text") : std::nullopt) {
    o.rules_text = string(*x);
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
    std::error_code ec;
    const bool regular = fs::is_regular_file(resolved, ec);
    std::ifstream in(resolved, std::ios::binary);
    if (!regular || !in) {
      const std::string why = !fs::exists(resolved, ec) ? "no such file"
                              : !regular                ? "not a regular file"
                                                        : "cannot be read";
      // Reported at the `rules` key, the line that names the file.
      fail(rules->path, rules->key_mark.is_null() ? rules->mark : rules->key_mark,
           "decision.rules: cannot read rule file " + quote(origin) + " (" + why + ")");
    }
    std::ostringstream buf;
    buf << in.rdbuf();
    o.rules_text = buf.str();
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
  const std::string rule_pos =
      "line " + std::to_string(e.line) + ", column " + std::to_string(e.column);
  const bool literal = !m.is_null() && m.pos >= 0 &&
                       static_cast<std::size_t>(m.pos) < text_.size() && text_[m.pos] == '|';
  if (literal) {
    // Find the file line that holds the rule text's line e.line.
    std::size_t pos = static_cast<std::size_t>(m.pos);
    bool ok = true;
    for (int i = 0; i < e.line && ok; ++i) {
      pos = text_.find('\n', pos);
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
      const std::size_t file_lead = lead(text_, pos);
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

Scenario load_tree(const std::string& text, const std::string& origin,
                   const std::vector<Override>& overrides, const std::string& base_dir) {
  YAML::Node root;
  try {
    const DocumentScan scan = scan_documents(text);
    if (scan.stuck) {
      throw ScenarioError(one_line(position(origin, *scan.stuck) +
                                   "YAML syntax error: unexpected " + scan.stuck_on));
    }
    if (scan.documents == 0)
      throw ScenarioError(origin + ":1:1: empty scenario (no YAML document)");
    if (scan.documents > 1) {
      throw ScenarioError(position(origin, scan.second) +
                          "a second YAML document; a scenario file holds exactly one");
    }
    root = YAML::Load(text);  // the one document
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(one_line(position(origin, e.mark) + "YAML syntax error: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(one_line(origin + ":1:1: cannot read YAML: " + e.msg));
  }
  Loader loader(origin, text, base_dir);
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
                     const std::vector<Override>& overrides, const std::string& base_dir) {
  return load_tree(text, origin, overrides, base_dir);
}

Scenario load_file(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) {
    throw ScenarioError(path + ": cannot read the scenario file (" +
                        (fs::exists(path, ec) ? "not a readable file" : "no such file") + ")");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  return load_tree(buf.str(), path, overrides, fs::path(path).parent_path().string());
}

Scenario load_default(const std::vector<Override>& overrides) {
  return load_tree(default_scenario_text(), "(built-in paper-5.2.yaml)", overrides, ".");
}

}  // namespace corral::scenario
