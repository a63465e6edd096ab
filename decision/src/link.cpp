// SPDX-License-Identifier: Apache-2.0
#include "corral/decision/link.h"

#include <algorithm>

namespace corral::decision {

Link::Link(const Scenario& s) : dec_(s), ids_(s.hunter_ids()) {
  std::sort(ids_.begin(), ids_.end());
  track_.resize(ids_.size());
  index_of_ = IdIndex(ids_);
}

void Link::apply(const EventSpec& e, std::int64_t t) {
  if (e.kind != EventKind::kill && e.kind != EventKind::revive) return;
  const int h = slot(e.hunter);
  if (h < 0) return;
  Track& tr = track_[static_cast<std::size_t>(h)];
  if (e.kind == EventKind::revive) {
    if (tr.live) return;  // as Topology: a revive of a live hunter changes nothing
    tr.live = true;
    tr.first = t;
    tr.got = std::max(tr.got, t - 1);
    return;
  }
  dec_.forget(e.hunter);
  tr = Track{};
  tr.live = false;
  tr.forgotten_before = t;
}

bool Link::offer(const SharedState& st) {
  const int h = slot(st.id);
  if (h < 0) {
    ++dropped_;
    return false;
  }
  Track& tr = track_[static_cast<std::size_t>(h)];
  if (st.tick < tr.forgotten_before || st.tick <= tr.got) {
    ++dropped_;
    return false;
  }
  tr.got = st.tick;
  dec_.receive_at(h, st);  // the same ids in the same order: the same slot
  return true;
}

std::int64_t Link::first_missing(std::size_t h, std::int64_t k) const {
  const Track& tr = track_[h];
  if (!tr.live) return -1;
  const std::int64_t need = std::min(expected_to_, k - dec_.delay_ticks());
  return need >= tr.first && tr.got < need ? tr.got + 1 : -1;
}

bool Link::complete(std::int64_t k) const {
  for (std::size_t h = 0; h < ids_.size(); ++h)
    if (first_missing(h, k) >= 0) return false;
  return true;
}

}  // namespace corral::decision
