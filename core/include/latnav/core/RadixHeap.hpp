#pragma once
// A monotone priority queue for Dijkstra-type searches over non-negative double keys: a radix
// heap (Ahuja, Mehlhorn, Orlin and Tarjan) on the keys' IEEE-754 bit patterns, which order like
// unsigned integers for keys >= 0. Pops come out in non-decreasing key order as a binary heap's
// would, with amortised O(log range) bucket moves of contiguous memory instead of a binary
// heap's scattered sift-downs.
//
//   core::RadixHeap<std::uint32_t> open;
//   open.push(0.0, start);
//   while (!open.empty()) { auto [d, s] = open.pop(); ... open.push(d + c, t); }
//
// Contract (checked in debug builds): every pushed key is finite, >= 0 and >= the last popped
// key (true for Dijkstra with non-negative edge costs). Buckets keep their storage across
// clear(), so a reused heap allocates nothing after its first search.
#include <array>
#include <bit>
#include <cassert>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace latnav::core {

template <typename Value>
class RadixHeap {
 public:
  void push(double key, Value value) {
    assert(key >= 0.0 && key <= std::numeric_limits<double>::max());
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(key + 0.0);  // -0.0 -> +0.0
    assert(bits >= last_);
    buckets_[bucketOf(bits)].push_back({bits, value});
    ++size_;
  }

  //! The entry with the smallest key (ties in any order). Precondition: !empty().
  std::pair<double, Value> pop() {
    assert(size_ > 0);
    if (buckets_[0].empty()) {
      std::size_t i = 1;
      while (buckets_[i].empty()) ++i;
      // The smallest key of the first non-empty bucket becomes the reference; every entry of
      // that bucket moves to a lower one (they share more leading bits with it).
      std::uint64_t least = buckets_[i].front().first;
      for (const auto& e : buckets_[i]) least = e.first < least ? e.first : least;
      last_ = least;
      for (const auto& e : buckets_[i]) buckets_[bucketOf(e.first)].push_back(e);
      buckets_[i].clear();
    }
    const Entry e = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    return {std::bit_cast<double>(e.first), e.second};
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  void clear() {
    for (auto& b : buckets_) b.clear();
    size_ = 0;
    last_ = 0;
  }

 private:
  using Entry = std::pair<std::uint64_t, Value>;
  std::size_t bucketOf(std::uint64_t bits) const {
    return bits == last_ ? 0 : static_cast<std::size_t>(64 - std::countl_zero(bits ^ last_));
  }
  std::array<std::vector<Entry>, 65> buckets_;
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
};

}  // namespace latnav::core
