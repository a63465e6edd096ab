// SPDX-License-Identifier: Apache-2.0
/// @file reader.cpp
/// The strict reader: paths, number forms, strict mappings, typed values, overrides.
#include "reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "census.h"
#include "text.h"

namespace corral::scenario {

using schema::number_text;
using text::one_line;
using text::quote;

// ---------------------------------------------------------------------------------------
// Paths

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

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) s += sep;
    s += items[i];
  }
  return s;
}

std::string id_list(const std::vector<int>& ids) {
  constexpr std::size_t kShown = 10;  // a message stays short with 10,000 hunters
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < ids.size() && i < kShown; ++i)
    parts.push_back(std::to_string(ids[i]));
  std::string s = join(parts);
  if (ids.size() > kShown) s += ", ... (" + std::to_string(ids.size()) + " in all)";
  return s;
}

// ---------------------------------------------------------------------------------------
// Scalars

bool is_plain(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() == "?";
}

namespace {

/// An explicit tag as written: "!!float" for the core schema's, else as it is.
std::string tag_text(const std::string& tag) {
  const std::string core = "tag:yaml.org,2002:";
  return tag.rfind(core, 0) == 0 ? "!!" + tag.substr(core.size()) : tag;
}

bool explicit_tag(const YAML::Node& n) {
  const std::string& t = n.Tag();
  return !t.empty() && t != "?" && t != "!";
}

}  // namespace

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (explicit_tag(n)) {
    return (n.IsScalar() ? quote(n.Scalar()) + " "
                         : std::string(n.IsMap() ? "a mapping " : "a sequence ")) +
           "tagged " + tag_text(n.Tag()) + " (corral reads no YAML tags: write the value plainly)";
  }
  if (n.IsSequence()) return n.size() == 0 ? "an empty sequence" : "a sequence";
  if (n.IsMap()) return "a mapping";
  if (is_plain(n)) return quote(n.Scalar());
  return quote(n.Scalar()) + " (a quoted string)";
}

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

namespace {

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

std::string in(const schema::Range& r) {
  return r.hi == kInf ? r.text() : "in " + r.text();
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Map

Map::Map(const Reader& reader, const Ref& ref, const std::vector<std::string>& known)
    : reader_(reader), ref_(ref) {
  const std::string where = dotted(ref.path);
  if (!ref.node.IsMap() || explicit_tag(ref.node)) {
    if (where.empty())
      reader.fail(ref, "a scenario must be a mapping of keys, got " + describe(ref.node));
    reader.bad(ref, "must be a mapping, got " + describe(ref.node));
  }
  const std::string in_where = where.empty() ? "" : " in " + where;
  for (auto it = ref.node.begin(); it != ref.node.end(); ++it) {
    const YAML::Node k = it->first;  // a copy: `it->` yields a temporary
    const YAML::Node v = it->second;
    const YAML::Mark key_mark = k.Mark().is_null() ? ref.mark : k.Mark();
    if (!k.IsScalar() || explicit_tag(k)) {
      reader.fail(ref.path, key_mark, "keys must be plain words, got " + describe(k) + in_where);
    }
    const std::string key = k.Scalar();
    Ref value = reader.make(v, child(ref.path, key), ref.mark, &key_mark);
    // At most one entry more than `known` holds before a duplicate or an unknown key
    // stops the loop, so this search stays short whatever the file.
    for (const Entry& e : entries_) {
      if (e.key == key) {
        reader.fail(
            value.path, key_mark,
            "duplicate key " + quote(key) + in_where + " (first at " + reader.where(e.value) + ")");
      }
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      reader.fail(value.path, key_mark,
                  "unknown key " + quote(key) + in_where + " (known: " + join(known) + ")");
    }
    entries_.push_back({key, std::move(value)});
  }
}

Ref Map::require(const std::string& key, const std::string& why) const {
  if (auto r = get(key)) return *r;
  const std::string where = dotted(ref_.path);
  reader_.fail(ref_, (where.empty() ? "" : where + ": ") + "missing required key " + quote(key) +
                         (why.empty() ? "" : " (" + why + ")"));
}

// ---------------------------------------------------------------------------------------
// Reporting

void Reader::fail(const Path& path, const YAML::Mark& mark, const std::string& msg) const {
  // The last override that covers the path put the node there (a later one wins).
  for (auto it = applied_.rbegin(); it != applied_.rend(); ++it) {
    if (is_prefix(it->root, path)) throw ScenarioError(one_line("--set " + it->text + ": " + msg));
  }
  throw ScenarioError(one_line(at(mark) + msg));
}

void Reader::warn(const Ref& r, const std::string& msg) const {
  if (!warnings_) return;
  const std::string what = "warning: " + dotted(r.path) + ": " + msg;
  for (auto it = applied_.rbegin(); it != applied_.rend(); ++it) {
    if (is_prefix(it->root, r.path)) {
      warnings_->push_back(one_line("--set " + it->text + ": " + what));
      return;
    }
  }
  warnings_->push_back(one_line(at(r.mark) + what));
}

std::string Reader::where(const Ref& r) const {
  for (auto it = applied_.rbegin(); it != applied_.rend(); ++it)
    if (is_prefix(it->root, r.path)) return "--set " + it->text;
  return r.mark.is_null() ? "an earlier entry" : "line " + std::to_string(r.mark.line + 1);
}

std::string Reader::at(const YAML::Mark& m) const {
  const int line = m.is_null() ? 1 : m.line + 1;
  const int column = m.is_null() ? 1 : m.column + 1;
  return origin_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

Ref Reader::make(const YAML::Node& node, Path path, const YAML::Mark& parent,
                 const YAML::Mark* key) const {
  Ref r(node, std::move(path), node.Mark(), key ? *key : YAML::Mark::null_mark());
  // yaml-cpp marks an empty value (`kappa:` with nothing after it) at the next token,
  // often on the next line: point at the key instead unless `~`/`null` is written.
  if (node.IsNull() && key && !key->is_null() && !written_null(r.mark)) r.mark = *key;
  if (r.mark.is_null()) r.mark = key && !key->is_null() ? *key : parent;
  return r;
}

bool Reader::written_null(const YAML::Mark& m) const {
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

bool Reader::untagged(const YAML::Node& n) const {
  return !explicit_tag(n);
}

// ---------------------------------------------------------------------------------------
// Typed values

std::vector<Ref> Reader::sequence(const Ref& r, const std::string& of) const {
  if (!r.node.IsSequence() || explicit_tag(r.node))
    bad(r, "must be a sequence of " + of + ", got " + describe(r.node));
  std::vector<Ref> out;
  out.reserve(r.node.size());
  for (std::size_t i = 0; i < r.node.size(); ++i)
    out.push_back(make(r.node[i], child(r.path, static_cast<long>(i)), r.mark, nullptr));
  return out;
}

void Reader::check_count(const Ref& r, const schema::Range& count, const std::string& what) const {
  if (!r.node.IsSequence()) return;  // sequence() says what it is
  const auto n = static_cast<double>(r.node.size());
  if (n > count.hi) {
    bad(r,
        "at most " + number_text(count.hi) + " " + what + ", got " + std::to_string(r.node.size()));
  }
  if (n < count.lo) {
    bad(r, "at least " + number_text(count.lo) + " " + what + " required, got " +
               std::to_string(r.node.size()));
  }
}

double Reader::number(const Ref& r, const schema::Range& range, bool allow_inf) const {
  double v = 0.0;
  if (!is_plain(r.node) || parse_number(r.node.Scalar(), v) == NumberForm::not_a_number)
    bad(r, "must be a number, got " + describe(r.node));
  if (std::isnan(v) || (std::isinf(v) && !allow_inf))
    bad(r, "must be finite, got " + r.node.Scalar());
  if (!range.contains(v) && !(allow_inf && v == kInf))
    bad(r, "must be " + in(range) + ", got " + r.node.Scalar());
  return v;
}

std::int64_t Reader::integer(const Ref& r, std::int64_t lo, std::int64_t hi) const {
  const std::string range = "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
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

std::uint64_t Reader::seed(const Ref& r) const {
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

bool Reader::boolean(const Ref& r) const {
  // Only the two YAML 1.2 spellings the contract writes; not yes/no/on/off.
  if (is_plain(r.node) && r.node.Scalar() == "true") return true;
  if (is_plain(r.node) && r.node.Scalar() == "false") return false;
  bad(r, "must be true or false, got " + describe(r.node));
}

std::string Reader::string(const Ref& r, std::size_t max_bytes) const {
  if (!r.node.IsScalar() || explicit_tag(r.node))
    bad(r, "must be a string, got " + describe(r.node));
  const std::string& s = r.node.Scalar();
  if (max_bytes > 0) {
    if (s.empty()) bad(r, "must not be empty");
    if (s.size() > max_bytes) {
      bad(r, "must be at most " + std::to_string(max_bytes) + " bytes, got " +
                 std::to_string(s.size()));
    }
    // Printed to terminals and written into JSON, file names and logs: printable UTF-8.
    if (const std::string why = text::printable_problem(s); !why.empty())
      bad(r, "must be printable UTF-8 text; " + quote(s) + " " + why);
  }
  return s;
}

std::vector<double> Reader::numbers(const Ref& r, std::size_t n, const std::string& shape,
                                    const schema::Range& range) const {
  const std::string want = "a sequence of " + std::to_string(n) + " numbers " + shape;
  if (!r.node.IsSequence() || explicit_tag(r.node))
    bad(r, "must be " + want + ", got " + describe(r.node));
  if (r.node.size() != n)
    bad(r, "must be " + want + ", got " + std::to_string(r.node.size()) + " entries");
  std::vector<double> out;
  for (const Ref& e : sequence(r, "numbers")) out.push_back(number(e, range));
  return out;
}

Vec2 Reader::vec2(const Ref& r, const schema::Range& range) const {
  const auto v = numbers(r, 2, "[x, y]", schema::Range{});
  const auto e = sequence(r, "numbers");
  for (int i = 0; i < 2; ++i)
    if (!range.contains(v[i])) bad(e[i], "must be " + in(range) + ", got " + e[i].node.Scalar());
  return Vec2(v[0], v[1]);
}

Pose Reader::pose(const Ref& r, const schema::Range& range, const schema::Range& angle) const {
  const auto p = numbers(r, 3, "[x, y, theta]", schema::Range{});
  const auto e = sequence(r, "numbers");
  for (int i = 0; i < 3; ++i) {
    const schema::Range& want = i < 2 ? range : angle;
    if (!want.contains(p[i])) bad(e[i], "must be " + in(want) + ", got " + e[i].node.Scalar());
  }
  // Pose keeps theta in (-pi, pi] (types.h); a heading in range is accepted and wrapped.
  return Pose{p[0], p[1], wrap_angle(p[2])};
}

FuzzySet Reader::trapezoid(const Ref& r, const schema::Range& range) const {
  if (!r.node.IsSequence() || r.node.size() != 4 || explicit_tag(r.node)) {
    bad(r, "must be a sequence of 4 numbers [a, b, c, d], got " +
               (r.node.IsSequence() && !explicit_tag(r.node)
                    ? std::to_string(r.node.size()) + " entries"
                    : describe(r.node)));
  }
  const auto e = sequence(r, "numbers");
  double v[4];
  for (int i = 0; i < 4; ++i) {
    // .inf only for the right end: L = trap(8, 10, inf, inf) is "far and beyond". JSON
    // has no infinity: run.json writes the string "inf", read back here.
    if (i >= 2 && e[i].node.IsScalar() && e[i].node.Tag() == "!" && e[i].node.Scalar() == "inf") {
      v[i] = kInf;
      continue;
    }
    if (i < 2 && is_plain(e[i].node)) {
      double probe = 0.0;
      if (parse_number(e[i].node.Scalar(), probe) != NumberForm::not_a_number &&
          std::isinf(probe)) {
        bad(e[i], "must be finite (.inf is allowed only for c and d), got " + e[i].node.Scalar());
      }
    }
    v[i] = number(e[i], range, /*allow_inf=*/i >= 2);
  }
  if (!(v[0] <= v[1] && v[1] <= v[2] && v[2] <= v[3])) {
    bad(r, "must satisfy a <= b <= c <= d, got [" + number_text(v[0]) + ", " + number_text(v[1]) +
               ", " + number_text(v[2]) + ", " + number_text(v[3]) + "]");
  }
  return FuzzySet{v[0], v[1], v[2], v[3]};
}

void Reader::set_hunters(const std::vector<int>& ids) {
  ids_ = ids;
  sorted_ids_ = ids;
  std::sort(sorted_ids_.begin(), sorted_ids_.end());
}

int Reader::hunter_ref(const Ref& r) const {
  const std::int64_t id = integer(r, std::numeric_limits<std::int64_t>::min(),
                                  std::numeric_limits<std::int64_t>::max());
  // A binary search: a list of links or edges names every hunter, O(N log N) in all.
  if (id < std::numeric_limits<int>::min() || id > std::numeric_limits<int>::max() ||
      !std::binary_search(sorted_ids_.begin(), sorted_ids_.end(), static_cast<int>(id)))
    bad(r, "unknown hunter " + std::to_string(id) + " (hunters: " + id_list(ids_) + ")");
  return static_cast<int>(id);
}

// ---------------------------------------------------------------------------------------
// Overrides

void Reader::apply(YAML::Node& root, const Override& o) {
  const std::string text = o.key + "=" + o.value;
  auto bad_override = [&](const std::string& m) {
    throw ScenarioError(one_line("--set " + text + ": " + m));
  };
  YAML::Node value;
  try {
    const Census scan =
        take_census(o.value, {schema::kMaxNodes, schema::kMaxDepth, schema::kMaxHunters});
    if (scan.refused) bad_override("cannot read the value as YAML: " + scan.why);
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

}  // namespace corral::scenario
