// core::RadixHeap against std::priority_queue: the same keys pop in the same order in a
// Dijkstra-like use (pushes never below the last pop, duplicates, zero keys, huge keys), and a
// Dijkstra on a random graph gives the binary heap's distances exactly.
#include "latnav/core/RadixHeap.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <vector>

namespace latnav::core {
namespace {

TEST(RadixHeap, PopsKeysInTheOrderABinaryHeapDoes) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> step(0.0, 3.0);
  RadixHeap<std::uint32_t> radix;
  std::priority_queue<double, std::vector<double>, std::greater<>> binary;
  double last = 0.0;
  std::uint32_t pushed = 0;
  for (int round = 0; round < 20000; ++round) {
    const int n = static_cast<int>(rng() % 4);
    for (int k = 0; k < n; ++k) {
      // Ties (the same key twice), zero steps and an occasional huge key.
      double key = rng() % 5 == 0 ? last : last + step(rng);
      if (rng() % 997 == 0) key = 1e300;
      radix.push(key, pushed++);
      binary.push(key);
    }
    if (radix.empty()) continue;
    ASSERT_EQ(radix.size(), binary.size());
    const auto [key, value] = radix.pop();
    ASSERT_EQ(key, binary.top()) << "pop " << round;
    binary.pop();
    last = key;
    (void)value;
  }
  radix.clear();
  EXPECT_TRUE(radix.empty());
  radix.push(-0.0, 7u);  // negative zero is zero
  EXPECT_EQ(radix.pop().first, 0.0);
}

TEST(RadixHeap, DijkstraDistancesEqualTheBinaryHeapsExactly) {
  std::mt19937_64 rng(11);
  const int n = 3000;
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  std::uniform_real_distribution<double> cost(0.0, 10.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k) adj[static_cast<std::size_t>(i)].push_back({static_cast<int>(rng() % n), cost(rng)});
  const auto run = [&](auto& heap, auto pushFn, auto popFn) {
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    dist[0] = 0.0;
    pushFn(heap, 0.0, 0);
    int pops = 0;
    while (!heap.empty()) {
      const auto [d, s] = popFn(heap);
      ++pops;
      if (d > dist[static_cast<std::size_t>(s)]) continue;
      for (const auto& [t, c] : adj[static_cast<std::size_t>(s)])
        if (d + c < dist[static_cast<std::size_t>(t)]) {
          dist[static_cast<std::size_t>(t)] = d + c;
          pushFn(heap, d + c, t);
        }
    }
    EXPECT_GT(pops, n / 2);
    return dist;
  };
  RadixHeap<int> radix;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> binary;
  const auto a = run(
      radix, [](auto& h, double d, int s) { h.push(d, s); }, [](auto& h) { return h.pop(); });
  const auto b = run(
      binary, [](auto& h, double d, int s) { h.push({d, s}); },
      [](auto& h) {
        const Item it = h.top();
        h.pop();
        return it;
      });
  ASSERT_EQ(a.size(), b.size());
  int reached = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]) << "node " << i;
    reached += a[i] < std::numeric_limits<double>::infinity() ? 1 : 0;
  }
  EXPECT_GT(reached, n / 2);
}

}  // namespace
}  // namespace latnav::core
