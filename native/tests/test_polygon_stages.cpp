// The polygon variant of the order-k stages: the segment index against brute force, and the
// regions of a polygon with a hole and a point inside.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/orderk.hpp"
#include "optimaltin/segment_index.hpp"

namespace {

using optimaltin::Point;

bool properly_cross(const Point& a, const Point& b, const Point& c, const Point& d) {
  using optimaltin::orient;
  return orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0;
}

TEST(SegmentIndex, AgreesWithBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point> p(300);
  for (auto& q : p) q = {u(rng), u(rng)};
  std::vector<std::int32_t> set;  // short and long segments
  for (int i = 0; i < 120; ++i) set.push_back(i), set.push_back((i * 7 + 3) % 300);
  optimaltin::SegmentIndex index(p.data(), set);
  for (int u1 = 0; u1 < 300; u1 += 3)
    for (int v1 = u1 + 1; v1 < 300; v1 += 7) {
      bool expected = false;
      for (std::size_t e = 0; e < set.size(); e += 2) {
        std::int32_t a = set[e], b = set[e + 1];
        if (a == u1 || a == v1 || b == u1 || b == v1) continue;
        expected |= properly_cross(p[u1], p[v1], p[a], p[b]);
      }
      EXPECT_EQ(index.crosses(u1, v1), expected) << u1 << " " << v1;
    }
}

// A square ring (CCW) around a square hole (CW) with one point between them: every
// triangulation has 4 + 4 + 2 * 1 + 2 * 1 - 2 = 10 triangles, so the regions' sizes add up to
// 10 (a fixed edge hanging into a region is walked on both sides, and the formula still holds).
TEST(PolygonSubdivision, HoleAndPointAreComponentsOfOneRegion) {
  std::vector<Point> p = {{0, 0}, {10, 0}, {10, 10}, {0, 10},      // outer, CCW
                          {4, 4}, {4, 6}, {6, 6}, {6, 4},          // hole, CW
                          {2, 7.5}};
  std::vector<std::int32_t> boundary = {0, 1, 1, 2, 2, 3, 3, 0, 4, 5, 5, 6, 6, 7, 7, 4};
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  auto c = optimaltin::polygon_order_k_candidates(p.data(), p.size(), dt, boundary, 6, progress, 1);
  auto s = optimaltin::polygon_subdivision(p.data(), p.size(), c, boundary, progress);
  ASSERT_FALSE(s.infeasible);
  int triangles = 0, walks = 0, isolated = 0;
  for (const auto& r : s.regions) triangles += r.dt_triangles, walks += r.walks, isolated += r.isolated;
  EXPECT_EQ(triangles, 10);
  EXPECT_LE(isolated, 1);  // the point may also lie on fixed edges
  // Walks: one outer walk per region, plus the hole's if no fixed edge joins it to the ring.
  std::size_t holes = 0;
  for (const auto& r : s.regions) holes += static_cast<std::size_t>(r.walks - 1);
  EXPECT_LE(holes, 1u);
  EXPECT_EQ(static_cast<std::size_t>(walks), s.regions.size() + holes);
  // No candidate triangle lies in the hole or outside.
  for (std::size_t t = 0; t < c.num_triangles(); ++t) {
    const auto* v = &c.triangles[3 * t];
    double cx = (p[v[0]].x + p[v[1]].x + p[v[2]].x) / 3, cy = (p[v[0]].y + p[v[1]].y + p[v[2]].y) / 3;
    EXPECT_FALSE(cx > 4 && cx < 6 && cy > 4 && cy < 6) << t;
    EXPECT_TRUE(cx > 0 && cx < 10 && cy > 0 && cy < 10) << t;
  }
}

// A boundary edge that no admissible triangle can use makes the polygon infeasible: in an L, a
// point just below the inner horizontal edge has a huge circle through that edge's ends, which
// reaches up into the other arm and its points.
TEST(PolygonSubdivision, EdgeNextToAnArmIsInfeasibleAtKZero) {
  std::vector<Point> p = {{0, 0}, {60, 0}, {60, 25}, {25, 25}, {25, 60}, {0, 60},
                          {42.953902485981565, 24.58810548383609},
                          {16.615440803585795, 45.50418381358572},
                          {8.442454973181572, 53.28509033573784}};
  std::vector<std::int32_t> boundary = {0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 0};
  optimaltin::Progress progress;
  auto dt = optimaltin::delaunay(p.data(), p.size(), progress);
  auto c0 = optimaltin::polygon_order_k_candidates(p.data(), p.size(), dt, boundary, 0, progress, 1);
  auto s0 = optimaltin::polygon_subdivision(p.data(), p.size(), c0, boundary, progress);
  EXPECT_TRUE(s0.infeasible);
  // Every per-edge array is complete even when the subdivision stops early (the binding reads
  // them: a short edge_fixed crashed it).
  EXPECT_EQ(s0.edge_fixed.size(), c0.num_edges());
  EXPECT_EQ(s0.edge_alive.size(), c0.num_edges());
  auto c5 = optimaltin::polygon_order_k_candidates(p.data(), p.size(), dt, boundary, 5, progress, 1);
  EXPECT_FALSE(optimaltin::polygon_subdivision(p.data(), p.size(), c5, boundary, progress).infeasible);
}

}  // namespace
