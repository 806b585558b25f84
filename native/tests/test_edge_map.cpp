// The edge hash map: every id found again, and short probe sequences even when the load is
// uneven (a vertex owning far more edges than its block, and a table just under its load limit:
// the pattern that made plain linear probing from the owner's block slow on LiDAR samples).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include "optimaltin/edge_map.hpp"

namespace {

TEST(EdgeMap, FindsEveryEdgeWithShortProbes) {
  const std::int32_t n = 20000;
  optimaltin::EdgeMap map(n, 5);
  std::mt19937 rng(1);
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::int32_t v = 0; v + 12 < n; ++v)  // about 9 edges per vertex, to close neighbours
    for (int j = 1; j <= 9; ++j) edges.push_back({v, v + 1 + static_cast<std::int32_t>(rng() % 12)});
  for (std::int32_t u = 1; u < 5000; ++u) edges.push_back({7, 7 + u});  // one hub vertex
  std::vector<std::int32_t> id(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i)
    id[i] = map.insert(edges[i].second, edges[i].first, static_cast<std::int32_t>(i));
  double total = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(map.find(edges[i].first, edges[i].second), id[i]);
    total += static_cast<double>(map.probes(edges[i].first, edges[i].second));
  }
  EXPECT_EQ(map.find(3, 2000), -1);
  EXPECT_LT(total / static_cast<double>(edges.size()), 4.0);
}

TEST(EdgeMap, ConcurrentClaimsKeepTheSmallestPosition) {
  const std::int32_t n = 5000;
  optimaltin::EdgeMap map(n, 2);  // small blocks: the claims must also grow the table
  for (std::int32_t v = 0; v + 1 < n; v += 2) map.insert(v, v + 1, v);  // present before
  std::mt19937 rng(2);
  std::vector<std::pair<std::int32_t, std::int32_t>> claims;  // new keys, many repeated
  for (int i = 0; i < 60000; ++i) {
    std::int32_t a = static_cast<std::int32_t>(rng() % n), b = a + 2 + static_cast<std::int32_t>(rng() % 9);
    if (b < n) claims.push_back({i % 2 ? a : b, i % 2 ? b : a});
  }
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> first;
  for (std::size_t i = 0; i < claims.size(); ++i)
    first.emplace(std::minmax(claims[i].first, claims[i].second), static_cast<std::int32_t>(i));
  const std::size_t before = map.size();
  map.reserve(before + claims.size());
  std::vector<std::size_t> slot(claims.size());
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < 4; ++t)  // interleaved: the same key is claimed on several threads
    pool.emplace_back([&, t] {
      for (std::size_t i = t; i < claims.size(); i += 4)
        slot[i] = map.claim(claims[i].first, claims[i].second, static_cast<std::int32_t>(i));
    });
  for (auto& th : pool) th.join();
  for (std::size_t i = 0; i < claims.size(); ++i)
    ASSERT_EQ(map.first_position(slot[i]), first.at(std::minmax(claims[i].first, claims[i].second)));
  std::int32_t id = 1000000;
  for (std::size_t i = 0; i < claims.size(); ++i)
    if (map.first_position(slot[i]) == static_cast<std::int32_t>(i)) map.set(slot[i], id++);
  map.add_size(first.size());
  EXPECT_EQ(map.size(), before + first.size());
  for (std::int32_t v = 0; v + 1 < n; v += 2) EXPECT_EQ(map.find(v + 1, v), v);
  std::int32_t expected = 1000000;
  for (std::size_t i = 0; i < claims.size(); ++i)
    if (first.at(std::minmax(claims[i].first, claims[i].second)) == static_cast<std::int32_t>(i))
      EXPECT_EQ(map.find(claims[i].second, claims[i].first), expected++);
}

}  // namespace
