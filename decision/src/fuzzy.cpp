// SPDX-License-Identifier: Apache-2.0
/// @file fuzzy.cpp
/// The fuzzy inference engine of docs/MODEL.md §3 (paper Eq 8).
#include "corral/decision/fuzzy.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace corral::decision {

const char* to_string(Stage s) {
  switch (s) {
    case Stage::search: return "search";
    case Stage::approach: return "approach";
    case Stage::hunt: return "hunt";
  }
  return "?";
}

const char* to_string(Label l) {
  switch (l) {
    case Label::S: return "S";
    case Label::M: return "M";
    case Label::L: return "L";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------
// Membership

namespace {

// The body of trapezoid(), inlined into fuzzify's three calls.
inline double trap(const FuzzySet& set, double x) {
  if (std::isnan(x)) return 0.0;
  if (x < set.a || x > set.d) return 0.0;
  if (x >= set.b && x <= set.c) return 1.0;  // also x == a == b and x = +inf with c = +inf
  if (x < set.b) {
    // a <= x < b, so a < b. a = -inf: the limit of (x - a) / (b - a) is 1; b = +inf
    // (x finite here) gives 0, which is the limit too.
    if (set.a == -kInf) return 1.0;
    return (x - set.a) / (set.b - set.a);
  }
  // c < x <= d, so c < d. d = +inf: the falling edge has slope 0, so it stays 1, and
  // x = +inf lands here only when c is finite (then it is 1 iff d = +inf, as specified).
  if (set.d == kInf) return 1.0;
  return (set.d - x) / (set.d - set.c);
}

}  // namespace

double trapezoid(const FuzzySet& set, double x) {
  return trap(set, x);
}

Memberships fuzzify(const DecisionSpec& spec, double distance_m) {
  return {trap(spec.S, distance_m), trap(spec.M, distance_m), trap(spec.L, distance_m)};
}

void fuzzify(const DecisionSpec& spec, double distance_m, Memberships& out) {
  out[0] = trap(spec.S, distance_m);
  out[1] = trap(spec.M, distance_m);
  out[2] = trap(spec.L, distance_m);
}

// ---------------------------------------------------------------------------------------
// Equality

bool operator==(const Term& a, const Term& b) {
  if (a.kind != b.kind || a.label != b.label) return false;
  return a.kind != Term::Kind::hunter || a.hunter_id == b.hunter_id;
}

bool operator==(const Rule& a, const Rule& b) {
  return a.output == b.output && a.terms == b.terms;
}

// ---------------------------------------------------------------------------------------
// Parsing

namespace {

struct Token {
  std::string text;  ///< empty: end of line
  int column = 0;    ///< 1-based
};

bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

bool is_number(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}

/// Splits one line (comment already removed) into words, numbers and "->".
std::vector<Token> tokenize(const std::string& line, int line_no) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t') {
      ++i;
      continue;
    }
    const int column = static_cast<int>(i) + 1;
    if (c == '-' && i + 1 < line.size() && line[i + 1] == '>') {
      out.push_back({"->", column});
      i += 2;
      continue;
    }
    if (is_word_char(c)) {
      std::size_t j = i;
      while (j < line.size() && is_word_char(line[j])) ++j;
      out.push_back({line.substr(i, j - i), column});
      i = j;
      continue;
    }
    std::string shown =
        std::isprint(static_cast<unsigned char>(c)) != 0 ? std::string(1, c) : "\\x" + [&] {
          std::ostringstream h;
          h << std::hex << (static_cast<unsigned>(c) & 0xffu);
          return h.str();
        }();
    throw RuleError(line_no, column, "unexpected character '" + shown + "'");
  }
  return out;
}

std::string hunter_list(const std::vector<int>& ids) {
  if (ids.empty()) return "no hunters";
  std::string s = "hunters: ";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(ids[i]);
  }
  return s;
}

/// Reads the tokens of one non-empty line as a rule.
class LineParser {
 public:
  LineParser(std::vector<Token> tokens, int line_no, int end_column,
             const std::vector<int>& hunter_ids)
      : tokens_(std::move(tokens)), line_(line_no), end_(end_column), ids_(hunter_ids) {}

  Rule parse() {
    Rule rule;
    rule.line = line_;
    for (;;) {
      rule.terms.push_back(term(rule));
      const Token t = next();
      if (t.text == "and") continue;
      if (t.text == "->") break;
      fail(t, "expected '->' or 'and' " + found(t));
    }
    rule.output = output();
    if (pos_ < tokens_.size()) {
      const Token& t = tokens_[pos_];
      fail(t, "unexpected '" + t.text + "' after the output (one rule per line)");
    }
    return rule;
  }

 private:
  Token next() {
    if (pos_ < tokens_.size()) return tokens_[pos_++];
    return Token{"", end_};
  }

  static std::string found(const Token& t) {
    return t.text.empty() ? "but reached the end of the line" : "but found '" + t.text + "'";
  }

  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    throw RuleError(line_, t.column, message);
  }

  Label label() {
    const Token t = next();
    if (t.text == "S") return Label::S;
    if (t.text == "M") return Label::M;
    if (t.text == "L") return Label::L;
    if (t.text.empty()) fail(t, "expected a label (S, M or L) but reached the end of the line");
    fail(t, "unknown label '" + t.text + "' (expected S, M or L)");
  }

  Term term(const Rule& so_far) {
    const Token t = next();
    Term term;
    if (t.text == "all" || t.text == "any" || t.text == "no") {
      term.kind = t.text == "all"   ? Term::Kind::all
                  : t.text == "any" ? Term::Kind::any
                                    : Term::Kind::none;
      term.label = label();
      return term;
    }
    if (is_number(t.text)) {
      long long id = 0;
      for (char c : t.text) {
        id = id * 10 + (c - '0');
        if (id > INT_MAX) fail(t, "hunter id '" + t.text + "' is out of range");
      }
      term.kind = Term::Kind::hunter;
      term.hunter_id = static_cast<int>(id);
      if (std::find(ids_.begin(), ids_.end(), term.hunter_id) == ids_.end()) {
        fail(t, "hunter " + t.text + " does not exist (" + hunter_list(ids_) + ")");
      }
      for (const Term& other : so_far.terms) {
        if (other.kind == Term::Kind::hunter && other.hunter_id == term.hunter_id) {
          fail(t, "hunter " + t.text + " named twice in one rule");
        }
      }
      const Token is = next();
      if (is.text != "is") fail(is, "expected 'is' after hunter " + t.text + " " + found(is));
      term.label = label();
      return term;
    }
    if (t.text.empty() || t.text == "->") {
      fail(t, "expected a term ('all X', 'any X', 'no X' or '<hunter id> is X') " + found(t));
    }
    fail(t, "unknown word '" + t.text +
                "' (expected 'all', 'any', 'no' or a hunter id; keywords are lower case)");
  }

  Stage output() {
    const Token t = next();
    if (t.text == "search") return Stage::search;
    if (t.text == "approach") return Stage::approach;
    if (t.text == "hunt") return Stage::hunt;
    if (t.text.empty()) {
      fail(t, "expected an output (search, approach or hunt) but reached the end of the line");
    }
    fail(t, "unknown output '" + t.text + "' (expected search, approach or hunt)");
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int line_;
  int end_;
  const std::vector<int>& ids_;
};

}  // namespace

RuleTable RuleTable::parse(const std::string& text, const std::vector<int>& hunter_ids) {
  RuleTable table;
  int line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t stop = text.find('\n', start);
    if (stop == std::string::npos) stop = text.size();
    std::string line = text.substr(start, stop - start);
    ++line_no;
    start = stop + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::vector<Token> tokens = tokenize(line, line_no);
    if (tokens.empty()) continue;
    const int end_column = static_cast<int>(line.find_last_not_of(" \t")) + 2;
    table.rules_.push_back(LineParser(std::move(tokens), line_no, end_column, hunter_ids).parse());
  }
  if (table.rules_.empty())
    throw RuleError(1, 1, "empty rule table (no rules, only blanks and comments)");
  return table;
}

// ---------------------------------------------------------------------------------------
// Evaluation

namespace {

constexpr unsigned kAllLabels = (1u << kLabelCount) - 1u;
constexpr unsigned bit(Label l) {
  return 1u << static_cast<unsigned>(l);
}

using Constraint = RuleTable::Constraint;
using Program = RuleTable::Program;

Constraint constrain(const Rule& rule, const std::vector<int>& ids) {
  Constraint c;
  c.allowed.assign(ids.size(), kAllLabels);
  for (const Term& t : rule.terms) {
    switch (t.kind) {
      case Term::Kind::all:
        for (unsigned& a : c.allowed) a &= bit(t.label);
        break;
      case Term::Kind::none:
        for (unsigned& a : c.allowed) a &= ~bit(t.label);
        break;
      case Term::Kind::any: c.required |= bit(t.label); break;
      case Term::Kind::hunter: {
        const auto it = std::find(ids.begin(), ids.end(), t.hunter_id);
        if (it != ids.end()) c.allowed[static_cast<std::size_t>(it - ids.begin())] &= bit(t.label);
        break;  // a hunter not present: the term is dropped
      }
    }
  }
  return c;
}

/// max over admitted assignments of min over hunters of mu_{A_i}(i); 0 if none.
/// Identical `any` labels collapse into one bit: one hunter with label X meets them all,
/// exactly as in the expansion, so the DP has at most 2^3 states.
///
/// The `any` labels, renumbered 0..q-1: value[m] is the best min so far over partial
/// assignments that meet the required labels in m. 0 doubles as "unreachable" since
/// min(0, x) = 0 and max(0, y) = y for y in [0, 1]. Only min and max: exact, so the
/// result equals the explicit expansion bit for bit whatever the order of the maxima.
/// compile() turns a constraint into the DP's steps (per hunter, its admitted labels in
/// label order with the `any` bit each meets), run() executes them with the number of
/// states fixed at compile time.
Program compile(const Constraint& c) {
  unsigned req_bit[kLabelCount] = {0, 0, 0};
  unsigned q = 0;
  for (int l = 0; l < kLabelCount; ++l)
    if (c.required & (1u << static_cast<unsigned>(l))) req_bit[l] = 1u << q++;
  Program p;
  p.states = 1u << q;
  p.count.resize(c.allowed.size());
  p.steps.resize(c.allowed.size());
  for (std::size_t i = 0; i < c.allowed.size(); ++i) {
    unsigned char n = 0;
    for (int l = 0; l < kLabelCount; ++l) {
      if ((c.allowed[i] & (1u << static_cast<unsigned>(l))) == 0u) continue;
      p.steps[i][n] = {static_cast<unsigned char>(l), static_cast<unsigned char>(req_bit[l])};
      ++n;
    }
    p.count[i] = n;
  }
  return p;
}

template <unsigned States>
double run(const Program& p, const std::vector<Memberships>& mu) {
  double value[States];
  double next[States];
  for (unsigned m = 0; m < States; ++m) value[m] = 0.0;
  value[0] = 1.0;  // the empty assignment; min(1, mu) = mu, so this is exact
  for (std::size_t i = 0; i < mu.size(); ++i) {
    for (unsigned m = 0; m < States; ++m) next[m] = 0.0;
    for (unsigned j = 0; j < p.count[i]; ++j) {
      const auto [l, rb] = p.steps[i][j];
      const double m_l = mu[i][l];
      for (unsigned m = 0; m < States; ++m) {
        const double v = std::min(value[m], m_l);
        if (v > next[m | rb]) next[m | rb] = v;
      }
    }
    for (unsigned m = 0; m < States; ++m) value[m] = next[m];
  }
  return value[States - 1];
}

// run<1> and run<2> with the states in registers: the same operations in the same order
// (per hunter, per admitted label, m = 0 then m = 1), without the store-to-load round
// trips through an indexed array. These two cover the default table.
double run_one_state(const Program& p, const std::vector<Memberships>& mu) {
  double value = 1.0;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    double next = 0.0;
    for (unsigned j = 0; j < p.count[i]; ++j) {
      const double v = std::min(value, mu[i][p.steps[i][j].first]);
      if (v > next) next = v;
    }
    value = next;
  }
  return value;
}

double run_two_states(const Program& p, const std::vector<Memberships>& mu) {
  double value0 = 1.0, value1 = 0.0;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    double next0 = 0.0, next1 = 0.0;
    for (unsigned j = 0; j < p.count[i]; ++j) {
      const auto [l, rb] = p.steps[i][j];
      const double m_l = mu[i][l];
      const double v0 = std::min(value0, m_l);  // m = 0 -> state rb
      if (rb == 0) {
        if (v0 > next0) next0 = v0;
      } else {
        if (v0 > next1) next1 = v0;
      }
      const double v1 = std::min(value1, m_l);  // m = 1 -> state 1
      if (v1 > next1) next1 = v1;
    }
    value0 = next0;
    value1 = next1;
  }
  return value1;
}

double strength(const Program& p, const std::vector<Memberships>& mu) {
  switch (p.states) {
    case 1: return run_one_state(p, mu);
    case 2: return run_two_states(p, mu);
    case 4: return run<4>(p, mu);
    default: return run<8>(p, mu);
  }
}

/// a == b for the few ids of a team, inline (std::vector's == calls memcmp).
bool same_ids(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

/// Whether two membership lists hold the same bits (a few words: compared inline).
bool same_bits(const std::vector<Memberships>& a, const std::vector<Memberships>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t l = 0; l < a[i].size(); ++l) {
      std::uint64_t x, y;
      std::memcpy(&x, &a[i][l], sizeof x);
      std::memcpy(&y, &b[i][l], sizeof y);
      if (x != y) return false;
    }
  }
  return true;
}

void check_ids(const std::vector<int>& ids, const char* who) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = i + 1; j < ids.size(); ++j) {
      if (ids[i] == ids[j]) {
        throw std::invalid_argument(std::string(who) + ": hunter " + std::to_string(ids[i]) +
                                    " listed twice");
      }
    }
  }
}

}  // namespace

Evaluation RuleTable::evaluate(const std::vector<int>& ids,
                               const std::vector<Memberships>& mu) const {
  Evaluation e;
  evaluate(ids, mu, e);
  return e;
}

void RuleTable::evaluate(const std::vector<int>& ids, const std::vector<Memberships>& mu,
                         Evaluation& e) const {
  if (ids.size() != mu.size()) {
    throw std::invalid_argument("RuleTable::evaluate: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(mu.size()) + " memberships");
  }
  if (!same_ids(ids, cached_ids_) || cached_.size() != rules_.size() ||
      programs_.size() != rules_.size()) {
    check_ids(ids, "RuleTable::evaluate");
    cached_.clear();
    programs_.clear();
    for (const Rule& r : rules_) {
      cached_.push_back(constrain(r, ids));
      programs_.push_back(compile(cached_.back()));
    }
    cached_ids_ = ids;
    memo_valid_ = false;
  }
  // Bitwise equal memberships over the same hunters: the same evaluation.
  if (memo_valid_ && same_bits(mu, memo_mu_)) {
    e.strength = memo_.strength;
    e.strongest_rule = memo_.strongest_rule;
    e.rule_strength = memo_.rule_strength;
    return;
  }
  e.strength = {0, 0, 0};
  e.strongest_rule = {-1, -1, -1};
  e.rule_strength.clear();
  for (std::size_t r = 0; r < rules_.size(); ++r) {
    const double s = strength(programs_[r], mu);
    e.rule_strength.push_back(s);
    const auto k = static_cast<std::size_t>(rules_[r].output);
    // The first rule reaching an output's maximum explains it.
    if (e.strongest_rule[k] < 0 || s > e.strength[k]) {
      e.strength[k] = s;
      e.strongest_rule[k] = static_cast<int>(r);
    }
  }
  memo_mu_ = mu;
  memo_.strength = e.strength;
  memo_.strongest_rule = e.strongest_rule;
  memo_.rule_strength = e.rule_strength;
  memo_valid_ = true;
}

RuleTable RuleTable::expand(const std::vector<int>& ids) const {
  if (ids.empty()) throw std::invalid_argument("RuleTable::expand: no hunters");
  if (ids.size() > static_cast<std::size_t>(kMaxExpandHunters)) {
    throw std::invalid_argument("RuleTable::expand: " + std::to_string(ids.size()) +
                                " hunters give too many rules (at most " +
                                std::to_string(kMaxExpandHunters) + ")");
  }
  check_ids(ids, "RuleTable::expand");
  std::vector<Constraint> constraints;
  constraints.reserve(rules_.size());
  for (const Rule& r : rules_) constraints.push_back(constrain(r, ids));

  const std::size_t n = ids.size();
  std::size_t count = 1;
  for (std::size_t i = 0; i < n; ++i) count *= kLabelCount;

  RuleTable out;
  std::vector<int> labels(n, 0);  // the current assignment, odometer order
  for (std::size_t a = 0; a < count; ++a) {
    unsigned present = 0;
    for (int l : labels) present |= 1u << static_cast<unsigned>(l);
    for (std::size_t r = 0; r < rules_.size(); ++r) {
      const Constraint& c = constraints[r];
      bool covered = (c.required & ~present) == 0u;
      for (std::size_t i = 0; covered && i < n; ++i) {
        covered = (c.allowed[i] & (1u << static_cast<unsigned>(labels[i]))) != 0u;
      }
      if (!covered) continue;
      Rule e;
      e.output = rules_[r].output;
      e.line = rules_[r].line;
      e.terms.reserve(n);
      for (std::size_t i = 0; i < n; ++i) {
        Term t;
        t.kind = Term::Kind::hunter;
        t.hunter_id = ids[i];
        t.label = static_cast<Label>(labels[i]);
        e.terms.push_back(t);
      }
      out.rules_.push_back(std::move(e));
    }
    for (std::size_t i = n; i-- > 0;) {  // the last hunter varies fastest
      if (++labels[i] < kLabelCount) break;
      labels[i] = 0;
    }
  }
  return out;
}

std::string RuleTable::to_text() const {
  std::string s;
  for (const Rule& r : rules_) {
    for (std::size_t i = 0; i < r.terms.size(); ++i) {
      const Term& t = r.terms[i];
      if (i > 0) s += " and ";
      switch (t.kind) {
        case Term::Kind::all: s += "all "; break;
        case Term::Kind::any: s += "any "; break;
        case Term::Kind::none: s += "no "; break;
        case Term::Kind::hunter: s += std::to_string(t.hunter_id) + " is "; break;
      }
      s += to_string(t.label);
    }
    s += " -> ";
    s += to_string(r.output);
    s += '\n';
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// Decision

Stage choose_stage(const std::array<double, kStageCount>& strength, Stage previous,
                   double hunt_hold) {
  const auto hunt = static_cast<std::size_t>(Stage::hunt);
  if (previous == Stage::hunt && strength[hunt] > hunt_hold) return Stage::hunt;
  std::size_t best = 0;
  for (std::size_t k = 1; k < static_cast<std::size_t>(kStageCount); ++k) {
    if (strength[k] >= strength[best]) best = k;  // >=: ties go to the later stage
  }
  return static_cast<Stage>(best);
}

}  // namespace corral::decision
