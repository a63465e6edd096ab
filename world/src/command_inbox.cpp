// SPDX-License-Identifier: Apache-2.0
#include "corral/world/command_inbox.h"

namespace corral::world {

CommandInbox::CommandInbox(std::size_t vehicles, int max_missed)
    : max_missed_(max_missed),
      pending_(vehicles),
      last_(vehicles),
      now_(vehicles),
      missed_(vehicles, 0),
      gap_from_(vehicles, -1),
      gaps_(vehicles) {}

void CommandInbox::note_gap(std::size_t i, std::int64_t k, bool has_cmd) {
  if (!has_cmd && gap_from_[i] < 0) gap_from_[i] = k;
  if (has_cmd && gap_from_[i] >= 0) {
    if (k - gap_from_[i] > max_missed_) gaps_[i].push_back({gap_from_[i], k});
    gap_from_[i] = -1;
  }
}

const WheelCommand& CommandInbox::take(std::size_t i, std::int64_t k) {
  auto& q = pending_[i];
  const auto it = q.find(k);
  note_gap(i, k, it != q.end());
  WheelCommand& c = now_[i];
  if (it != q.end()) {
    c = it->second;
    last_[i] = c;
    missed_[i] = 0;
  } else {
    ++missing_;
    ++missing_at_[k];
    c = last_[i];
    c.tick = k;
    if (++missed_[i] > max_missed_) {
      c.v_r_mps = c.v_l_mps = 0.0;
      c.u = Vec2(0, 0);
      ++zeroed_;
    }
  }
  // Older commands still held came too late for their tick.
  for (auto p = q.begin(); p != q.end() && p->first <= k;) {
    if (p->first < k) ++late_;
    p = q.erase(p);
  }
  return c;
}

const WheelCommand& CommandInbox::stop(std::size_t i, std::int64_t k) {
  WheelCommand& c = now_[i];
  c = WheelCommand{};
  c.tick = k;
  c.id = last_[i].id;
  pending_[i].erase(pending_[i].begin(), pending_[i].upper_bound(k));
  return c;
}

void CommandInbox::reset(std::size_t i) {
  last_[i] = WheelCommand{};
  missed_[i] = 0;
  pending_[i].clear();
}

void CommandInbox::close() {
  for (std::size_t i = 0; i < gap_from_.size(); ++i)
    if (gap_from_[i] >= 0) {
      gaps_[i].push_back({gap_from_[i], -1});
      gap_from_[i] = -1;
    }
}

}  // namespace corral::world
