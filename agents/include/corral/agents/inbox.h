// SPDX-License-Identifier: Apache-2.0
/// @file inbox.h
/// A receiver's samples in flight (docs/MODEL.md §2 "Delivery rule"): each is
/// posted with the tick from which it may be used, and handed over once due.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "corral/common/messages.h"

namespace corral::agents {

class Inbox {
 public:
  void post(std::int64_t due_tick, const SharedState& s) { q_.emplace_back(due_tick, s); }

  /// Hands every sample due by tick k to `sink(const SharedState&)`, in posting order.
  /// The sink must not post to this inbox.
  template <class Sink>
  void deliver(std::int64_t k, Sink&& sink) {
    // The samples in flight start at head_. The first ones are usually the due ones (one
    // delay per edge), handed over by moving head_ past them; only a due sample behind
    // one that is not (jitter) makes the samples after it move down.
    const std::size_t n = q_.size();
    std::size_t i = head_;
    while (i < n && q_[i].first <= k) sink(q_[i++].second);
    head_ = i;
    std::size_t keep = i;
    for (; i < n; ++i) {
      if (q_[i].first <= k) {
        sink(q_[i].second);
      } else {
        if (keep != i) q_[keep] = std::move(q_[i]);
        ++keep;
      }
    }
    q_.resize(keep);
    if (head_ == q_.size()) {
      q_.clear();
      head_ = 0;
    } else if (head_ >= kCompactAt && 2 * head_ >= q_.size()) {
      q_.erase(q_.begin(), q_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
  }

  /// Drops every sample of a sender (it was killed: receivers forget its samples).
  void forget(int sender) {
    q_.erase(std::remove_if(q_.begin() + static_cast<std::ptrdiff_t>(head_), q_.end(),
                            [&](const auto& e) { return e.second.id == sender; }),
             q_.end());
  }
  void clear() {
    q_.clear();
    head_ = 0;
  }
  std::size_t size() const { return q_.size() - head_; }

 private:
  static constexpr std::size_t kCompactAt = 16;  // delivered samples kept before erasing them
  std::vector<std::pair<std::int64_t, SharedState>> q_;
  std::size_t head_ = 0;  // q_[0, head_) were delivered
};

}  // namespace corral::agents
