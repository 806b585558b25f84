// The candidate-edge graph: CCW order per source, twins, hull flags (mwt_halfedges).
#include <gtest/gtest.h>

#include <algorithm>

#include <random>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_halfedges.hpp"

using namespace optimaltin;

namespace {

// All pairs whose segment contains no third point: a valid candidate set for any point set.
std::vector<MwtEdge> free_pairs(const std::vector<Point>& p) {
  std::vector<MwtEdge> edges;
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(p.size()); ++s)
    for (std::int32_t t = s + 1; t < static_cast<std::int32_t>(p.size()); ++t) {
      bool blocked = false;
      for (std::size_t u = 0; u < p.size() && !blocked; ++u)
        blocked = orient(p[s], p[t], p[u]) == 0 && strictly_between(p[s], p[t], p[u]);
      if (!blocked) edges.push_back({s, t});
    }
  return edges;
}

void check_graph(const std::vector<Point>& p, const MwtGraph& g, std::size_t num_edges) {
  ASSERT_EQ(g.num_halfedges(), 2 * num_edges);
  for (std::int32_t v = 0; v < static_cast<std::int32_t>(p.size()); ++v)
    for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
      EXPECT_EQ(g.source(h), v);
      EXPECT_EQ(g.target[g.twin[h]], v);
      EXPECT_EQ(g.twin[g.twin[h]], h);
      EXPECT_EQ(g.status[h], g.status[g.twin[h]]);
      if (h + 1 < g.end(v)) {
        EXPECT_TRUE(angle_less(p[v], p[g.target[h]], p[g.target[h + 1]]));
      }
    }
  // Hull flags: one half per hull edge, each with every point on its left or on it.
  std::size_t flagged = 0;
  for (std::uint32_t h = 0; h < g.num_halfedges(); ++h) {
    if (!g.hull[h]) continue;
    ++flagged;
    EXPECT_FALSE(g.hull[g.twin[h]]);
    EXPECT_EQ(g.status[h], EdgeStatus::Certain);
    const Point &a = p[g.source(h)], &b = p[g.target[h]];
    for (const Point& q : p) EXPECT_GE(orient(a, b, q), 0);
  }
  EXPECT_EQ(flagged, hull_boundary(p.data(), p.size()).size());
}

}  // namespace

TEST(MwtHalfedges, RandomPointsAllPairs) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Point> p(5 + trial * 3);
    for (Point& q : p) q = {u(rng), u(rng)};
    auto edges = free_pairs(p);
    check_graph(p, build_halfedges(p.data(), p.size(), edges), edges.size());
  }
}

TEST(MwtHalfedges, ThreadsGiveTheSameGraph) {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Point> raw(6000);
  for (Point& q : raw) q = {g(rng), g(rng)};
  std::vector<Point> p;
  for (std::int32_t i : hilbert_order(raw.data(), raw.size())) p.push_back(raw[i]);
  const std::vector<MwtEdge> edges = diamond_edges(p.data(), p.size());
  const MwtGraph one = build_halfedges(p.data(), p.size(), edges, nullptr, 1);
  check_graph(p, one, edges.size());
  for (unsigned threads : {2u, 3u}) {
    const MwtGraph g2 = build_halfedges(p.data(), p.size(), edges, nullptr, threads);
    EXPECT_EQ(g2.first, one.first);
    EXPECT_EQ(g2.target, one.target);
    EXPECT_EQ(g2.twin, one.twin);
    EXPECT_EQ(g2.status, one.status);
    EXPECT_EQ(g2.hull, one.hull);
  }
}

TEST(MwtHalfedges, GridKeepsCollinearHullPoints) {
  std::vector<Point> p;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) p.push_back({512000.0 + i * 0.25, 6150000.0 + j * 0.25});
  EXPECT_EQ(hull_boundary(p.data(), p.size()).size(), 14u);  // 2 (5 + 4) - 4 boundary points
  auto edges = free_pairs(p);
  check_graph(p, build_halfedges(p.data(), p.size(), edges), edges.size());
}

TEST(MwtHalfedges, DirectionsOnTheAxesSortFromPositiveX) {
  std::vector<Point> p = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}};
  std::vector<MwtEdge> edges = {{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 2}, {2, 3},
                                {3, 4}, {4, 1}, {1, 5}, {2, 5}};
  MwtGraph g = build_halfedges(p.data(), p.size(), edges);
  std::vector<std::int32_t> around;
  for (std::uint32_t h = g.begin(0); h < g.end(0); ++h) around.push_back(g.target[h]);
  EXPECT_EQ(around, (std::vector<std::int32_t>{1, 5, 2, 3, 4}));
}

TEST(MwtHalfedges, MissingHullEdgeIsReported) {
  std::vector<Point> p = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  std::vector<MwtEdge> edges = {{0, 1}, {0, 2}, {1, 3}, {0, 3}};  // hull edge 2-3 missing
  EXPECT_THROW(build_halfedges(p.data(), p.size(), edges), std::invalid_argument);
}

// The hull boundary (collinear boundary points included) against brute force: v is on it iff
// some line through v and another point has every point on its left or on it. Inputs with ties
// among the extreme coordinates (grids, several leftmost points), a triangle's worth of extremes
// (the quadrilateral filter degenerates) and random sets.
TEST(MwtHalfedges, HullBoundaryMatchesBruteForce) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> k(0, 6);
  std::vector<std::vector<Point>> inputs;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Point> p;
    // At most 20 points: the right triangle of the integer grid holds 28.
    while (p.size() < static_cast<std::size_t>(4 + trial % 17)) {
      Point q = trial % 3 == 0 ? Point{u(rng), u(rng)} : Point{double(k(rng)), double(k(rng))};
      if (trial % 3 == 2) q.y = std::min(q.y, 6.0 - q.x);  // a right triangle: 3 extremes
      if (std::find(p.begin(), p.end(), q) == p.end()) p.push_back(q);
    }
    inputs.push_back(p);
  }
  for (const std::vector<Point>& p : inputs) {
    bool collinear = true;
    for (std::size_t i = 2; i < p.size(); ++i) collinear &= orient(p[0], p[1], p[i]) == 0;
    if (collinear) continue;
    std::vector<std::int32_t> hull = hull_boundary(p.data(), p.size());
    std::vector<char> on(p.size(), 0);
    for (std::int32_t v : hull) on[v] = 1;
    EXPECT_EQ(std::count(on.begin(), on.end(), 1), static_cast<long>(hull.size()));  // once each
    for (std::size_t v = 0; v < p.size(); ++v) {
      bool supported = false;
      for (std::size_t w = 0; w < p.size() && !supported; ++w) {
        if (w == v) continue;
        supported = true;
        for (const Point& q : p) supported &= orient(p[v], p[w], q) >= 0;
      }
      EXPECT_EQ(on[v] != 0, supported) << v;
    }
    for (std::size_t i = 0; i < hull.size(); ++i)  // counter-clockwise, every point left or on
      for (const Point& q : p)
        EXPECT_GE(orient(p[hull[i]], p[hull[(i + 1) % hull.size()]], q), 0);
  }
}
