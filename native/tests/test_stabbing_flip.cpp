// Stabbing flip heuristic: valid triangulations of the same points, never a higher stabbing
// number, segment-tree loads equal to a brute-force recount, no move of either phase left
// (brute force), order <= k, determinism; on tiny sets the result is compared with the true
// minimum over all triangulations (reported, not asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/stabbing_flip.hpp"
#include "optimaltin/stabs.hpp"

using namespace optimaltin;

namespace {

std::vector<Point> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(n);
  for (auto& q : p) q = {u(rng), u(rng)};
  return p;
}

// Small integer coordinates: many equal x and y (shared ranks), collinear and cocircular sets.
std::vector<Point> integer_points(std::size_t n, int range, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, range);
  std::set<std::pair<int, int>> seen;
  std::vector<Point> p;
  while (p.size() < n) {
    int x = u(rng), y = u(rng);
    if (seen.insert({x, y}).second) p.push_back({double(x), double(y)});
  }
  return p;
}

std::vector<Point> grid_points(int nx, int ny) {
  std::vector<Point> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) p.push_back({double(i), double(j)});
  return p;
}

Triangulation dt_of(const std::vector<Point>& p) {
  Progress quiet;
  return delaunay(p.data(), p.size(), quiet);
}

Triangulation run(const std::vector<Point>& p, const Triangulation& start, int k = -1,
                  const Triangulation* dt = nullptr, StabbingFlipStats* stats = nullptr) {
  Progress quiet;
  return stabbing_flip(p.data(), p.size(), start, k, dt, quiet, stats);
}

using Edge = std::pair<std::int32_t, std::int32_t>;

std::vector<Edge> edges_of(const Triangulation& t) {
  std::set<Edge> s;
  for (std::size_t e = 0; e < t.triangles.size(); ++e) {
    std::int32_t a = t.triangles[e], b = t.triangles[next_halfedge(static_cast<std::int32_t>(e))];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return {s.begin(), s.end()};
}

// Loads by definition: per stab, the edges whose endpoints lie strictly on both sides.
std::vector<std::int32_t> brute_loads(const std::vector<Point>& p, const std::vector<Edge>& edges,
                                      int axis) {
  StabAxis s = stab_axis(p.data(), p.size(), axis);
  std::vector<std::int32_t> load(s.stabs(), 0);
  for (std::size_t g = 0; g < load.size(); ++g) {
    double line = 0.5 * (s.values[g] + s.values[g + 1]);
    for (const Edge& e : edges) {
      double u = axis == 0 ? p[e.first].x : p[e.first].y, w = axis == 0 ? p[e.second].x : p[e.second].y;
      load[g] += std::min(u, w) < line && line < std::max(u, w);
    }
  }
  return load;
}

std::int32_t brute_stabbing(const std::vector<Point>& p, const std::vector<Edge>& edges) {
  std::int32_t best = 0;
  for (int a = 0; a < 2; ++a)
    for (std::int32_t l : brute_loads(p, edges, a)) best = std::max(best, l);
  return best;
}

int brute_order(const std::vector<Point>& p, std::int32_t a, std::int32_t b, std::int32_t c) {
  int count = 0;
  for (const Point& q : p) count += incircle(p[a], p[b], p[c], q) > 0;
  return count;
}

// Valid triangulation of the same points as `start`: ccw triangles, consistent twins, every
// half-edge once, the same hull, the same number of triangles.
void expect_valid(const std::vector<Point>& p, const Triangulation& start, const Triangulation& t) {
  ASSERT_EQ(t.size(), start.size());
  ASSERT_EQ(t.halfedges.size(), t.triangles.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    ASSERT_GT(orient(p[t.triangles[3 * i]], p[t.triangles[3 * i + 1]], p[t.triangles[3 * i + 2]]), 0);
  std::set<Edge> half, hull_before, hull_after;
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    Edge ab{t.triangles[e], t.triangles[next_halfedge(e)]};
    ASSERT_TRUE(half.insert(ab).second) << "half-edge repeated";
    std::int32_t f = t.halfedges[e];
    if (f < 0) {
      hull_after.insert(ab);
      continue;
    }
    ASSERT_EQ(t.halfedges[f], e);
    ASSERT_EQ(t.triangles[f], ab.second);
    ASSERT_EQ(t.triangles[next_halfedge(f)], ab.first);
  }
  for (std::size_t e = 0; e < start.triangles.size(); ++e)
    if (start.halfedges[e] < 0)
      hull_before.insert({start.triangles[e], start.triangles[next_halfedge(static_cast<std::int32_t>(e))]});
  EXPECT_EQ(hull_before, hull_after);
}

// No move of either phase is left: brute-force loads, every interior edge tried.
void expect_no_move_left(const std::vector<Point>& p, const Triangulation& t, int k) {
  std::vector<Edge> edges = edges_of(t);
  StabAxis axis[2] = {stab_axis(p.data(), p.size(), 0), stab_axis(p.data(), p.size(), 1)};
  std::vector<std::int32_t> load[2] = {brute_loads(p, edges, 0), brute_loads(p, edges, 1)};
  std::int32_t m = 0;
  for (auto& l : load)
    for (std::int32_t v : l) m = std::max(m, v);
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = t.halfedges[e];
    if (f < e) continue;
    std::int32_t v = t.triangles[prev_halfedge(e)], a = t.triangles[e];
    std::int32_t b = t.triangles[next_halfedge(e)], c = t.triangles[prev_halfedge(f)];
    if (orient(p[v], p[a], p[c]) <= 0 || orient(p[v], p[c], p[b]) <= 0) continue;
    if (k >= 0 && (brute_order(p, v, a, c) > k || brute_order(p, v, c, b) > k)) continue;
    bool lowers_max = false, raises_high = false, raises_any = false, same_box = true;
    for (int x = 0; x < 2; ++x) {
      std::int32_t olo, ohi, nlo, nhi;
      axis[x].crossed(a, b, olo, ohi);
      axis[x].crossed(v, c, nlo, nhi);
      same_box = same_box && olo == nlo && ohi == nhi;
      for (std::int32_t g = 0; g < static_cast<std::int32_t>(load[x].size()); ++g) {
        int change = int(nlo <= g && g < nhi) - int(olo <= g && g < ohi);
        if (change < 0 && load[x][g] == m) lowers_max = true;
        if (change > 0) raises_any = true;
        if (change > 0 && load[x][g] + 1 > m - 1) raises_high = true;
      }
    }
    EXPECT_FALSE(lowers_max && !raises_high) << "phase 1 move left at edge " << a << "-" << b;
    EXPECT_FALSE(!raises_any && !same_box) << "phase 2 move left at edge " << a << "-" << b;
  }
}

// Random flips of strictly convex quads: an arbitrary start triangulation.
Triangulation scramble(const std::vector<Point>& p, Triangulation t, int flips, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, t.triangles.size() - 1);
  for (int done = 0; done < flips;) {
    auto e = static_cast<std::int32_t>(pick(rng));
    std::int32_t f = t.halfedges[e];
    if (f < 0) continue;
    std::int32_t v = t.triangles[prev_halfedge(e)], a = t.triangles[e];
    std::int32_t b = t.triangles[next_halfedge(e)], c = t.triangles[prev_halfedge(f)];
    if (orient(p[v], p[a], p[c]) <= 0 || orient(p[v], p[c], p[b]) <= 0) continue;
    std::int32_t t0 = e - e % 3, t1 = f - f % 3;
    std::int32_t va = t.halfedges[prev_halfedge(e)], bv = t.halfedges[next_halfedge(e)];
    std::int32_t ac = t.halfedges[next_halfedge(f)], cb = t.halfedges[prev_halfedge(f)];
    auto link = [&](std::int32_t x, std::int32_t y) {
      t.halfedges[x] = y;
      if (y >= 0) t.halfedges[y] = x;
    };
    t.triangles[t0] = v, t.triangles[t0 + 1] = a, t.triangles[t0 + 2] = c;
    t.triangles[t1] = v, t.triangles[t1 + 1] = c, t.triangles[t1 + 2] = b;
    link(t0, va), link(t0 + 1, ac), link(t0 + 2, t1), link(t1 + 1, cb), link(t1 + 2, bv);
    ++done;
  }
  return t;
}

// Smallest stabbing number over all triangulations: every maximal plane graph of the segments
// through no other point, found by include/exclude recursion pruned by the edge count
// 3n - 3 - h (h = points on the hull boundary) that every triangulation has.
struct Exhaustive {
  const std::vector<Point>& p;
  std::vector<Edge> segments, chosen;
  std::size_t target;
  std::int32_t best = 1 << 30;
  std::size_t triangulations = 0;

  static bool proper_cross(const std::vector<Point>& p, Edge s, Edge t) {
    return orient(p[s.first], p[s.second], p[t.first]) * orient(p[s.first], p[s.second], p[t.second]) < 0 &&
           orient(p[t.first], p[t.second], p[s.first]) * orient(p[t.first], p[t.second], p[s.second]) < 0;
  }

  Exhaustive(const std::vector<Point>& pts, std::size_t hull_points) : p(pts) {
    std::size_t n = p.size();
    target = 3 * n - 3 - hull_points;
    for (std::int32_t a = 0; a < std::int32_t(n); ++a)
      for (std::int32_t b = a + 1; b < std::int32_t(n); ++b) {
        bool blocked = false;
        for (std::int32_t c = 0; c < std::int32_t(n) && !blocked; ++c)
          blocked = c != a && c != b && orient(p[a], p[b], p[c]) == 0 && strictly_between(p[a], p[b], p[c]);
        if (!blocked) segments.push_back({a, b});
      }
    recurse(0);
  }

  void recurse(std::size_t i) {
    if (chosen.size() == target) {
      ++triangulations;
      best = std::min(best, brute_stabbing(p, chosen));
      return;
    }
    if (i == segments.size() || chosen.size() + (segments.size() - i) < target) return;
    bool free = std::none_of(chosen.begin(), chosen.end(),
                             [&](const Edge& c) { return proper_cross(p, c, segments[i]); });
    if (free) {
      chosen.push_back(segments[i]);
      recurse(i + 1);
      chosen.pop_back();
    }
    recurse(i + 1);
  }
};

std::size_t hull_points(const Triangulation& t) {
  std::set<std::int32_t> h;
  for (std::size_t e = 0; e < t.halfedges.size(); ++e)
    if (t.halfedges[e] < 0) h.insert(t.triangles[e]);
  return h.size();
}

}  // namespace

TEST(StabbingFlip, RandomSetsNeverWorseAndTreesMatchRecount) {
  for (std::size_t n : {20u, 150u, 800u})
    for (unsigned seed : {1u, 2u, 3u}) {
      SCOPED_TRACE("n " + std::to_string(n) + " seed " + std::to_string(seed));
      auto p = random_points(n, seed);
      Triangulation dt = dt_of(p);
      StabbingFlipStats stats;
      Triangulation t = run(p, dt, -1, nullptr, &stats);
      expect_valid(p, dt, t);
      std::vector<Edge> edges = edges_of(t);
      std::int32_t before = brute_stabbing(p, edges_of(dt)), after = brute_stabbing(p, edges);
      EXPECT_LE(after, before);
      if (n >= 150) EXPECT_LT(after, before);  // Delaunay leaves room on random sets
      EXPECT_EQ(stats.start_stabbing, before);
      EXPECT_EQ(stats.final_stabbing, after);
      EXPECT_EQ(stats.loads[0], brute_loads(p, edges, 0));
      EXPECT_EQ(stats.loads[1], brute_loads(p, edges, 1));
      EXPECT_EQ(stats.loads[0], stab_loads(stab_axis(p.data(), n, 0), t));
      expect_no_move_left(p, t, -1);
    }
}

TEST(StabbingFlip, DegenerateSetsAndArbitraryStarts) {
  std::vector<std::vector<Point>> sets = {grid_points(9, 7), grid_points(2, 12),
                                          integer_points(120, 12, 4), integer_points(300, 40, 5),
                                          random_points(300, 6)};
  std::size_t phase2 = 0;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    SCOPED_TRACE("set " + std::to_string(i));
    const auto& p = sets[i];
    Triangulation dt = dt_of(p);
    for (int flips : {0, 50, 400}) {
      Triangulation start = scramble(p, dt, flips, 7 + flips);
      StabbingFlipStats stats;
      Triangulation t = run(p, start, -1, nullptr, &stats);
      expect_valid(p, start, t);
      std::vector<Edge> edges = edges_of(t);
      EXPECT_LE(brute_stabbing(p, edges), brute_stabbing(p, edges_of(start)));
      EXPECT_EQ(stats.loads[0], brute_loads(p, edges, 0));
      EXPECT_EQ(stats.loads[1], brute_loads(p, edges, 1));
      expect_no_move_left(p, t, -1);
      phase2 += stats.phase2_flips;
    }
  }
  EXPECT_GT(phase2, 0u);  // scrambled starts leave long edges that phase 2 shortens
}

TEST(StabbingFlip, OrderKKeepsEveryTriangleWithinK) {
  for (unsigned seed : {11u, 12u}) {
    auto p = random_points(400, seed);
    Triangulation dt = dt_of(p);
    for (int k : {0, 1, 2, 4}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " k " + std::to_string(k));
      Triangulation t = run(p, dt, k, &dt);
      expect_valid(p, dt, t);
      for (std::size_t i = 0; i < t.size(); ++i)
        ASSERT_LE(brute_order(p, t.triangles[3 * i], t.triangles[3 * i + 1], t.triangles[3 * i + 2]), k);
      std::int32_t s = brute_stabbing(p, edges_of(t));
      if (k == 0) EXPECT_EQ(t.triangles, dt.triangles);  // generic points: no order-0 flip
      EXPECT_LE(s, brute_stabbing(p, edges_of(dt)));
      expect_no_move_left(p, t, k);
      std::printf("[ stabbing ] n 400 seed %u k %d: Delaunay %d -> %d\n", seed, k,
                  brute_stabbing(p, edges_of(dt)), s);
    }
  }
  // Exact grid: both diagonals of a cell have order 0, so k = 0 may flip.
  auto g = grid_points(8, 8);
  Triangulation dt = dt_of(g);
  Triangulation t = run(g, dt, 0, &dt);
  expect_valid(g, dt, t);
  for (std::size_t i = 0; i < t.size(); ++i)
    ASSERT_EQ(brute_order(g, t.triangles[3 * i], t.triangles[3 * i + 1], t.triangles[3 * i + 2]), 0);
  expect_no_move_left(g, t, 0);
}

TEST(StabbingFlip, Deterministic) {
  auto p = random_points(3000, 21);
  Triangulation dt = dt_of(p);
  Triangulation a = run(p, dt), b = run(p, dt);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.halfedges, b.halfedges);
  Triangulation c = run(p, dt, 2, &dt), d = run(p, dt, 2, &dt);
  EXPECT_EQ(c.triangles, d.triangles);
}

TEST(StabbingFlip, TinySetsAgainstTheTrueMinimum) {
  int gap_total = 0, sets = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::size_t n = 5 + seed % 4;  // 5..8 points
    auto p = seed % 3 == 0 ? integer_points(n, 4, seed) : random_points(n, 100 + seed);
    Triangulation dt = dt_of(p);
    Exhaustive all(p, hull_points(dt));
    Triangulation t = run(p, dt);
    std::int32_t flip = brute_stabbing(p, edges_of(t)), delaunay = brute_stabbing(p, edges_of(dt));
    ASSERT_GE(all.triangulations, 1u);
    EXPECT_LE(all.best, delaunay);
    EXPECT_GE(flip, all.best);  // sanity of the enumeration
    std::printf("[ stabbing ] n %zu seed %u: %zu triangulations, minimum %d, Delaunay %d, flip %d\n",
                n, seed, all.triangulations, all.best, delaunay, flip);
    gap_total += flip - all.best;
    ++sets;
  }
  std::printf("[ stabbing ] flip above the minimum by %d in total over %d sets\n", gap_total, sets);
}

TEST(StabbingFlip, RejectsBadInput) {
  auto p = random_points(200, 31);
  Triangulation dt = dt_of(p);
  Progress quiet;
  EXPECT_THROW(run(p, dt, -2), std::invalid_argument);
  EXPECT_THROW(run(p, dt, 1, nullptr), std::invalid_argument);  // k >= 0 needs dt
  Triangulation flipped = run(p, dt);
  ASSERT_NE(flipped.triangles, dt.triangles);
  EXPECT_THROW(run(p, dt, 1, &flipped), std::invalid_argument);  // dt is not Delaunay
  Triangulation bad = dt;
  bad.triangles[4] = static_cast<std::int32_t>(p.size());
  EXPECT_THROW(run(p, bad), std::invalid_argument);
  bad = dt;
  std::size_t e = 0;
  while (bad.halfedges[e] < 0) ++e;
  bad.halfedges[e] = -1;
  EXPECT_THROW(run(p, bad), std::invalid_argument);
  bad = dt;
  bad.halfedges.pop_back();
  EXPECT_THROW(run(p, bad), std::invalid_argument);
  bad = dt;
  std::swap(bad.triangles[0], bad.triangles[1]);  // clockwise
  EXPECT_THROW(run(p, bad), std::invalid_argument);
  auto dup = p;
  dup[5] = dup[6];
  EXPECT_THROW(stabbing_flip(dup.data(), dup.size(), dt, -1, nullptr, quiet), std::invalid_argument);
}

TEST(StabbingFlip, CancelIsHonoured) {
  auto p = random_points(20000, 41);
  Triangulation dt = dt_of(p);
  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(stabbing_flip(p.data(), p.size(), dt, -1, nullptr, cancel), Canceled);
}
