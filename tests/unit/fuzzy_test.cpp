// SPDX-License-Identifier: Apache-2.0
/// @file fuzzy_test.cpp
/// The fuzzy inference engine (docs/MODEL.md §3): trapezoids, the rule parser,
/// the explicit 81-rule table (exhaustively), the closed form against brute-force
/// expansion, hysteresis and ties.
///
/// Tolerances: the engine computes memberships with one subtraction and one division,
/// and everything after that with min and max only. min and max return one of their
/// operands, so the closed form and any expansion give the *same* double: EXPECT_EQ on
/// strengths is exact by construction, not luck. Hand values below are dyadic fractions
/// (0.25, 0.5, 0.75) of small integers, so they are exact too; the only non-dyadic input
/// (2.8) is checked to 1e-12 (a few ulp of 1).
#include "corral/decision/fuzzy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "corral/common/rng.h"

#ifndef CORRAL_SOURCE_DIR
#error "CORRAL_SOURCE_DIR must name the source tree (tests/CMakeLists.txt sets it)"
#endif

namespace corral::decision {
namespace {

const DecisionSpec
    kSpec{};  // S = trap(0, 0, 2, 3), M = trap(2, 3, 8, 10), L = trap(8, 10, inf, inf)

/// Distances where one default label has membership 1 and the other two 0.
constexpr double kCrisp[kLabelCount] = {1.0, 5.0, 20.0};

/// The overlaps and edges of the default sets, plus a crisp point of each.
const std::vector<double> kGrid = {0.0, 1.0, 2.0, 2.5, 3.0, 5.0, 8.0, 8.5, 9.0, 10.0, 20.0, kInf};

std::vector<int> ids_1_to(int n) {
  std::vector<int> ids;
  for (int i = 1; i <= n; ++i) ids.push_back(i);
  return ids;
}

std::vector<Memberships> fuzzify_all(const std::vector<double>& d) {
  std::vector<Memberships> mu;
  for (double x : d) mu.push_back(fuzzify(kSpec, x));
  return mu;
}

/// Brute-force reference, written from the definitions only (no closed form, no
/// expand()): a rule's strength is the max over every full label assignment it covers
/// of the min of the memberships; 0 when it covers none.
double brute_force_rule(const Rule& rule, const std::vector<int>& ids,
                        const std::vector<Memberships>& mu) {
  const std::size_t n = ids.size();
  std::size_t count = 1;
  for (std::size_t i = 0; i < n; ++i) count *= 3;
  double best = 0.0;
  for (std::size_t code = 0; code < count; ++code) {
    std::vector<int> a(n);
    std::size_t c = code;
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = static_cast<int>(c % 3);
      c /= 3;
    }
    bool covered = true;
    for (const Term& t : rule.terms) {
      const int x = static_cast<int>(t.label);
      bool ok = true;
      switch (t.kind) {
        case Term::Kind::all:
          for (int v : a) ok = ok && v == x;
          break;
        case Term::Kind::none:
          for (int v : a) ok = ok && v != x;
          break;
        case Term::Kind::any:
          ok = false;
          for (int v : a) ok = ok || v == x;
          break;
        case Term::Kind::hunter:
          for (std::size_t i = 0; i < n; ++i) {
            if (ids[i] == t.hunter_id) ok = a[i] == x;
          }
          break;
      }
      covered = covered && ok;
    }
    if (!covered) continue;
    double s = 1.0;
    for (std::size_t i = 0; i < n; ++i) s = std::min(s, mu[i][static_cast<std::size_t>(a[i])]);
    best = std::max(best, s);
  }
  return best;
}

std::array<double, kStageCount> brute_force(const RuleTable& t, const std::vector<int>& ids,
                                            const std::vector<Memberships>& mu) {
  std::array<double, kStageCount> s{0, 0, 0};
  for (const Rule& r : t.rules()) {
    auto& o = s[static_cast<std::size_t>(r.output)];
    o = std::max(o, brute_force_rule(r, ids, mu));
  }
  return s;
}

RuleTable default_table(const std::vector<int>& ids) {
  return RuleTable::parse(default_rules_text(), ids);
}

/// The default table's meaning on crisp labels: anyone S -> hunt; else anyone M ->
/// approach; else (all L) -> search.
Stage default_meaning(const std::vector<int>& labels) {
  bool s = false, m = false;
  for (int l : labels) {
    s = s || l == static_cast<int>(Label::S);
    m = m || l == static_cast<int>(Label::M);
  }
  return s ? Stage::hunt : m ? Stage::approach : Stage::search;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* const kExplicitPath = CORRAL_SOURCE_DIR "/decision/rules/explicit-4.rules";
const char* const kExplicitHeader =
    "# SPDX-License-Identifier: Apache-2.0\n"
    "# The default rule table (default.rules) expanded into explicit rules for hunters\n"
    "# 1..4: RuleTable::expand({1, 2, 3, 4}), one rule per label assignment, 3^4 = 81.\n"
    "# Generated; do not edit. tests/unit/fuzzy_test.cpp checks that this file equals the\n"
    "# expansion, so it cannot drift. To regenerate after changing default.rules:\n"
    "#   CORRAL_REGENERATE_RULES=1 fuzzy_test --gtest_filter='ExplicitTable.*'\n"
    "\n";

// =======================================================================================
// Trapezoids

TEST(Trapezoid, HandValuesOfTheDefaultSets) {
  // Given the default sets; When evaluated at edges and overlaps; Then the hand values
  // (exact: dyadic results of small integers).
  const struct {
    double x, s, m, l;
  } cases[] = {
      {-1.0, 0, 0, 0},  // below every set
      {0.0, 1, 0, 0},   // x == a == b: vertical edge, 1
      {1.0, 1, 0, 0},     {2.0, 1, 0, 0},       {2.5, 0.5, 0.5, 0}, {2.75, 0.25, 0.75, 0},
      {3.0, 0, 1, 0},     {5.0, 0, 1, 0},       {8.0, 0, 1, 0},     {8.5, 0, 0.75, 0.25},
      {9.0, 0, 0.5, 0.5}, {9.5, 0, 0.25, 0.75}, {10.0, 0, 0, 1},    {20.0, 0, 0, 1},
      {1e300, 0, 0, 1},   {kInf, 0, 0, 1},  // no estimate: far, never NaN
  };
  for (const auto& c : cases) {
    SCOPED_TRACE("x = " + std::to_string(c.x));
    EXPECT_EQ(trapezoid(kSpec.S, c.x), c.s);
    EXPECT_EQ(trapezoid(kSpec.M, c.x), c.m);
    EXPECT_EQ(trapezoid(kSpec.L, c.x), c.l);
    const Memberships mu = fuzzify(kSpec, c.x);
    EXPECT_EQ(mu[0], c.s);
    EXPECT_EQ(mu[1], c.m);
    EXPECT_EQ(mu[2], c.l);
  }
  // A non-dyadic point: 1e-12 allows a few ulp of rounding in (3 - 2.8) / 1.
  EXPECT_NEAR(trapezoid(kSpec.S, 2.8), 0.2, 1e-12);
  EXPECT_NEAR(trapezoid(kSpec.M, 2.8), 0.8, 1e-12);
}

TEST(Trapezoid, VerticalEdges) {
  // Given a rectangle trap(1, 1, 2, 2); Then both edges belong to the set.
  const FuzzySet box{1, 1, 2, 2};
  EXPECT_EQ(trapezoid(box, 1.0), 1.0);
  EXPECT_EQ(trapezoid(box, 2.0), 1.0);
  EXPECT_EQ(trapezoid(box, 1.5), 1.0);
  EXPECT_EQ(trapezoid(box, std::nextafter(1.0, 0.0)), 0.0);
  EXPECT_EQ(trapezoid(box, std::nextafter(2.0, 3.0)), 0.0);
  // Given a triangle trap(0, 1, 1, 2); Then its peak is 1 and its flanks linear.
  const FuzzySet tri{0, 1, 1, 2};
  EXPECT_EQ(trapezoid(tri, 1.0), 1.0);
  EXPECT_EQ(trapezoid(tri, 0.5), 0.5);
  EXPECT_EQ(trapezoid(tri, 1.5), 0.5);
  // Given a single point trap(3, 3, 3, 3); Then only that point is in it.
  const FuzzySet point{3, 3, 3, 3};
  EXPECT_EQ(trapezoid(point, 3.0), 1.0);
  EXPECT_EQ(trapezoid(point, 3.1), 0.0);
}

TEST(Trapezoid, InfinityIsDefinedNeverNaN) {
  // Given infinite c and/or d; When x = +inf; Then 1 iff d = +inf.
  EXPECT_EQ(trapezoid(FuzzySet{8, 10, kInf, kInf}, kInf), 1.0);  // flat to infinity
  EXPECT_EQ(trapezoid(FuzzySet{1, 2, 3, kInf}, kInf), 1.0);      // d = inf: slope 0
  EXPECT_EQ(trapezoid(FuzzySet{1, 2, 3, kInf}, 100.0), 1.0);
  EXPECT_EQ(trapezoid(FuzzySet{1, 2, 3, 4}, kInf), 0.0);
  EXPECT_EQ(trapezoid(FuzzySet{1, 2, kInf, kInf}, -kInf), 0.0);
  EXPECT_EQ(trapezoid(FuzzySet{1, kInf, kInf, kInf}, 5.0), 0.0);  // rising forever
  EXPECT_EQ(trapezoid(FuzzySet{1, kInf, kInf, kInf}, kInf), 1.0);
  // And a NaN distance belongs to no set rather than poisoning min/max.
  EXPECT_EQ(trapezoid(kSpec.L, std::nan("")), 0.0);
  // When swept over many x on sets with infinite ends; Then never NaN, always in [0, 1].
  const FuzzySet sets[] = {kSpec.S,
                           kSpec.M,
                           kSpec.L,
                           {1, 2, 3, kInf},
                           {1, kInf, kInf, kInf},
                           {0, 0, kInf, kInf},
                           {kInf, kInf, kInf, kInf}};
  const double xs[] = {-kInf, -1, 0, 0.5, 1, 2, 3, 9, 1e308, kInf};
  for (const FuzzySet& s : sets) {
    for (double x : xs) {
      const double m = trapezoid(s, x);
      EXPECT_FALSE(std::isnan(m));
      EXPECT_GE(m, 0.0);
      EXPECT_LE(m, 1.0);
    }
  }
}

// =======================================================================================
// Parsing

TEST(Parse, DefaultTable) {
  // Given the compiled-in default text; When parsed; Then the three rules of the spec.
  const RuleTable t = default_table({1, 2, 3, 4});
  ASSERT_EQ(t.rules().size(), 3u);
  using K = Term::Kind;
  EXPECT_EQ(t.rules()[0], (Rule{{{K::all, 0, Label::L}}, Stage::search, 0}));
  EXPECT_EQ(t.rules()[1], (Rule{{{K::any, 0, Label::S}}, Stage::hunt, 0}));
  EXPECT_EQ(t.rules()[2],
            (Rule{{{K::none, 0, Label::S}, {K::any, 0, Label::M}}, Stage::approach, 0}));
  // And each rule remembers its line (after the comment header), increasing.
  EXPECT_GT(t.rules()[0].line, 1);
  EXPECT_EQ(t.rules()[1].line, t.rules()[0].line + 1);
  EXPECT_EQ(t.rules()[2].line, t.rules()[0].line + 2);
  // And the default does not depend on the hunters (no explicit terms).
  EXPECT_EQ(default_table({}), t);
}

TEST(Parse, CommentsBlanksCrLfAndTightArrows) {
  // Given comments, blank lines, CRLF endings, tabs and "->" without spaces.
  const std::string text =
      "# header\r\n"
      "\r\n"
      "   \t\n"
      "2 is M and\t4 is L->approach   # trailing comment\r\n"
      "no L->search\n"
      "#only a comment";
  // When parsed for hunters 1..4; Then two rules with their lines.
  const RuleTable t = RuleTable::parse(text, {1, 2, 3, 4});
  ASSERT_EQ(t.rules().size(), 2u);
  EXPECT_EQ(t.rules()[0].line, 4);
  EXPECT_EQ(t.rules()[1].line, 5);
  EXPECT_EQ(t.to_text(), "2 is M and 4 is L -> approach\nno L -> search\n");
}

TEST(Parse, ToTextRoundTrips) {
  // Given a table using every kind of term; When printed and parsed again; Then equal.
  const std::string text =
      "all L -> search\nany S and 3 is M -> hunt\nno S and any M and 1 is L -> approach\n";
  const RuleTable t = RuleTable::parse(text, {1, 2, 3});
  EXPECT_EQ(t.to_text(), text);
  EXPECT_EQ(RuleTable::parse(t.to_text(), {1, 2, 3}), t);
  const RuleTable d = default_table({});
  EXPECT_EQ(RuleTable::parse(d.to_text(), {}), d);
}

struct BadRule {
  const char* text;
  int line, column;
  const char* message;  ///< a substring of what()
};

TEST(Parse, ErrorsNameLineAndColumn) {
  // Given malformed tables (hunters 1..4); When parsed; Then a RuleError at the offending
  // token's 1-based line and column with a clear message.
  const BadRule cases[] = {
      {"all X -> search", 1, 5, "unknown label 'X' (expected S, M or L)"},
      {"all L search", 1, 7, "expected '->'"},
      {"all L", 1, 6, "expected '->' or 'and' but reached the end of the line"},
      {"all L -> chase", 1, 10, "unknown output 'chase' (expected search, approach or hunt)"},
      {"all L -> search\n\n7 is S -> hunt", 3, 1, "hunter 7 does not exist (hunters: 1, 2, 3, 4)"},
      {"", 1, 1, "empty rule table"},
      {"# only\n\n# comments\n", 1, 1, "empty rule table"},
      {"1 is S and 2 is M and 2 is L -> hunt", 1, 23, "hunter 2 named twice in one rule"},
      {"1 S -> hunt", 1, 3, "expected 'is' after hunter 1 but found 'S'"},
      {"All L -> search", 1, 1, "unknown word 'All'"},
      {"all l -> search", 1, 5, "unknown label 'l'"},
      {"any S -> Hunt", 1, 10, "unknown output 'Hunt'"},
      {"-> hunt", 1, 1, "expected a term"},
      {"any S and -> hunt", 1, 11, "expected a term"},
      {"any S -> hunt search", 1, 15, "unexpected 'search' after the output"},
      {"any S ->", 1, 9, "expected an output (search, approach or hunt) but reached the end"},
      {"any -> hunt", 1, 5, "unknown label '->'"},
      {"any S -> hunt;", 1, 14, "unexpected character ';'"},
      {"any S or any M -> hunt", 1, 7, "expected '->' or 'and' but found 'or'"},
      {"99999999999 is S -> hunt", 1, 1, "hunter id '99999999999' is out of range"},
      {"0 is S -> hunt", 1, 1, "hunter 0 does not exist"},
      // A tab is one column; the end of a line is one past its last non-blank character.
      {"  any S -> hunt\n\tall L ->   \n", 2, 10, "expected an output"},
  };
  for (const BadRule& c : cases) {
    SCOPED_TRACE(std::string("text: ") + c.text);
    try {
      RuleTable::parse(c.text, {1, 2, 3, 4});
      ADD_FAILURE() << "no error";
    } catch (const RuleError& e) {
      EXPECT_EQ(e.line, c.line);
      EXPECT_EQ(e.column, c.column);
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  // And a table naming hunters when there are none says so.
  try {
    RuleTable::parse("1 is S -> hunt", {});
    ADD_FAILURE() << "no error";
  } catch (const RuleError& e) {
    EXPECT_NE(std::string(e.what()).find("(no hunters)"), std::string::npos) << e.what();
  }
}

// =======================================================================================
// The explicit 81-rule table

TEST(ExplicitTable, FileEqualsTheExpansionOfTheDefault) {
  // Given the default table; When expanded for hunters 1..4; Then the shipped
  // decision/rules/explicit-4.rules is exactly its header plus that text.
  const std::string expected =
      kExplicitHeader + default_table({1, 2, 3, 4}).expand({1, 2, 3, 4}).to_text();
  if (std::getenv("CORRAL_REGENERATE_RULES") != nullptr) {
    std::ofstream(kExplicitPath, std::ios::binary) << expected;
  }
  EXPECT_EQ(read_file(kExplicitPath), expected)
      << kExplicitPath << " is stale; regenerate it (see its header)";
  // And it parses back to the same table.
  EXPECT_EQ(RuleTable::parse(read_file(kExplicitPath), {1, 2, 3, 4}),
            default_table({1, 2, 3, 4}).expand({1, 2, 3, 4}));
}

TEST(ExplicitTable, HasEveryAssignmentOnce) {
  // Given the expansion of the (disjoint) default table; Then 81 rules, each naming all
  // four hunters in id order, each assignment exactly once, in odometer order.
  const RuleTable x = default_table({1, 2, 3, 4}).expand({1, 2, 3, 4});
  ASSERT_EQ(x.rules().size(), 81u);
  for (std::size_t r = 0; r < 81; ++r) {
    const Rule& rule = x.rules()[r];
    ASSERT_EQ(rule.terms.size(), 4u);
    std::size_t code = 0;
    std::vector<int> labels;
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(rule.terms[i].kind, Term::Kind::hunter);
      EXPECT_EQ(rule.terms[i].hunter_id, i + 1);
      code = code * 3 + static_cast<std::size_t>(rule.terms[i].label);
      labels.push_back(static_cast<int>(rule.terms[i].label));
    }
    EXPECT_EQ(code, r);
    EXPECT_EQ(rule.output, default_meaning(labels));
  }
  EXPECT_EQ(x.rules().front().line, default_table({}).rules()[1].line);  // SSSS from any S
}

TEST(ExplicitTable, ExhaustiveCrispInputsChooseTheDefaultMeaning) {
  // Given every one of the 81 label assignments of hunters 1..4, as crisp distances (a
  // distance where that label is 1 and the others 0); When the default table and the
  // shipped explicit file are evaluated; Then both choose the stage the default rules
  // mean, with strength exactly 1 for it and 0 for the others, whatever the previous
  // stage (hysteresis cannot hold hunt at strength 0).
  const std::vector<int> ids = {1, 2, 3, 4};
  const RuleTable quantified = default_table(ids);
  const RuleTable shipped = RuleTable::parse(read_file(kExplicitPath), ids);
  ASSERT_EQ(shipped.rules().size(), 81u);
  int count = 0;
  for (int code = 0; code < 81; ++code) {
    std::vector<int> labels(4);
    std::vector<double> d(4);
    for (int i = 3, c = code; i >= 0; --i, c /= 3) {
      labels[static_cast<std::size_t>(i)] = c % 3;
      d[static_cast<std::size_t>(i)] = kCrisp[c % 3];
    }
    SCOPED_TRACE("assignment " + std::to_string(code));
    const Stage want = default_meaning(labels);
    const auto mu = fuzzify_all(d);
    for (const RuleTable* t : {&quantified, &shipped}) {
      const Evaluation e = t->evaluate(ids, mu);
      for (int k = 0; k < kStageCount; ++k) {
        EXPECT_EQ(e.strength[static_cast<std::size_t>(k)], k == static_cast<int>(want) ? 1.0 : 0.0);
      }
      for (Stage prev : {Stage::search, Stage::approach, Stage::hunt}) {
        EXPECT_EQ(choose_stage(e.strength, prev, kSpec.hunt_hold), want);
      }
    }
    // And in the explicit table the explaining rule is the assignment's own row.
    EXPECT_EQ(shipped.evaluate(ids, mu).strongest_rule[static_cast<std::size_t>(want)], code);
    ++count;
  }
  EXPECT_EQ(count, 81);
}

// =======================================================================================
// Closed form == expansion

void expect_same_strengths(const RuleTable& quantified, const RuleTable& expanded,
                           const std::vector<int>& ids, const std::vector<double>& d) {
  const auto mu = fuzzify_all(d);
  const Evaluation q = quantified.evaluate(ids, mu);
  const Evaluation x = expanded.evaluate(ids, mu);
  const auto ref = brute_force(quantified, ids, mu);
  for (std::size_t k = 0; k < static_cast<std::size_t>(kStageCount); ++k) {
    // Exact: min/max only (see the file comment).
    EXPECT_EQ(q.strength[k], x.strength[k]);
    EXPECT_EQ(q.strength[k], ref[k]);
  }
  for (std::size_t r = 0; r < quantified.rules().size(); ++r) {
    EXPECT_EQ(q.rule_strength[r], brute_force_rule(quantified.rules()[r], ids, mu));
  }
}

TEST(ClosedForm, DefaultEqualsItsExpansionOnTheWholeGrid) {
  // Given n = 3 and 4 hunters; When every tuple of grid distances (edges, overlaps, 0,
  // inf) is evaluated; Then the quantified table, its explicit expansion and a brute
  // force enumeration agree bit for bit.
  for (int n : {3, 4}) {
    const auto ids = ids_1_to(n);
    const RuleTable q = default_table(ids);
    const RuleTable x = q.expand(ids);
    std::vector<std::size_t> idx(static_cast<std::size_t>(n), 0);
    for (;;) {
      std::vector<double> d;
      for (std::size_t i : idx) d.push_back(kGrid[i]);
      expect_same_strengths(q, x, ids, d);
      if (::testing::Test::HasFailure()) return;  // one failing tuple is enough to read
      std::size_t i = 0;
      while (i < idx.size() && ++idx[i] == kGrid.size()) idx[i++] = 0;
      if (i == idx.size()) break;
    }
  }
}

TEST(ClosedForm, DefaultEqualsItsExpansionOnSampledDistances) {
  // Given n = 3..6 hunters (ids not contiguous for 5 and 6); When distances are drawn
  // (seeded) half from the grid and half uniformly in [0, 12) m; Then bit-equal strengths.
  for (int n : {3, 4, 5, 6}) {
    std::vector<int> ids = ids_1_to(n);
    if (n >= 5)
      ids = n == 5 ? std::vector<int>{2, 3, 7, 8, 11} : std::vector<int>{1, 4, 5, 6, 9, 12};
    const RuleTable q = default_table(ids);
    const RuleTable x = q.expand(ids);
    EXPECT_EQ(x.rules().size(), static_cast<std::size_t>(std::pow(3, n)));
    for (int sample = 0; sample < 1500; ++sample) {
      std::vector<double> d;
      for (int i = 0; i < n; ++i) {
        rng::Key key(20240601, "fuzzy test");
        key.with(n).with(sample).with(i);
        const double u = rng::uniform(key);
        const double v = rng::uniform(key.with(1));
        d.push_back(v < 0.5 ? kGrid[static_cast<std::size_t>(u * kGrid.size())] : 12.0 * u);
      }
      expect_same_strengths(q, x, ids, d);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(ClosedForm, ArbitraryRulesEqualTheirExpansion) {
  // Given seeded random tables mixing all, any, no and explicit terms (also
  // contradictory ones), over 1..5 hunters, with arbitrary memberships in [0, 1];
  // Then closed form == brute force == evaluate(expand), per rule and per output.
  const std::vector<int> all_ids = {1, 2, 3, 4, 5};
  auto draw = [](int a, int b, int c) {
    return rng::uniform(rng::Key(7, "fuzzy rules").with(a).with(b).with(c));
  };
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(draw(trial, 0, 0) * 5);
    const std::vector<int> ids(all_ids.begin(), all_ids.begin() + n);
    std::string text;
    const int rules = 1 + static_cast<int>(draw(trial, 1, 0) * 4);
    for (int r = 0; r < rules; ++r) {
      const int terms = 1 + static_cast<int>(draw(trial, 2, r) * 4);
      std::vector<int> named;
      for (int k = 0; k < terms; ++k) {
        const int kind = static_cast<int>(draw(trial, 3, r * 10 + k) * 4);
        const std::string l(1, "SML"[static_cast<int>(draw(trial, 4, r * 10 + k) * 3)]);
        std::string term;
        if (kind == 0) term = "all " + l;
        if (kind == 1) term = "any " + l;
        if (kind == 2) term = "no " + l;
        if (kind == 3) {
          // Ids among all five, so some are absent when n < 5 (the term is dropped).
          const int id = 1 + static_cast<int>(draw(trial, 5, r * 10 + k) * 5);
          if (std::find(named.begin(), named.end(), id) != named.end()) continue;
          named.push_back(id);
          term = std::to_string(id) + " is " + l;
        }
        if (!text.empty() && text.back() != '\n') text += " and ";
        text += term;
      }
      const char* outputs[] = {"search", "approach", "hunt"};
      text += std::string(" -> ") + outputs[static_cast<int>(draw(trial, 6, r) * 3)] + "\n";
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + ", n = " + std::to_string(n) + ":\n" + text);
    const RuleTable t = RuleTable::parse(text, all_ids);
    const RuleTable x = t.expand(ids);
    std::vector<Memberships> mu(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < 3; ++l) {
        // Quantised to eighths so that ties between memberships are common.
        mu[static_cast<std::size_t>(i)][static_cast<std::size_t>(l)] =
            std::floor(draw(trial, 7, i * 3 + l) * 9.0) / 8.0;
      }
    }
    const Evaluation e = t.evaluate(ids, mu);
    const Evaluation ex = x.evaluate(ids, mu);
    const auto ref = brute_force(t, ids, mu);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(e.strength[k], ref[k]);
      EXPECT_EQ(e.strength[k], ex.strength[k]);
    }
    for (std::size_t r = 0; r < t.rules().size(); ++r) {
      EXPECT_EQ(e.rule_strength[r], brute_force_rule(t.rules()[r], ids, mu));
    }
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(ClosedForm, AnyIsNotJustTheMaxMembership) {
  // Given hunters at 1.0 (S = 1), 2.5 (S = M = 0.5), 9 (M = L = 0.5) and 20 (L = 1):
  // every explicit rule must give each hunter a label, and hunters 2 and 3 are at most
  // 0.5 in any label. When evaluated; Then `any S` is 0.5, not max_i S(i) = 1.
  const std::vector<int> ids = {1, 2, 3, 4};
  const Evaluation e = default_table(ids).evaluate(ids, fuzzify_all({1.0, 2.5, 9.0, 20.0}));
  EXPECT_EQ(e.strength[static_cast<std::size_t>(Stage::hunt)], 0.5);
  EXPECT_EQ(e.strength[static_cast<std::size_t>(Stage::approach)], 0.0);  // hunter 1 is S
  EXPECT_EQ(e.strength[static_cast<std::size_t>(Stage::search)], 0.0);
}

TEST(ClosedForm, ExplicitTermsOnAbsentHuntersAreDropped) {
  // Given "1 is S and 5 is M -> hunt" for hunters 1..5; When only 1..3 are present;
  // Then it is read as "1 is S -> hunt" over 1..3.
  const std::vector<int> five = ids_1_to(5), three = ids_1_to(3);
  const RuleTable t = RuleTable::parse("1 is S and 5 is M -> hunt\n", five);
  const RuleTable u = RuleTable::parse("1 is S -> hunt\n", five);
  const auto mu = fuzzify_all({2.75, 9.0, 8.5});
  EXPECT_EQ(t.evaluate(three, mu).strength, u.evaluate(three, mu).strength);
  EXPECT_EQ(t.expand(three), u.expand(three));
  // hunter 1: S = 0.25; hunters 2, 3 may take any label (best 0.5, 0.75): 0.25.
  EXPECT_EQ(t.evaluate(three, mu).strength[static_cast<std::size_t>(Stage::hunt)], 0.25);
}

TEST(ClosedForm, NoHunters) {
  // Given no live hunters; Then the single empty assignment: `all L` holds (1), `any`
  // cannot (0), so the team searches.
  const Evaluation e = default_table({}).evaluate({}, {});
  EXPECT_EQ(e.strength, (std::array<double, 3>{1.0, 0.0, 0.0}));
  EXPECT_EQ(choose_stage(e.strength, Stage::hunt, kSpec.hunt_hold), Stage::search);
}

TEST(ClosedForm, BadArgumentsThrow) {
  const RuleTable t = default_table({1, 2});
  EXPECT_THROW(t.evaluate({1, 2}, fuzzify_all({1.0})), std::invalid_argument);
  EXPECT_THROW(t.evaluate({1, 1}, fuzzify_all({1.0, 2.0})), std::invalid_argument);
  EXPECT_THROW(t.expand({}), std::invalid_argument);
  EXPECT_THROW(t.expand({3, 3}), std::invalid_argument);
  EXPECT_THROW(t.expand(ids_1_to(RuleTable::kMaxExpandHunters + 1)), std::invalid_argument);
}

// =======================================================================================
// A hand-computed example, explanation, ties and hysteresis

TEST(Evaluate, HandComputedPartialMemberships) {
  // Given hunters 1..4 at 2.75, 9.5, 8.5 and 20 m:
  //   1: S 0.25 M 0.75 L 0      2: S 0 M 0.25 L 0.75
  //   3: S 0 M 0.75 L 0.25      4: S 0 M 0    L 1
  // Then by hand (best label per other hunter: 0.75, 0.75, 0.75, 1):
  //   all L          = min(0, 0.75, 0.25, 1)                      = 0
  //   any S          = only hunter 1: min(0.25, 0.75, 0.75, 1)    = 0.25
  //   no S and any M = 1 M, 2 L, 3 M, 4 L: min(0.75, 0.75, 0.75, 1) = 0.75
  const std::vector<int> ids = {1, 2, 3, 4};
  const RuleTable t = default_table(ids);
  const Evaluation e = t.evaluate(ids, fuzzify_all({2.75, 9.5, 8.5, 20.0}));
  EXPECT_EQ(e.rule_strength, (std::vector<double>{0.0, 0.25, 0.75}));
  EXPECT_EQ(e.strength, (std::array<double, 3>{0.0, 0.75, 0.25}));
  EXPECT_EQ(e.strongest_rule, (std::array<int, 3>{0, 2, 1}));
  // When choosing from search; Then approach. From hunt; Then hunt holds (0.25 > 0.2).
  EXPECT_EQ(choose_stage(e.strength, Stage::search, kSpec.hunt_hold), Stage::approach);
  EXPECT_EQ(choose_stage(e.strength, Stage::hunt, kSpec.hunt_hold), Stage::hunt);

  // And the explicit expansion explains the same strengths by one row each.
  const RuleTable x = t.expand(ids);
  const Evaluation ex = x.evaluate(ids, fuzzify_all({2.75, 9.5, 8.5, 20.0}));
  EXPECT_EQ(ex.strength, e.strength);
  const Rule& why = x.rules()[static_cast<std::size_t>(ex.strongest_rule[1])];
  EXPECT_EQ(
      why, RuleTable::parse("1 is M and 2 is L and 3 is M and 4 is L -> approach", ids).rules()[0]);
}

TEST(Evaluate, StrongestRuleExplanation) {
  // Given two rules for hunt and none for approach; Then approach has no explaining rule
  // (-1, strength 0) and a tie between rules is explained by the first.
  const std::vector<int> ids = {1, 2};
  const RuleTable t = RuleTable::parse("1 is S -> hunt\n2 is S -> hunt\nall L -> search\n", ids);
  const Evaluation e = t.evaluate(ids, fuzzify_all({2.5, 2.5}));
  EXPECT_EQ(e.rule_strength, (std::vector<double>{0.5, 0.5, 0.0}));
  EXPECT_EQ(e.strongest_rule, (std::array<int, 3>{2, -1, 0}));
  EXPECT_EQ(e.strength, (std::array<double, 3>{0.0, 0.0, 0.5}));
  // Given hunter 2 closer (1.0 m) and hunter 1 at 2.75 m (S 0.25, best label M 0.75);
  // Then "2 is S" is min(0.75, 1) = 0.75 and explains hunt, "1 is S" only 0.25.
  const Evaluation f = t.evaluate(ids, fuzzify_all({2.75, 1.0}));
  EXPECT_EQ(f.rule_strength, (std::vector<double>{0.25, 0.75, 0.0}));
  EXPECT_EQ(f.strongest_rule[2], 1);
}

TEST(ChooseStage, TiesGoToTheLaterStage) {
  // Given equal strengths; Then hunt beats approach beats search.
  EXPECT_EQ(choose_stage({0.5, 0.5, 0.0}, Stage::search, 0.2), Stage::approach);
  EXPECT_EQ(choose_stage({0.5, 0.5, 0.5}, Stage::search, 0.2), Stage::hunt);
  EXPECT_EQ(choose_stage({0.7, 0.3, 0.7}, Stage::search, 0.2), Stage::hunt);
  EXPECT_EQ(choose_stage({0.0, 0.0, 0.0}, Stage::search, 0.2), Stage::hunt);
  EXPECT_EQ(choose_stage({0.6, 0.5, 0.4}, Stage::approach, 0.2), Stage::search);
  // And from the rules: a hunter at 2.5 m (S = M = 0.5), the others far: hunt and
  // approach are both 0.5, so hunt.
  const std::vector<int> ids = {1, 2, 3, 4};
  const Evaluation e = default_table(ids).evaluate(ids, fuzzify_all({2.5, 20, 20, kInf}));
  EXPECT_EQ(e.strength, (std::array<double, 3>{0.0, 0.5, 0.5}));
  EXPECT_EQ(choose_stage(e.strength, Stage::search, kSpec.hunt_hold), Stage::hunt);
}

TEST(ChooseStage, Hysteresis) {
  // Given the previous stage hunt; Then hunt holds while its strength exceeds the hold,
  // even against a stronger output...
  EXPECT_EQ(choose_stage({0.0, 0.9, 0.3}, Stage::hunt, 0.2), Stage::hunt);
  EXPECT_EQ(choose_stage({0.9, 0.0, 0.21}, Stage::hunt, 0.2), Stage::hunt);
  // ...and not at or below it (strictly "exceeds").
  EXPECT_EQ(choose_stage({0.0, 0.9, 0.2}, Stage::hunt, 0.2), Stage::approach);
  EXPECT_EQ(choose_stage({0.9, 0.0, 0.1}, Stage::hunt, 0.2), Stage::search);
  // Given any other previous stage; Then no hold.
  EXPECT_EQ(choose_stage({0.0, 0.9, 0.3}, Stage::approach, 0.2), Stage::approach);
  EXPECT_EQ(choose_stage({0.0, 0.9, 0.3}, Stage::search, 0.2), Stage::approach);
  // Given hold 1 (no hysteresis possible) and hold 0 (hunt until fully false).
  EXPECT_EQ(choose_stage({0.0, 0.9, 1.0}, Stage::hunt, 1.0), Stage::hunt);  // strongest anyway
  EXPECT_EQ(choose_stage({0.0, 1.0, 0.9}, Stage::hunt, 1.0), Stage::approach);
  EXPECT_EQ(choose_stage({0.0, 1.0, 0.01}, Stage::hunt, 0.0), Stage::hunt);
  EXPECT_EQ(choose_stage({0.0, 1.0, 0.0}, Stage::hunt, 0.0), Stage::approach);
}

TEST(ChooseStage, HysteresisOverATrajectory) {
  // Given a lone hunter of four drifting away from the target while the others are far;
  // When each tick chooses from the previous; Then it enters hunt at S > approach, holds
  // hunt past the crossing (2.5 m) while S > 0.2, i.e. until 2.8 m, then approaches.
  const std::vector<int> ids = {1, 2, 3, 4};
  const RuleTable t = default_table(ids);
  Stage stage = Stage::search;
  std::vector<std::pair<double, Stage>> trace;
  for (double d : {20.0, 5.0, 2.25, 2.5, 2.625, 2.75, 2.875, 3.0, 2.5}) {
    stage = choose_stage(t.evaluate(ids, fuzzify_all({d, 20, 20, 20})).strength, stage,
                         kSpec.hunt_hold);
    trace.emplace_back(d, stage);
  }
  const std::vector<std::pair<double, Stage>> want = {
      {20.0, Stage::search},    {5.0, Stage::approach},
      {2.25, Stage::hunt},      {2.5, Stage::hunt},
      {2.625, Stage::hunt},     {2.75, Stage::hunt},
      {2.875, Stage::approach}, {3.0, Stage::approach},
      {2.5, Stage::hunt},  // back at the crossing: the tie goes to hunt
  };
  EXPECT_EQ(trace, want);
}

TEST(Names, ToString) {
  EXPECT_STREQ(to_string(Stage::search), "search");
  EXPECT_STREQ(to_string(Stage::approach), "approach");
  EXPECT_STREQ(to_string(Stage::hunt), "hunt");
  EXPECT_STREQ(to_string(Label::S), "S");
  EXPECT_STREQ(to_string(Label::M), "M");
  EXPECT_STREQ(to_string(Label::L), "L");
}

}  // namespace
}  // namespace corral::decision
