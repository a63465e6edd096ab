// SPDX-License-Identifier: Apache-2.0
/// @file id_index.h
/// Vehicle ids mapped to slots 0..n-1, never used as indexes themselves: a table sized
/// by the largest id made hunter id 2147483647 an 8 GB allocation (issue 16). Dense ids
/// (the usual 1..N) keep a direct table over [smallest, largest], as cheap per lookup as
/// indexing by the id was; sparse ones a binary search over (id, slot) pairs. The table
/// is used when it holds at most 4 n + 64 entries, so its size is linear in n whatever
/// the ids. Lookups run several times per hunter and tick (topology, world, decision,
/// hunter): the dense path is inline and branch-light.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace corral {

class IdIndex {
 public:
  IdIndex() = default;
  /// Slot k is ids[k]. @pre the ids are distinct.
  explicit IdIndex(const std::vector<int>& ids) {
    if (ids.empty()) return;
    const auto [lo, hi] = std::minmax_element(ids.begin(), ids.end());
    const std::uint64_t span = static_cast<std::uint64_t>(static_cast<std::int64_t>(*hi) -
                                                          static_cast<std::int64_t>(*lo)) +
                               1;
    if (span <= 4 * static_cast<std::uint64_t>(ids.size()) + 64) {
      base_ = static_cast<std::uint32_t>(*lo);
      table_.assign(static_cast<std::size_t>(span), -1);
      span_ = static_cast<std::uint32_t>(span);
      for (std::size_t k = 0; k < ids.size(); ++k)
        table_[static_cast<std::uint32_t>(ids[k]) - base_] = static_cast<int>(k);
    } else {
      sparse_.reserve(ids.size());
      for (std::size_t k = 0; k < ids.size(); ++k)
        sparse_.emplace_back(ids[k], static_cast<int>(k));
      std::sort(sparse_.begin(), sparse_.end());
    }
  }

  /// The slot of `id`, or -1 when it is none of the ids. Always inlined (the compiler
  /// would otherwise call it: callgrind counted +2 % instructions for bench-sim), with
  /// the rare path out of line.
  [[gnu::always_inline]] int find(int id) const {
    // Unsigned: an id below the smallest wraps to a large offset, one compare for both ends.
    const std::uint32_t offset = static_cast<std::uint32_t>(id) - base_;
    if (offset < span_) return table_[offset];
    return find_outside(id);
  }

 private:
  /// An id outside the dense table: -1, or the sparse search.
  [[gnu::noinline]] int find_outside(int id) const {
    if (sparse_.empty()) return -1;
    const auto it = std::lower_bound(sparse_.begin(), sparse_.end(), std::make_pair(id, -1));
    return it != sparse_.end() && it->first == id ? it->second : -1;
  }

  std::uint32_t base_ = 0;                   // dense: the smallest id
  std::uint32_t span_ = 0;                   // dense: table_.size(), 0 when sparse
  std::vector<int> table_;                   // dense: id - base_ -> slot, -1 when none
  std::vector<std::pair<int, int>> sparse_;  // sparse: (id, slot) in id order
};

}  // namespace corral
