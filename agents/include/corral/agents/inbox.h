// SPDX-License-Identifier: Apache-2.0
/// @file inbox.h
/// A receiver's samples in flight (hunting-model.md section 2 "Delivery rule"): each is
/// posted with the tick from which it may be used, and handed over once due.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "corral/common/messages.h"

namespace corral::agents {

class Inbox {
 public:
  void post(std::int64_t due_tick, const SharedState& s) { q_.emplace_back(due_tick, s); }

  /// Hands every sample due by tick k to `sink(const SharedState&)`, in posting order.
  template <class Sink>
  void deliver(std::int64_t k, Sink&& sink) {
    std::size_t keep = 0;
    for (std::size_t i = 0; i < q_.size(); ++i) {
      if (q_[i].first <= k)
        sink(q_[i].second);
      else
        q_[keep++] = std::move(q_[i]);
    }
    q_.resize(keep);
  }

  /// Drops every sample of a sender (it was killed: receivers forget its samples).
  void forget(int sender) {
    q_.erase(std::remove_if(q_.begin(), q_.end(), [&](const auto& e) { return e.second.id == sender; }),
             q_.end());
  }
  void clear() { q_.clear(); }
  std::size_t size() const { return q_.size(); }

 private:
  std::vector<std::pair<std::int64_t, SharedState>> q_;
};

}  // namespace corral::agents
