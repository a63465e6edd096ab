// SPDX-License-Identifier: Apache-2.0
/// @file link.h
/// The decision with its end of the hunters -> decision link (docs/MODEL.md §2: no loss,
/// delay d_dec; §8 step 3): which shared states tick k waits for, kill forgetting, and the
/// hand-over to Decision (which applies the delay). The one implementation: the oracle and
/// `corral decision` both call it. Pure: no DDS, no clock.
///
/// A tick k: apply(e, k) for each event of k, expect(k), then (lockstep) wait until
/// complete(k), then step(k, live). States are offered as they arrive, in send order per
/// hunter (DDS reliable, one writer per hunter); the oracle offers each right after the
/// hunter's step.
#pragma once

#include <cstdint>
#include <vector>

#include "corral/common/id_index.h"
#include "corral/common/messages.h"
#include "corral/common/scenario.h"
#include "corral/decision/decision.h"

namespace corral::decision {

class Link {
 public:
  explicit Link(const Scenario& s);

  Decision& decision() { return dec_; }
  const Decision& decision() const { return dec_; }
  std::int64_t delay_ticks() const { return dec_.delay_ticks(); }

  /// One event of tick t, applied after Topology::apply: a kill makes the decision forget
  /// that hunter (its states held, and those sent before t that arrive later) and no longer
  /// wait for it; a revive makes it wait for the hunter's states from t on.
  void apply(const EventSpec& e, std::int64_t t);
  /// Tick t, after its events: each live hunter will send its state of t.
  void expect(std::int64_t t) { expected_to_ = t; }
  /// A hunter's state as sent. False, and dropped, when it is not a hunter of the
  /// scenario, was sent before that hunter's last kill, or is not newer than the last
  /// state offered by it (a repeat).
  bool offer(const SharedState& st);

  /// True when every expected state sent at or before k - d_dec is here.
  bool complete(std::int64_t k) const;
  /// f(hunter, send_tick) for the first missing state of each hunter tick k waits for.
  template <class F>
  void for_each_missing(std::int64_t k, F&& f) const {
    for (std::size_t h = 0; h < ids_.size(); ++h)
      if (const std::int64_t t = first_missing(h, k); t >= 0) f(ids_[h], t);
  }

  /// §8 step 3 at tick k.
  const DecisionOutput& step(std::int64_t k, const std::vector<int>& live_ids) {
    return dec_.step(k, live_ids);
  }
  const DecisionOutput& last() const { return dec_.last(); }
  long dropped() const { return dropped_; }

 private:
  int slot(int id) const { return index_of_.find(id); }
  /// The first state tick k waits for from hunter slot h and does not have, or -1.
  std::int64_t first_missing(std::size_t h, std::int64_t k) const;

  Decision dec_;
  std::vector<int> ids_;  // id order
  IdIndex index_of_;      // id -> slot
  struct Track {
    bool live = true;
    std::int64_t first = 0;              // first tick expected in its current live period
    std::int64_t got = -1;               // newest tick offered
    std::int64_t forgotten_before = -1;  // tick of its last kill
  };
  std::vector<Track> track_;
  std::int64_t expected_to_ = -1;  // the last tick expect() ran for
  long dropped_ = 0;
};

}  // namespace corral::decision
