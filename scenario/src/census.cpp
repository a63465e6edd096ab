// SPDX-License-Identifier: Apache-2.0
#include "census.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <sstream>
#include <vector>

#include "text.h"

namespace corral::scenario {
namespace {

/// Thrown out of the parser by the handler at the first node beyond a limit.
struct Refused {
  YAML::Mark mark;
  std::string why;
};

/// Counts the nodes of one document (aliases expanded), tracks the depth and the length
/// of the top-level `hunters` sequence, and notes its first node.
class Counter : public YAML::EventHandler {
 public:
  Counter(const CensusLimits& limits, std::size_t& nodes) : limits_(limits), nodes_(nodes) {}

  YAML::Mark first;
  int events = 0;
  bool lone_null() const { return events == 1 && first_null_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override {
    node(m, 1, true);
    sized(a, 1);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    // An alias stands for its anchor's whole subtree: what a reader of the tree visits.
    node(m, a < sizes_.size() && sizes_[a] > 0 ? sizes_[a] : 1, false);
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                const std::string& value) override {
    node(m, 1, false);
    sized(a, 1);
    last_scalar_ = value;
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    open(m, a, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    open(m, a, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool map;
    bool hunters;           // the top-level `hunters` sequence
    bool next_is_key;       // map: the next node is a key
    std::size_t start;      // nodes_ before this collection
    YAML::anchor_t anchor;  // 0: none
    std::size_t entries;    // sequence entries so far
    std::string key;        // map: the last key read (a scalar)
  };

  void node(const YAML::Mark& m, std::size_t weight, bool null) {
    if (events++ == 0) {
      first = m;
      first_null_ = null;
    }
    if (!stack_.empty()) {
      Frame& f = stack_.back();
      if (f.map) {
        f.next_is_key = !f.next_is_key;
      } else if (++f.entries > limits_.max_hunters && f.hunters) {
        throw Refused{m, "hunters: more than " + std::to_string(limits_.max_hunters) +
                             " hunters (the most a scenario may hold)"};
      }
    }
    nodes_ += weight;
    if (nodes_ > limits_.max_nodes) {
      throw Refused{m, "more than " + std::to_string(limits_.max_nodes) +
                           " YAML nodes (aliases counted as what they stand for); a scenario "
                           "needs far fewer"};
    }
  }

  void open(const YAML::Mark& m, YAML::anchor_t a, bool map) {
    // Is this the value of the top-level key `hunters`? (The key scalar came just
    // before, in the top-level mapping, which is then waiting for the value.)
    const bool hunters = !map && stack_.size() == 1 && stack_[0].map && !stack_[0].next_is_key &&
                         last_scalar_ == "hunters";
    node(m, 1, false);
    if (stack_.size() >= limits_.max_depth) {
      throw Refused{m, "nested deeper than " + std::to_string(limits_.max_depth) +
                           " mappings and sequences; a scenario needs 5"};
    }
    stack_.push_back(Frame{map, hunters, true, nodes_ - 1, a, 0, {}});
  }

  void close() {
    if (stack_.empty()) return;
    const Frame f = stack_.back();
    stack_.pop_back();
    sized(f.anchor, nodes_ - f.start);
    last_scalar_.clear();
  }

  void sized(YAML::anchor_t a, std::size_t n) {
    if (a == 0) return;
    if (a >= sizes_.size()) sizes_.resize(a + 1, 0);
    sizes_[a] = n;
  }

  const CensusLimits& limits_;
  std::size_t& nodes_;
  std::vector<Frame> stack_;
  std::vector<std::size_t> sizes_;  // anchor -> nodes of its subtree
  std::string last_scalar_;
  bool first_null_ = false;
};

}  // namespace

Census take_census(const std::string& text, const CensusLimits& limits) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  Census c;
  std::size_t nodes = 0;  // over all documents read
  std::optional<YAML::Mark> previous_null;
  constexpr std::size_t kEnough = 3;  // one, a second one, and the stuck check
  try {
    for (std::size_t n = 0; n < kEnough; ++n) {
      Counter doc(limits, nodes);
      if (!parser.HandleNextDocument(doc)) break;
      if (previous_null && doc.lone_null() && previous_null->pos == doc.first.pos) {
        const auto pos = static_cast<std::size_t>(std::max(doc.first.pos, 0));
        c.refused = doc.first;
        c.syntax = true;
        c.why = "unexpected " +
                (pos < text.size() ? text::quote(std::string(1, text[pos])) : "end of input");
        return c;
      }
      if (++c.documents == 2) c.second = doc.first;
      previous_null.reset();
      if (doc.lone_null()) previous_null = doc.first;
    }
  } catch (const Refused& r) {
    c.refused = r.mark;
    c.why = r.why;
    return c;
  }
  c.documents = std::min<std::size_t>(c.documents, 2);
  return c;
}

}  // namespace corral::scenario
