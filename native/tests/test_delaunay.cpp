// Unit tests of the Delaunay core's internals and invariants (the Python suite adds the
// independent exact oracle).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/measures.hpp"

using namespace optimaltin;

namespace {

Triangulation run(const std::vector<Point>& p) {
  Progress quiet;
  return delaunay(p.data(), p.size(), quiet);
}

std::size_t hull_count(const std::vector<Point>& p) {
  auto mask = convex_hull_mask(p.data(), p.size());
  return std::count(mask.begin(), mask.end(), 1);
}

// Structural invariants: ccw triangles, consistent twins, Euler count, local Delaunay.
void expect_valid(const std::vector<Point>& p, const Triangulation& t) {
  std::size_t m = t.size();
  EXPECT_EQ(m, 2 * p.size() - hull_count(p) - 2);
  std::set<std::int32_t> used(t.triangles.begin(), t.triangles.end());
  EXPECT_EQ(used.size(), p.size());
  for (std::size_t i = 0; i < m; ++i)
    EXPECT_GT(orient(p[t.triangles[3 * i]], p[t.triangles[3 * i + 1]], p[t.triangles[3 * i + 2]]), 0);
  for (std::size_t e = 0; e < 3 * m; ++e) {
    std::int32_t f = t.halfedges[e];
    if (f < 0) continue;
    EXPECT_EQ(t.halfedges[f], static_cast<std::int32_t>(e));
    EXPECT_EQ(t.triangles[f], t.triangles[next_halfedge(e)]);
    EXPECT_EQ(t.triangles[next_halfedge(f)], t.triangles[e]);
  }
  EXPECT_TRUE(locally_delaunay(p.data(), t.triangles.data(), t.halfedges.data(), m));
}

std::vector<Point> grid(int nx, int ny, double step = 1.0, double x0 = 0, double y0 = 0) {
  std::vector<Point> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) p.push_back({x0 + i * step, y0 + j * step});
  return p;
}

}  // namespace

TEST(Predicates, PerturbedIncircleBreaksCocircularTies) {
  Point a{0, 0}, b{1, 0}, c{1, 1}, d{0, 1};
  EXPECT_EQ(incircle(a, b, c, d), 0);
  // Of the two diagonals exactly one is chosen: the two opposite tests disagree.
  int s1 = incircle_perturbed(a, b, c, d);  // is d in circle(abc)? (flip to diagonal bd)
  int s2 = incircle_perturbed(b, c, d, a);  // is a in circle(bcd)? (flip to diagonal ac)
  EXPECT_NE(s1, 0);
  EXPECT_NE(s2, 0);
  EXPECT_EQ(s1, -s2);  // exactly one of the two diagonals is Delaunay
}

TEST(Hilbert, ConsecutiveIndicesAreNeighbouringCells) {
  for (int order : {1, 2, 5, 8}) {
    std::uint32_t side = 1u << order;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> cell(side * side, {side, side});
    for (std::uint32_t x = 0; x < side; ++x)
      for (std::uint32_t y = 0; y < side; ++y) {
        std::uint32_t d = hilbert_index(x, y, order);
        ASSERT_LT(d, side * side);
        ASSERT_EQ(cell[d].first, side);  // a bijection
        cell[d] = {x, y};
      }
    for (std::size_t d = 1; d < cell.size(); ++d) {
      int dx = std::abs(int(cell[d].first) - int(cell[d - 1].first));
      int dy = std::abs(int(cell[d].second) - int(cell[d - 1].second));
      EXPECT_EQ(dx + dy, 1) << "order " << order << " index " << d;
    }
  }
}

TEST(Hilbert, SixteenLevelsMatchTheLevelByLevelDefinition) {
  // The classic formulation (rotate the coordinates quadrant by quadrant) as the oracle for the
  // four-levels-at-a-time table used at order 16.
  auto reference = [](std::uint32_t x, std::uint32_t y) {
    std::uint32_t d = 0;
    for (std::uint32_t s = 1u << 15; s > 0; s >>= 1) {
      std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
      d += s * s * ((3 * rx) ^ ry);
      if (ry == 0) {
        if (rx == 1) {
          x = s - 1 - (x & (s - 1));
          y = s - 1 - (y & (s - 1));
        }
        std::swap(x, y);
      }
    }
    return d;
  };
  std::mt19937 rng(5);
  for (int i = 0; i < 100000; ++i) {
    std::uint32_t x = rng() & 0xffffu, y = rng() & 0xffffu;
    ASSERT_EQ(hilbert_index(x, y, 16), reference(x, y)) << x << " " << y;
  }
}

TEST(Hilbert, IsAPermutationAndAdjacentCellsAreConsecutive) {
  EXPECT_EQ(hilbert_index(0, 0, 1), 0u);
  EXPECT_EQ(hilbert_index(0, 1, 1), 1u);
  EXPECT_EQ(hilbert_index(1, 1, 1), 2u);
  EXPECT_EQ(hilbert_index(1, 0, 1), 3u);
  auto p = grid(30, 17);
  auto order = hilbert_order(p.data(), p.size());
  std::vector<std::int32_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], static_cast<std::int32_t>(i));
}

TEST(Delaunay, RandomPoints) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point> p(5000);
  for (auto& q : p) q = {u(rng), u(rng)};
  expect_valid(p, run(p));
}

TEST(Delaunay, ExactGridsAtUtmMagnitudes) {
  for (auto [step, x0, y0] : {std::tuple{1.0, 0.0, 0.0}, std::tuple{0.5, 636000.0, 5.2e6},
                              std::tuple{5.0, 178442.5, 329602.5}}) {
    auto p = grid(40, 23, step, x0, y0);
    auto t = run(p);
    expect_valid(p, t);
    EXPECT_EQ(t.size(), 2u * 39 * 22);
  }
}

TEST(Delaunay, SameTrianglesForShuffledInput) {
  auto p = grid(12, 9);
  auto key = [](const std::vector<Point>& pts, const Triangulation& t) {
    std::set<std::vector<double>> s;
    for (std::size_t i = 0; i < t.size(); ++i) {
      std::vector<std::pair<double, double>> v;
      for (int k = 0; k < 3; ++k) v.push_back({pts[t.triangles[3 * i + k]].x, pts[t.triangles[3 * i + k]].y});
      std::sort(v.begin(), v.end());
      s.insert({v[0].first, v[0].second, v[1].first, v[1].second, v[2].first, v[2].second});
    }
    return s;
  };
  auto reference = key(p, run(p));
  std::mt19937_64 rng(3);
  for (int r = 0; r < 5; ++r) {
    std::shuffle(p.begin(), p.end(), rng);
    EXPECT_EQ(key(p, run(p)), reference);
  }
}

TEST(Delaunay, CollinearPointsOnTheHullAreVertices) {
  std::vector<Point> p;
  for (int i = 0; i <= 10; ++i) p.push_back({double(i), 0.0});
  p.push_back({5.0, 3.0});
  auto t = run(p);
  expect_valid(p, t);
  EXPECT_EQ(t.size(), 10u);
}

TEST(Delaunay, CocircularPoints) {
  // The 12 lattice points on the circle x^2 + y^2 = 25, plus its centre.
  std::vector<Point> p = {{5, 0}, {-5, 0}, {0, 5}, {0, -5}, {3, 4}, {-3, 4}, {3, -4},
                          {-3, -4}, {4, 3}, {-4, 3}, {4, -3}, {-4, -3}};
  expect_valid(p, run(p));
  p.push_back({0, 0});
  expect_valid(p, run(p));
}

TEST(Delaunay, Errors) {
  EXPECT_THROW(run({{0, 0}, {1, 1}}), CollinearError);
  EXPECT_THROW(run({{0, 0}, {1, 1}, {2, 2}, {3, 3}}), CollinearError);
  EXPECT_THROW(run({{0, 0}, {1, 0}, {0, 1}, {1, 0}}), DuplicateError);
}

TEST(Progress, CancelStopsTheConstruction) {
  auto p = grid(300, 300);
  int calls = 0;
  Progress cancel_at_once([&](double) { return ++calls < 1; }, std::chrono::milliseconds(0));
  EXPECT_THROW(delaunay(p.data(), p.size(), cancel_at_once), Canceled);
  EXPECT_EQ(calls, 1);
}

TEST(TriangleOrders, MatchBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> coord(0, 20);
  std::vector<Point> p;
  std::set<std::pair<int, int>> seen;
  while (p.size() < 120) {
    int x = coord(rng), y = coord(rng);
    if (seen.insert({x, y}).second) p.push_back({double(x), double(y)});
  }
  std::uniform_int_distribution<int> pick(0, static_cast<int>(p.size()) - 1);
  std::vector<std::int32_t> tris;
  for (int i = 0; i < 400; ++i)
    for (int k = 0; k < 3; ++k) tris.push_back(pick(rng));
  Progress quiet;
  auto order = triangle_orders(p.data(), p.size(), tris.data(), tris.size() / 3, quiet);
  for (std::size_t t = 0; t < order.size(); ++t) {
    Point a = p[tris[3 * t]], b = p[tris[3 * t + 1]], c = p[tris[3 * t + 2]];
    int o = orient(a, b, c);
    if (o == 0) {
      EXPECT_EQ(order[t], -1);
      continue;
    }
    if (o < 0) std::swap(b, c);
    int brute = 0;
    for (const auto& q : p) brute += incircle(a, b, c, q) > 0;
    EXPECT_EQ(order[t], brute);
  }
}

TEST(ConvexHull, IncludesPointsInsideHullEdges) {
  auto p = grid(5, 4);
  EXPECT_EQ(hull_count(p), 14u);
}
