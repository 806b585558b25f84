// The order-k stages against brute force on small degenerate and generic inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <random>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/orderk.hpp"

namespace {

using optimaltin::Point;
using Key = std::array<std::int32_t, 3>;

Key sorted_key(std::int32_t a, std::int32_t b, std::int32_t c) {
  Key k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// Every empty triangle with at most k points strictly inside its circumcircle, with its order.
std::map<Key, int> brute_force(const std::vector<Point>& p, int k) {
  std::map<Key, int> out;
  int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int l = j + 1; l < n; ++l) {
        int o = optimaltin::orient(p[i], p[j], p[l]);
        if (o == 0) continue;
        int a = i, b = o > 0 ? j : l, c = o > 0 ? l : j;
        bool empty = true;
        int inside = 0;
        for (int q = 0; q < n && empty; ++q) {
          if (q == i || q == j || q == l) continue;
          if (optimaltin::orient(p[a], p[b], p[q]) >= 0 && optimaltin::orient(p[b], p[c], p[q]) >= 0 &&
              optimaltin::orient(p[c], p[a], p[q]) >= 0)
            empty = false;
          inside += optimaltin::incircle(p[a], p[b], p[c], p[q]) > 0;
        }
        if (empty && inside <= k) out[sorted_key(i, j, l)] = inside;
      }
  return out;
}

std::map<Key, int> candidates(const optimaltin::OrderKCandidates& c) {
  std::map<Key, int> out;
  for (std::size_t t = 0; t < c.num_triangles(); ++t)
    out[sorted_key(c.triangles[3 * t], c.triangles[3 * t + 1], c.triangles[3 * t + 2])] = c.orders[t];
  return out;
}

std::vector<std::vector<Point>> inputs() {
  std::vector<std::vector<Point>> out;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    std::vector<Point> p(12 + 3 * i);
    for (auto& q : p) q = {u(rng), u(rng)};
    out.push_back(p);
  }
  // A grid with two holes: cocircular rings of 8+ points around the holes.
  std::vector<Point> grid;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 5; ++y)
      if (!((x == 2 && y == 2) || (x == 3 && y == 2))) grid.push_back({double(x), double(y)});
  out.push_back(grid);
  // The 12 lattice points of x^2 + y^2 = 25, with and without the centre, plus outside points.
  std::vector<Point> circle = {{5, 0}, {4, 3}, {3, 4}, {0, 5}, {-3, 4}, {-4, 3}, {-5, 0},
                               {-4, -3}, {-3, -4}, {0, -5}, {3, -4}, {4, -3}, {7, 7}, {-7, 6}};
  out.push_back(circle);
  circle.push_back({0, 0});
  out.push_back(circle);
  return out;
}

// The admissible triangles that can be in a triangulation by the local rule: each edge needs a
// triangle on each side (hull edges: inside), each triangle its three edges; greatest fixed point.
std::map<Key, int> prune(const std::vector<Point>& p, std::map<Key, int> t) {
  bool changed = true;
  while (changed) {
    changed = false;
    std::map<std::pair<int, int>, std::array<int, 2>> sides;  // (a < b) -> triangles left/right
    for (const auto& [key, order] : t) {
      int a = key[0], b = key[1], c = key[2];
      if (optimaltin::orient(p[a], p[b], p[c]) < 0) std::swap(b, c);
      for (auto [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
        ++sides[{std::min(u, v), std::max(u, v)}][u < v ? 0 : 1];
    }
    auto alive = [&](int u, int v) {
      auto s = sides[{std::min(u, v), std::max(u, v)}];
      if (s[0] > 0 && s[1] > 0) return true;
      // A hull edge: every other point on one side (or on its line beyond it).
      int lo = std::min(u, v), hi = std::max(u, v), left = 0, right = 0;
      for (std::size_t q = 0; q < p.size(); ++q) {
        int o = optimaltin::orient(p[lo], p[hi], p[q]);
        left += o > 0, right += o < 0;
      }
      return (left == 0 || right == 0) && s[0] + s[1] > 0;
    };
    for (auto it = t.begin(); it != t.end();) {
      const Key& k = it->first;
      if (alive(k[0], k[1]) && alive(k[1], k[2]) && alive(k[0], k[2])) {
        ++it;
      } else {
        it = t.erase(it);
        changed = true;
      }
    }
  }
  return t;
}

TEST(OrderKCandidates, ExactOrdersAndEveryUsableTriangle) {
  for (const auto& p : inputs()) {
    optimaltin::Progress progress;
    auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
    for (int k = 0; k <= 5; ++k) {
      auto c = optimaltin::order_k_candidates(p.data(), p.size(), dt, k, progress, 1);
      auto expected = brute_force(p, k);
      auto found = candidates(c);
      for (const auto& [key, order] : found) {
        ASSERT_TRUE(expected.count(key)) << "not admissible, n " << p.size() << " k " << k;
        EXPECT_EQ(expected.at(key), order);
      }
      // After pruning, exactly the triangles the local rule keeps from all admissible ones:
      // nothing that could be in an order-k triangulation is missed.
      auto s = optimaltin::order_k_subdivision(p.data(), p.size(), dt, c, progress);
      std::map<Key, int> alive;
      for (std::size_t t = 0; t < c.num_triangles(); ++t)
        if (s.triangle_alive[t])
          alive[sorted_key(c.triangles[3 * t], c.triangles[3 * t + 1], c.triangles[3 * t + 2])] =
              c.orders[t];
      EXPECT_EQ(alive, prune(p, expected)) << "n " << p.size() << " k " << k;
    }
  }
}

TEST(OrderKCandidates, SameResultForAnyThreadCount) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(60000);
  for (auto& q : p) q = {u(rng), u(rng)};
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  auto one = optimaltin::order_k_candidates(p.data(), p.size(), dt, 3, progress, 1);
  for (int threads : {2, 3, 8}) {
    auto many = optimaltin::order_k_candidates(p.data(), p.size(), dt, 3, progress, threads);
    EXPECT_EQ(one.edges, many.edges) << threads;
    EXPECT_EQ(one.triangles, many.triangles) << threads;
    EXPECT_EQ(one.orders, many.orders) << threads;
    EXPECT_EQ(one.triangle_edges, many.triangle_edges) << threads;
  }
}

TEST(OrderKSubdivision, OrderZeroAndOneStructure) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(5000);
  for (auto& q : p) q = {u(rng), u(rng)};
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  // k = 0 on generic points: every Delaunay edge is fixed, every region one Delaunay triangle.
  auto c0 = optimaltin::order_k_candidates(p.data(), p.size(), dt, 0, progress);
  auto s0 = optimaltin::order_k_subdivision(p.data(), p.size(), dt, c0, progress);
  EXPECT_EQ(s0.regions.size(), dt.size());
  // k = 1 (Gudmundsson et al.): the fixed edges leave triangles and quadrilaterals only.
  auto c1 = optimaltin::order_k_candidates(p.data(), p.size(), dt, 1, progress);
  auto s1 = optimaltin::order_k_subdivision(p.data(), p.size(), dt, c1, progress);
  for (const auto& r : s1.regions) {
    EXPECT_LE(r.dt_triangles, 2);
    EXPECT_TRUE(r.simply_connected());
  }
  EXPECT_LT(s1.regions.size(), dt.size());
}

TEST(OrderKSubdivision, ComponentInsideTheLatticeCircle) {
  // 12 cocircular points and their centre: with k >= 1 nothing but the hull is fixed around
  // the centre, which becomes a component inside one region.
  std::vector<Point> p = {{5, 0}, {4, 3}, {3, 4}, {0, 5}, {-3, 4}, {-4, 3}, {-5, 0},
                          {-4, -3}, {-3, -4}, {0, -5}, {3, -4}, {4, -3}, {0, 0}};
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  auto c = optimaltin::order_k_candidates(p.data(), p.size(), dt, 1, progress);
  auto s = optimaltin::order_k_subdivision(p.data(), p.size(), dt, c, progress);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].components(), 1);
  EXPECT_FALSE(s.regions[0].simply_connected());
}

TEST(OrderKOptimize, SameSolutionForAnyThreadCount) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(20000);
  for (auto& q : p) q = {u(rng), u(rng)};
  std::vector<std::int32_t> rank(p.size());
  for (std::size_t i = 0; i < rank.size(); ++i) rank[i] = static_cast<std::int32_t>(i);
  std::shuffle(rank.begin(), rank.end(), rng);
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  auto hull = optimaltin::hull_vertices(dt, p.size());
  auto c = optimaltin::order_k_candidates(p.data(), p.size(), dt, 3, progress);
  auto s = optimaltin::order_k_subdivision(p.data(), p.size(), dt, c, progress);
  ASSERT_GT(s.regions.size(), 3 * 2048u);  // several blocks of work
  std::vector<std::int32_t> cost(c.num_triangles());
  for (auto& x : cost) x = static_cast<std::int32_t>(rng() % 1000);
  using optimaltin::OrderKObjective;
  for (auto objective :
       {OrderKObjective::minima, OrderKObjective::length, OrderKObjective::bottleneck}) {
    auto solve = [&](int threads) {
      return optimaltin::order_k_optimize(p.data(), rank.data(), p.size(), hull.data(), c, s,
                                          objective, false, progress, cost.data(), threads);
    };
    auto one = solve(1);
    EXPECT_GT(one.triangles.size(), 0u);
    for (int threads : {2, 3}) {
      auto many = solve(threads);
      EXPECT_EQ(one.triangles, many.triangles);
      EXPECT_EQ(one.dp_value, many.dp_value);
      EXPECT_EQ(one.hard_faces, many.hard_faces);
      EXPECT_EQ(one.hard_face_tokens, many.hard_face_tokens);
      EXPECT_EQ(one.enumerated_clusters, many.enumerated_clusters);
    }
    if (objective == OrderKObjective::minima) EXPECT_GT(one.enumerated_clusters, 0);
  }
}

}  // namespace
