// SPDX-License-Identifier: Apache-2.0
/// @file fuzzy.h
/// corral's own small fuzzy inference engine (docs/MODEL.md §3, paper Eq 8):
/// trapezoidal sets, min for "and", max over the rules of an output, explicit and
/// quantified rules, hysteresis, and a per-tick explanation. Pure: no DDS, no YAML.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "corral/common/scenario.h"

namespace corral::decision {

/// The stages, in the order ties are broken (a later stage wins a tie).
enum class Stage { search = 0, approach = 1, hunt = 2 };
inline constexpr int kStageCount = 3;
const char* to_string(Stage s);

/// Fuzzy set labels of the input L_im.
enum class Label { S = 0, M = 1, L = 2 };
inline constexpr int kLabelCount = 3;
const char* to_string(Label l);

/// trap(a, b, c, d): rising on [a, b], 1 on [b, c], falling on [c, d]; defined (never
/// NaN) for x = +inf and for infinite c, d; a == b (or c == d) is a vertical edge.
/// Edges take the limit where the formula is 0/0 or inf/inf: x = +inf is 1 iff d = +inf
/// (a falling edge with d = +inf is flat, so it stays 1), a = -inf makes the rising edge 1.
/// @pre a <= b <= c <= d. A NaN x belongs to no set (0), so a NaN never propagates.
double trapezoid(const FuzzySet& set, double x);

/// Memberships of one hunter's distance to the target, indexed by Label.
using Memberships = std::array<double, kLabelCount>;
Memberships fuzzify(const DecisionSpec& spec, double distance_m);
/// The same into `out` (the decision fills its per-hunter list in place).
void fuzzify(const DecisionSpec& spec, double distance_m, Memberships& out);

/// A rule-file error with its 1-based line and column in the rule text.
struct RuleError : std::runtime_error {
  int line;
  int column;
  RuleError(int line_, int column_, const std::string& what)
      : std::runtime_error(what), line(line_), column(column_) {}
};

/// One term of a rule's antecedent.
struct Term {
  enum class Kind { hunter, all, any, none } kind = Kind::hunter;
  int hunter_id = 0;  ///< Kind::hunter only
  Label label = Label::S;
};

struct Rule {
  std::vector<Term> terms;  ///< conjunction ("and")
  Stage output = Stage::search;
  int line = 0;  ///< where it was written (for explanations)
};

/// Equality of meaning as written: kinds, labels, hunter ids (for Kind::hunter only) and
/// outputs. `Rule::line` is where a rule was written, not what it says, so it is ignored.
bool operator==(const Term& a, const Term& b);
bool operator==(const Rule& a, const Rule& b);
inline bool operator!=(const Term& a, const Term& b) {
  return !(a == b);
}
inline bool operator!=(const Rule& a, const Rule& b) {
  return !(a == b);
}

/// Strengths of the three outputs and, for each, the index of the rule that gave it
/// (-1 when no rule has that output).
struct Evaluation {
  std::array<double, kStageCount> strength{0, 0, 0};
  std::array<int, kStageCount> strongest_rule{-1, -1, -1};
  std::vector<double> rule_strength;  ///< per rule, in table order
};

/// A rule table. Text format, one rule per line ('#' starts a comment):
///   all L -> search
///   any S -> hunt
///   no S and any M -> approach
///   1 is S and 2 is M and 3 is L and 4 is L -> approach      (explicit, by hunter id)
/// Grammar: rule := term ("and" term)* "->" output; term := ("all" | "any" | "no") label
/// | id "is" label; label := S | M | L; output := search | approach | hunt. Keywords are
/// case-sensitive; blank lines and comments are skipped; "->" needs no spaces around it;
/// a tab counts as one column. A hunter may be named once per rule; contradictory rules
/// ("all S and no S") are legal and have strength 0.
class RuleTable {
 public:
  /// Parses and checks the text: known words, labels and outputs, hunter ids among
  /// `hunter_ids`. @throws RuleError naming line and column.
  static RuleTable parse(const std::string& text, const std::vector<int>& hunter_ids);

  /// Evaluates over the given hunters (ids in id order, with their memberships). A
  /// quantified rule means its expansion into explicit rules over exactly these hunters
  /// and is evaluated in closed form; an explicit term on a hunter not in `ids` is
  /// dropped (the rule is read over the hunters present).
  ///
  /// Closed form: each rule becomes a set of allowed labels per hunter (from `all`, `no`
  /// and explicit terms) plus the labels some hunter must take (`any`); a DP over the
  /// hunters with a mask of the `any` labels met so far gives the max over the admitted
  /// assignments of the min of their memberships, O(n * 3 * 2^3) per rule. It uses only
  /// min and max, so it equals the explicit expansion's value bit for bit. A rule that
  /// admits no assignment has strength 0; with no hunters at all the one (empty)
  /// assignment has strength 1, so `all L` is then fully true and `any X` false.
  /// @throws std::invalid_argument if ids and mu differ in size or ids repeat.
  Evaluation evaluate(const std::vector<int>& ids, const std::vector<Memberships>& mu) const;
  /// The same into `out`, reusing its storage (the decision's per-tick call allocates
  /// nothing once the set of hunters is steady).
  void evaluate(const std::vector<int>& ids, const std::vector<Memberships>& mu,
                Evaluation& out) const;

  /// The explicit expansion over `ids`: for every label assignment (in lexicographic
  /// order, the first id most significant, S < M < L) and every rule covering it (in
  /// table order), one explicit rule naming all of `ids`, with that rule's output and
  /// line. So at most 3^n rules per rule; an assignment covered by several rules appears
  /// once per rule (duplicates kept, which max ignores).
  /// @throws std::invalid_argument if ids is empty, repeats an id or has more than
  /// kMaxExpandHunters hunters.
  RuleTable expand(const std::vector<int>& ids) const;
  static constexpr int kMaxExpandHunters = 12;  ///< 3^12 = 531441 assignments

  /// Canonical text form, one rule per line, no comments (parse(to_text()) == *this).
  std::string to_text() const;

  const std::vector<Rule>& rules() const { return rules_; }

  bool operator==(const RuleTable& o) const { return rules_ == o.rules_; }
  bool operator!=(const RuleTable& o) const { return !(*this == o); }

  /// A rule read over a given list of hunters: the labels each hunter may take and the
  /// labels that at least one hunter must take (the closed form's input).
  struct Constraint {
    std::vector<unsigned> allowed;  ///< per hunter (index into ids), mask of labels
    unsigned required = 0;          ///< mask of labels from `any` terms
  };
  /// A constraint as the closed form's steps: per hunter its admitted labels, in label
  /// order, each with the bit of the `any` label it meets (0 if none); 2^(any labels)
  /// states.
  struct Program {
    unsigned states = 1;
    std::vector<unsigned char> count;  ///< per hunter: admitted labels
    std::vector<std::array<std::pair<unsigned char, unsigned char>, kLabelCount>> steps;
  };

 private:
  std::vector<Rule> rules_;
  // The rules read over the ids of the last evaluate() call: the decision evaluates over
  // the same live hunters tick after tick.
  mutable std::vector<int> cached_ids_;
  mutable std::vector<Constraint> cached_;
  mutable std::vector<Program> programs_;  // cached_, compiled
  // The last evaluation over cached_ids_: the decision's memberships are often the same
  // bits tick after tick (every hunter far, or every hunter near its slot), and the result
  // is a pure function of (ids, memberships), so a repeat is answered from here.
  mutable std::vector<Memberships> memo_mu_;
  mutable Evaluation memo_;
  mutable bool memo_valid_ = false;
};

/// The stage from the strengths: the strongest output, ties to the later stage, except
/// that `previous == hunt` stays hunt while its strength exceeds `hunt_hold` (strictly).
Stage choose_stage(const std::array<double, kStageCount>& strength, Stage previous,
                   double hunt_hold);

/// The compiled-in default rule table (the text of decision/rules/default.rules).
const std::string& default_rules_text();

}  // namespace corral::decision
