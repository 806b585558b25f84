// The minimum maximum vertex degree program (vertex_degree.hpp) on polygons whose answer is
// known, with K = n - 3 (every triangle allowed): convex polygons (a zigzag gives 4; from five
// vertices on, 3 is impossible: 2n - 3 edges give degree sum 4n - 6, and the two ears have
// degree 2) and a fan that is the only triangulation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/edge_map.hpp"
#include "optimaltin/orderk.hpp"
#include "optimaltin/vertex_degree.hpp"

namespace {

using optimaltin::Point;

// Runs the stages and the program on a counter-clockwise ring with order k.
optimaltin::MaxDegreeSolution least_max_degree(const std::vector<Point>& p, int k,
                                               std::size_t* triangles = nullptr) {
  std::size_t n = p.size();
  std::vector<std::int32_t> boundary;
  for (std::size_t i = 0; i < n; ++i)
    boundary.push_back(static_cast<std::int32_t>(i)), boundary.push_back(static_cast<std::int32_t>((i + 1) % n));
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), n, progress);
  auto c = optimaltin::polygon_order_k_candidates(p.data(), n, dt, boundary, k, progress, 1);
  auto s = optimaltin::polygon_subdivision(p.data(), n, c, boundary, progress);
  EXPECT_FALSE(s.infeasible);
  optimaltin::EdgeMap ids(n);
  for (std::size_t e = 0; e < c.num_edges(); ++e)
    ids.insert(c.edges[2 * e], c.edges[2 * e + 1], static_cast<std::int32_t>(e));
  std::vector<std::uint8_t> outside(2 * c.num_edges(), 0);
  std::int32_t root = -1;
  for (std::size_t i = 0; i < boundary.size(); i += 2) {
    std::int32_t a = boundary[i], b = boundary[i + 1], d = 2 * ids.find(a, b) + (a < b ? 0 : 1);
    outside[d ^ 1] = 1;
    if (root < 0) root = d;
  }
  auto out = optimaltin::optimize_max_degree(c, s, outside, root, progress);
  if (triangles != nullptr) *triangles = out.triangles.size();
  // The degree of the triangles returned is the value reported.
  std::vector<int> degree(n, 0);
  optimaltin::EdgeMap seen(n);
  for (std::int32_t t : out.triangles)
    for (int i = 0; i < 3; ++i) {
      std::int32_t a = c.triangles[3 * t + i], b = c.triangles[3 * t + (i + 1) % 3];
      if (seen.find(a, b) < 0) seen.insert(a, b, 0), ++degree[a], ++degree[b];
    }
  int worst = 0;
  for (int d : degree) worst = std::max(worst, d);
  EXPECT_EQ(worst, out.value);
  return out;
}

TEST(MaxDegree, ConvexPolygonsNeedFourFromFiveVertices) {
  for (int n = 3; n <= 24; ++n) {
    std::vector<Point> p;
    for (int i = 0; i < n; ++i)
      p.push_back({std::cos(2 * M_PI * i / n) * 10, std::sin(2 * M_PI * i / n) * 10});
    std::size_t triangles = 0;
    auto out = least_max_degree(p, std::max(n - 3, 0), &triangles);  // every triangulation
    ASSERT_FALSE(out.infeasible);
    EXPECT_EQ(triangles, static_cast<std::size_t>(n - 2));
    EXPECT_EQ(out.value, n == 3 ? 2 : n == 4 ? 3 : 4) << n;
  }
}

TEST(MaxDegreeFan, TheOnlyTriangulationIsAFan) {
  // Apex (0, 0) below a chain on y = 4 + x^2 / 16, |x| <= 4 (above the apex's lines to its
  // ends): every chain vertex is reflex, so the fan from the apex is the only triangulation and
  // its degree (the chain's size) the answer.
  for (int m : {5, 17, 40}) {
    std::vector<Point> p = {{0, 0}};
    for (int i = 0; i < m; ++i) {
      double x = 4.0 - 8.0 * i / (m - 1);  // right to left: counter-clockwise with the apex
      p.push_back({x, 4 + x * x / 16});
    }
    auto out = least_max_degree(p, static_cast<int>(p.size()) - 3);
    ASSERT_FALSE(out.infeasible);
    EXPECT_EQ(out.value, m) << m;
  }
}

}  // namespace
