// SPDX-License-Identifier: Apache-2.0
#include "corral/agents/receiver.h"

#include <algorithm>

namespace corral::agents {

Receiver::Receiver(const Scenario& s, int id)
    : s_(&s),
      id_(id),
      contract_(s.strategy == StrategyKind::contract_net),
      need_(contract_ ? kState | kPacket : kState) {
  hunter_.emplace(s, id);
}

void Receiver::apply(const EventSpec& e, std::int64_t t) {
  if (e.kind == EventKind::miss && e.hunter == id_) miss_tick_ = t;
  if (e.kind == EventKind::kill) {
    if (e.hunter == id_) {
      hunter_.reset();
      drop_sent_before(t);
    } else {
      forget_sender(e.hunter, t);
    }
  } else if (e.kind == EventKind::revive && e.hunter == id_ && !hunter_) {
    hunter_.emplace(*s_, id_);  // empty memory (§2): only samples sent from t on
    drop_sent_before(t);
    newest_used_.clear();
    revived_at_ = t;
  }
}

// Full: the live entries move down to the front when the head has passed half of it,
// else it doubles.
void Receiver::make_room() {
  if (head_ > 0 && 2 * head_ >= q_.size()) {
    std::move(q_.begin() + static_cast<std::ptrdiff_t>(head_),
              q_.begin() + static_cast<std::ptrdiff_t>(tail_), q_.begin());
    tail_ -= head_;
    head_ = 0;
  } else {
    q_.resize(std::max<std::size_t>(64, 2 * q_.size()));
  }
}

// A process that catches up on several ticks at once (realtime) may already hold samples
// sent at t or later (after a revive that follows): those stay.
void Receiver::drop_sent_before(std::int64_t t, int from) {
  for (std::size_t i = head_; i < tail_; ++i) {
    Pending& p = q_[i];
    if (p.tick < t && (from == kAnySender || p.from == from)) drop(p);
  }
  pop_done();
}

void Receiver::forget_sender(int from, std::int64_t t) {
  drop_sent_before(t, from);
  forgotten_before_[from] = t;
  newest_used_.erase(from);
  if (hunter_) hunter_->forget(from);
}

// Samples that came early and that the rule does not deliver: not for this receiver.
void Receiver::drop_unexpected() {
  for (std::size_t i = head_; i < tail_; ++i) {
    Pending& p = q_[i];
    if (!(p.flags & (kDone | kExpected)) && p.tick <= expected_to_) {
      drop(p);
      ++stats_.dropped;
    }
  }
  pop_done();
}

bool Receiver::forgotten_since(int from, std::int64_t tick) const {
  const auto f = forgotten_before_.find(from);
  return f != forgotten_before_.end() && tick < f->second;
}

void Receiver::offer(const SharedState& st) {
  if (Pending* p = entry_for(st.id, st.tick))
    put(*p, st);
  else
    ++stats_.dropped;  // not for it
}

void Receiver::offer(const ContractPacket& cp) {
  if (Pending* p = contract_ ? entry_for(cp.from, cp.tick) : nullptr)
    put(*p, cp);
  else
    ++stats_.dropped;
}

bool Receiver::complete(std::int64_t k) const {
  for (std::size_t i = head_; i < tail_; ++i) {
    const Pending& p = q_[i];
    if ((p.flags & (kDone | kExpected)) == kExpected && p.due <= k && !here(p)) return false;
  }
  return true;
}

std::int64_t Receiver::newest_used(int from) const {
  const auto it = newest_used_.find(from);
  return it == newest_used_.end() ? -1 : it->second;
}

void Receiver::use(Pending& p, std::int64_t k) {
  hunter_->receive(p.state_used());
  if (contract_) hunter_->receive_contract(p.packet_used());
  if (!track_ages_) return;
  const std::int64_t age = k - p.tick;
  ++ages_.histogram[p.from][age];
  auto& ch = ages_.changes[p.from];
  if (ch.empty() || ch.back().second != age) ch.emplace_back(p.tick, age);
}

void Receiver::deliver(std::int64_t k, bool realtime) {
  if (!hunter_) return;
  Pending* const end = q_.data() + tail_;
  for (Pending* e = q_.data() + head_; e != end; ++e) {
    Pending& p = *e;
    if ((p.flags & (kDone | kExpected)) != kExpected) continue;
    if (p.due > k) {
      if (due_ordered_) break;  // none after it is due either
      continue;
    }
    if (here(p)) {
      use(p, k);
      if (realtime) {
        std::int64_t& n = newest_used_.try_emplace(p.from, p.tick).first->second;
        n = std::max(n, p.tick);
      }
      drop(p);
    } else if (realtime && newest_used(p.from) > p.tick) {
      ++stats_.superseded;  // a skipped tick's sample may never come: no longer waited for
      drop(p);
    } else if (realtime && !(p.flags & kLate)) {
      p.flags |= kLate;
      ++stats_.late;  // used when it comes
    }
  }
  pop_done();
}

}  // namespace corral::agents
