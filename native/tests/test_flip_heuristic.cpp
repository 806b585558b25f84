// Flip heuristic: the result is a valid order-k triangulation with no more local minima than the
// Delaunay triangulation, checked against brute-force orders and minima counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/flip_heuristic.hpp"

using namespace optimaltin;

namespace {

struct Terrain {
  std::vector<Point> xy;
  std::vector<double> z;
  std::vector<std::int32_t> rank;  // position in (z, index) order
  Triangulation dt;
};

Terrain make_terrain(std::vector<Point> xy, std::vector<double> z) {
  Terrain t{std::move(xy), std::move(z), {}, {}};
  std::vector<std::int32_t> by(t.z.size());
  std::iota(by.begin(), by.end(), 0);
  std::sort(by.begin(), by.end(), [&](std::int32_t a, std::int32_t b) {
    return t.z[a] != t.z[b] ? t.z[a] < t.z[b] : a < b;
  });
  t.rank.resize(by.size());
  for (std::size_t i = 0; i < by.size(); ++i) t.rank[by[i]] = static_cast<std::int32_t>(i);
  Progress quiet;
  t.dt = delaunay(t.xy.data(), t.xy.size(), quiet);
  return t;
}

Terrain random_terrain(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> xy(n);
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) {
    xy[i] = {u(rng), u(rng)};
    z[i] = u(rng);
  }
  return make_terrain(std::move(xy), std::move(z));
}

// Exact grid (cocircular cells) with small integer heights: many ties and plateaus.
Terrain grid_terrain(int nx, int ny, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> h(0, 5);
  std::vector<Point> xy;
  std::vector<double> z;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      xy.push_back({double(i), double(j)});
      z.push_back(h(rng));
    }
  return make_terrain(std::move(xy), std::move(z));
}

int brute_order(const std::vector<Point>& p, std::int32_t a, std::int32_t b, std::int32_t c) {
  int count = 0;
  for (const Point& q : p) count += incircle(p[a], p[b], p[c], q) > 0;
  return count;
}

std::vector<std::uint8_t> hull_vertices(const Triangulation& t, std::size_t n) {
  std::vector<std::uint8_t> hull(n, 0);
  for (std::size_t e = 0; e < t.halfedges.size(); ++e)
    if (t.halfedges[e] < 0) hull[t.triangles[e]] = 1;
  return hull;
}

std::size_t minima(const Terrain& s, const Triangulation& t, bool hull_minima) {
  std::size_t n = s.xy.size();
  std::vector<std::uint8_t> has_lower(n, 0);
  for (std::size_t e = 0; e < t.triangles.size(); ++e) {
    std::int32_t u = t.triangles[e], w = t.triangles[next_halfedge(static_cast<std::int32_t>(e))];
    if (s.rank[u] > s.rank[w]) has_lower[u] = 1;
    else has_lower[w] = 1;
  }
  auto hull = hull_vertices(s.dt, n);  // flips never change the hull
  std::size_t count = 0;
  for (std::size_t v = 0; v < n; ++v) count += !has_lower[v] && (hull_minima || !hull[v]);
  return count;
}

// Valid triangulation of the same points: ccw triangles, consistent twins, same hull edges,
// same triangle count, every triangle order <= k.
void expect_valid_order_k(const Terrain& s, const Triangulation& t, int k) {
  const auto& p = s.xy;
  ASSERT_EQ(t.size(), s.dt.size());
  ASSERT_EQ(t.halfedges.size(), t.triangles.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::int32_t a = t.triangles[3 * i], b = t.triangles[3 * i + 1], c = t.triangles[3 * i + 2];
    ASSERT_GT(orient(p[a], p[b], p[c]), 0) << "triangle " << i;
    ASSERT_LE(brute_order(p, a, b, c), k) << "triangle " << i;
  }
  std::set<std::pair<std::int32_t, std::int32_t>> hull_before, hull_after, edges;
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = t.halfedges[e];
    std::pair<std::int32_t, std::int32_t> ab{t.triangles[e], t.triangles[next_halfedge(e)]};
    ASSERT_TRUE(edges.insert(ab).second) << "half-edge repeated";
    if (f < 0) {
      hull_after.insert(ab);
      continue;
    }
    ASSERT_EQ(t.halfedges[f], e);
    ASSERT_EQ(t.triangles[f], ab.second);
    ASSERT_EQ(t.triangles[next_halfedge(f)], ab.first);
  }
  for (std::size_t e = 0; e < s.dt.triangles.size(); ++e)
    if (s.dt.halfedges[e] < 0)
      hull_before.insert({s.dt.triangles[e], s.dt.triangles[next_halfedge(static_cast<std::int32_t>(e))]});
  EXPECT_EQ(hull_before, hull_after);
}

// No single flip that the heuristic would take is left (brute-force orders and minima counts).
void expect_no_improving_single_flip(const Terrain& s, const Triangulation& t, int k,
                                     bool hull_minima) {
  std::size_t before = minima(s, t, hull_minima);
  Triangulation trial = t;
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto l = static_cast<std::int32_t>(i);
    std::int32_t f = t.halfedges[l];
    if (f < 0) continue;
    std::int32_t v = t.triangles[prev_halfedge(l)], a = t.triangles[l];
    std::int32_t b = t.triangles[next_halfedge(l)], c = t.triangles[prev_halfedge(f)];
    const auto& p = s.xy;
    if (orient(p[v], p[a], p[c]) <= 0 || orient(p[v], p[c], p[b]) <= 0) continue;
    if (brute_order(p, v, a, c) > k || brute_order(p, v, c, b) > k) continue;
    // Only the edge set matters for the count: replace ab by vc in a copy of the triangles.
    std::int32_t t0 = l - l % 3, t1 = f - f % 3;
    trial.triangles = t.triangles;
    trial.triangles[t0] = v, trial.triangles[t0 + 1] = a, trial.triangles[t0 + 2] = c;
    trial.triangles[t1] = v, trial.triangles[t1 + 1] = c, trial.triangles[t1 + 2] = b;
    EXPECT_GE(minima(s, trial, hull_minima), before) << "improving flip left at edge " << l;
  }
}

Triangulation run(const Terrain& s, int k, bool hull_minima, bool two_flips = true) {
  Progress quiet;
  return flip_minima_heuristic(s.xy.data(), s.rank.data(), s.xy.size(), s.dt, k, hull_minima,
                               quiet, two_flips);
}

}  // namespace

TEST(FlipHeuristic, RandomTerrainStaysOrderKWithFewerMinima) {
  for (unsigned seed : {1u, 2u}) {
    Terrain s = random_terrain(600, seed);
    std::size_t dt_minima = minima(s, s.dt, false);
    for (int k = 1; k <= 4; ++k)
      for (bool two_flips : {false, true}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " k " + std::to_string(k) +
                     (two_flips ? " two flips" : " single flips"));
        Triangulation t = run(s, k, false, two_flips);
        expect_valid_order_k(s, t, k);
        std::size_t got = minima(s, t, false);
        EXPECT_LT(got, dt_minima);  // random z: plenty of room at k >= 1
        expect_no_improving_single_flip(s, t, k, false);
      }
  }
}

TEST(FlipHeuristic, HullMinimaAreCountedWhenAsked) {
  Terrain s = random_terrain(500, 7);
  for (int k : {1, 3}) {
    Triangulation t = run(s, k, true);
    expect_valid_order_k(s, t, k);
    EXPECT_LT(minima(s, t, true), minima(s, s.dt, true));
    expect_no_improving_single_flip(s, t, k, true);
  }
}

TEST(FlipHeuristic, IntegerGridWithPlateaus) {
  Terrain s = grid_terrain(23, 19, 3);
  for (bool hull_minima : {false, true})
    for (int k = 0; k <= 4; ++k) {
      SCOPED_TRACE("k " + std::to_string(k));
      Triangulation t = run(s, k, hull_minima);
      expect_valid_order_k(s, t, k);
      EXPECT_LE(minima(s, t, hull_minima), minima(s, s.dt, hull_minima));
      expect_no_improving_single_flip(s, t, k, hull_minima);
    }
  // On an exact grid both diagonals of a cell are order 0: k = 0 already helps.
  EXPECT_LT(minima(s, run(s, 0, false), false), minima(s, s.dt, false));
}

TEST(FlipHeuristic, OrderZeroChangesNothingOnGenericPoints) {
  Terrain s = random_terrain(800, 11);
  Triangulation t = run(s, 0, false);
  EXPECT_EQ(t.triangles, s.dt.triangles);
  EXPECT_EQ(t.halfedges, s.dt.halfedges);
}

TEST(FlipHeuristic, RejectsInputThatIsNotDelaunay) {
  Terrain s = random_terrain(300, 5);
  Triangulation flipped = run(s, 3, false);
  ASSERT_NE(flipped.triangles, s.dt.triangles);
  Progress quiet;
  EXPECT_THROW(flip_minima_heuristic(s.xy.data(), s.rank.data(), s.xy.size(), flipped, 3, false,
                                     quiet),
               std::invalid_argument);
  std::vector<std::int32_t> bad_rank(s.rank.size(), 0);
  EXPECT_THROW(flip_minima_heuristic(s.xy.data(), bad_rank.data(), s.xy.size(), s.dt, 3, false,
                                     quiet),
               std::invalid_argument);
  EXPECT_THROW(run(s, -1, false), std::invalid_argument);
}

TEST(FlipHeuristic, SeedsChooseWhereItStarts) {
  Terrain s = random_terrain(700, 17);
  Progress quiet;
  auto seeded = [&](const std::vector<std::int32_t>& seeds) {
    return flip_minima_heuristic(s.xy.data(), s.rank.data(), s.xy.size(), s.dt, 3, false, quiet,
                                 true, &seeds);
  };
  std::vector<std::int32_t> all(s.xy.size()), left;
  for (std::size_t v = 0; v < all.size(); ++v) {
    all[v] = static_cast<std::int32_t>(v);
    if (s.xy[v].x < 0.5) left.push_back(static_cast<std::int32_t>(v));
  }
  Triangulation everywhere = run(s, 3, false);
  EXPECT_EQ(seeded(all).triangles, everywhere.triangles);
  Triangulation nowhere = seeded({});
  EXPECT_EQ(nowhere.triangles, s.dt.triangles);
  EXPECT_EQ(nowhere.halfedges, s.dt.halfedges);
  // Only the left half is worked on: its minima go down, the right half keeps most of its own.
  Triangulation half = seeded(left);
  expect_valid_order_k(s, half, 3);
  auto minima_where = [&](const Triangulation& t, bool left_side) {
    std::vector<std::uint8_t> lower(s.xy.size(), 0);
    for (std::size_t i = 0; i < t.triangles.size(); ++i) {
      std::int32_t a = t.triangles[i], b = t.triangles[next_halfedge(static_cast<std::int32_t>(i))];
      lower[s.rank[a] > s.rank[b] ? a : b] = 1;
    }
    auto hull = hull_vertices(t, s.xy.size());
    std::size_t count = 0;
    for (std::size_t v = 0; v < s.xy.size(); ++v)
      count += !lower[v] && !hull[v] && (s.xy[v].x < 0.5) == left_side;
    return count;
  };
  EXPECT_LT(minima_where(half, true), minima_where(s.dt, true));
  EXPECT_GT(minima_where(half, false), minima_where(everywhere, false));
  std::vector<std::int32_t> bad = {static_cast<std::int32_t>(s.xy.size())};
  EXPECT_THROW(seeded(bad), std::invalid_argument);
}

TEST(FlipHeuristic, CancelIsHonoured) {
  Terrain s = random_terrain(20000, 13);
  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(flip_minima_heuristic(s.xy.data(), s.rank.data(), s.xy.size(), s.dt, 3, false,
                                     cancel),
               Canceled);
}
