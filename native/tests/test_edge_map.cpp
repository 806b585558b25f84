// The edge hash map: every id found again, and short probe sequences even when the load is
// uneven (a vertex owning far more edges than its block, and a table just under its load limit:
// the pattern that made plain linear probing from the owner's block slow on LiDAR samples).
#include <gtest/gtest.h>

#include <random>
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

}  // namespace
