// BER-style greedy: a valid triangulation of all points containing every inserted edge; the
// inserted sequence equals a naive re-implementation of the definition (all scores recomputed
// from scratch every step); candidates through points or crossing are never inserted;
// deterministic; stabbing numbers reported against Delaunay and the true minimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/stabbing_flip.hpp"
#include "optimaltin/stabbing_greedy.hpp"
#include "optimaltin/stabs.hpp"

using namespace optimaltin;

namespace {

using Edge = std::pair<std::int32_t, std::int32_t>;

std::vector<Point> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(n);
  for (auto& q : p) q = {u(rng), u(rng)};
  return p;
}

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

std::vector<std::int32_t> all_pairs(std::size_t n) {
  std::vector<std::int32_t> c;
  for (std::int32_t a = 0; a < std::int32_t(n); ++a)
    for (std::int32_t b = a + 1; b < std::int32_t(n); ++b) c.push_back(b), c.push_back(a);
  return c;
}

// Delaunay edges plus the other diagonal of every strictly convex Delaunay quad.
std::vector<std::int32_t> delaunay_candidates(const std::vector<Point>& p, const Triangulation& dt) {
  std::vector<std::int32_t> c;
  for (std::size_t i = 0; i < dt.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = dt.halfedges[e];
    if (f >= 0 && f < e) continue;
    std::int32_t a = dt.triangles[e], b = dt.triangles[next_halfedge(e)];
    c.push_back(a), c.push_back(b);
    if (f < 0) continue;
    std::int32_t v = dt.triangles[prev_halfedge(e)], w = dt.triangles[prev_halfedge(f)];
    if (orient(p[v], p[a], p[w]) > 0 && orient(p[v], p[w], p[b]) > 0) c.push_back(v), c.push_back(w);
  }
  return c;
}

std::vector<Edge> edges_of(const Triangulation& t) {
  std::set<Edge> s;
  for (std::size_t e = 0; e < t.triangles.size(); ++e) {
    std::int32_t a = t.triangles[e], b = t.triangles[next_halfedge(static_cast<std::int32_t>(e))];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return {s.begin(), s.end()};
}

std::int32_t stabbing(const std::vector<Point>& p, const Triangulation& t) {
  return stabbing_number(p.data(), p.size(), t);
}

struct Greedy {
  Triangulation t;
  StabbingGreedyStats stats;
};

Greedy run(const std::vector<Point>& p, const std::vector<std::int32_t>& candidates,
        std::vector<std::int32_t> base_v = {}, std::vector<std::int32_t> base_h = {}) {
  if (base_v.empty()) base_v.assign(stab_axis(p.data(), p.size(), 0).stabs(), 0);
  if (base_h.empty()) base_h.assign(stab_axis(p.data(), p.size(), 1).stabs(), 0);
  Progress quiet;
  Greedy r;
  r.t = stabbing_greedy(p.data(), p.size(), candidates.data(), candidates.size() / 2,
                        base_v.data(), base_h.data(), quiet, &r.stats);
  return r;
}

bool proper_cross(const std::vector<Point>& p, Edge s, Edge t) {
  return orient(p[s.first], p[s.second], p[t.first]) * orient(p[s.first], p[s.second], p[t.second]) < 0 &&
         orient(p[t.first], p[t.second], p[s.first]) * orient(p[t.first], p[t.second], p[s.second]) < 0;
}

bool through_point(const std::vector<Point>& p, Edge s) {
  for (std::int32_t c = 0; c < std::int32_t(p.size()); ++c)
    if (c != s.first && c != s.second && orient(p[s.first], p[s.second], p[c]) == 0 &&
        strictly_between(p[s.first], p[s.second], p[c]))
      return true;
  return false;
}

// A triangulation of all the points: ccw triangles, consistent twins, Euler count, every point a
// vertex, and no two edges crossing.
void expect_triangulation(const std::vector<Point>& p, const Triangulation& t) {
  std::size_t hull = 0;
  std::set<std::int32_t> used(t.triangles.begin(), t.triangles.end());
  ASSERT_EQ(used.size(), p.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    ASSERT_GT(orient(p[t.triangles[3 * i]], p[t.triangles[3 * i + 1]], p[t.triangles[3 * i + 2]]), 0);
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = t.halfedges[e];
    if (f < 0) {
      ++hull;
      continue;
    }
    ASSERT_EQ(t.halfedges[f], e);
    ASSERT_EQ(t.triangles[f], t.triangles[next_halfedge(e)]);
    ASSERT_EQ(t.triangles[next_halfedge(f)], t.triangles[e]);
  }
  ASSERT_EQ(t.size() + hull + 2, 2 * p.size());
  if (p.size() <= 300) {
    auto edges = edges_of(t);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      ASSERT_FALSE(through_point(p, edges[i]));
      for (std::size_t j = i + 1; j < edges.size(); ++j) ASSERT_FALSE(proper_cross(p, edges[i], edges[j]));
    }
  }
}

void expect_contains_inserted(const Triangulation& t, const std::vector<std::int32_t>& inserted) {
  auto edges = edges_of(t);
  std::set<Edge> have(edges.begin(), edges.end());
  for (std::size_t i = 0; i < inserted.size(); i += 2)
    EXPECT_TRUE(have.count({std::min(inserted[i], inserted[i + 1]), std::max(inserted[i], inserted[i + 1])}))
        << "inserted edge " << inserted[i] << "-" << inserted[i + 1] << " missing";
}

// The greedy by its definition, without any data structure: every step scores every live
// candidate from scratch (ends(S) recounted), takes the least (score, exact length, index) and
// inserts it unless it crosses an inserted edge or passes through a point (then drops it).
std::vector<std::int32_t> naive_greedy(const std::vector<Point>& p, const std::vector<std::int32_t>& c,
                                       const std::vector<std::int32_t>& base_v,
                                       const std::vector<std::int32_t>& base_h) {
  StabAxis axis[2] = {stab_axis(p.data(), p.size(), 0), stab_axis(p.data(), p.size(), 1)};
  const std::vector<std::int32_t>* base[2] = {&base_v, &base_h};
  std::vector<Edge> inserted;
  auto lb_after = [&](Edge e) {
    std::int32_t best = 0;
    for (int x = 0; x < 2; ++x) {
      std::int32_t lo, hi;
      axis[x].crossed(e.first, e.second, lo, hi);
      for (std::int32_t g = lo; g < hi; ++g) {
        std::set<std::int32_t> ends;
        for (Edge f : inserted) {
          std::int32_t l, h;
          axis[x].crossed(f.first, f.second, l, h);
          if (l <= g && g < h) ends.insert(f.first), ends.insert(f.second);
        }
        ends.insert(e.first), ends.insert(e.second);
        best = std::max({best, (*base[x])[g], std::int32_t(ends.size()) - 1});
      }
    }
    return best;
  };
  auto len2_less = [&](Edge a, Edge b) {
    detail::Kernel k;
    return k.compare_distance_2_object()(detail::cgal(p[a.first]), detail::cgal(p[a.second]),
                                         detail::cgal(p[b.first]), detail::cgal(p[b.second])) == CGAL::SMALLER;
  };
  std::vector<std::uint8_t> live(c.size() / 2, 1);
  std::vector<std::int32_t> out;
  for (;;) {
    std::int32_t pick = -1, pick_score = 0;
    for (std::size_t i = 0; i < live.size(); ++i) {
      if (!live[i]) continue;
      Edge e{c[2 * i], c[2 * i + 1]};
      std::int32_t s = lb_after(e);
      Edge q = pick < 0 ? e : Edge{c[2 * pick], c[2 * pick + 1]};
      if (pick < 0 || s < pick_score || (s == pick_score && len2_less(e, q))) pick = std::int32_t(i), pick_score = s;
    }
    if (pick < 0) return out;
    live[pick] = 0;
    Edge e{c[2 * pick], c[2 * pick + 1]};
    bool ok = !through_point(p, e);
    for (Edge f : inserted)
      ok = ok && !proper_cross(p, e, f) && !(std::minmax(e.first, e.second) == std::minmax(f.first, f.second));
    if (!ok) continue;
    inserted.push_back(e);
    out.push_back(e.first), out.push_back(e.second);
  }
}

}  // namespace

TEST(StabbingGreedy, AllPairsMatchTheDefinition) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::size_t n = 6 + 3 * seed;  // 9..24 points
    auto p = seed % 2 ? random_points(n, seed) : integer_points(n, 6, seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto c = all_pairs(n);
    std::vector<std::int32_t> bv(stab_axis(p.data(), n, 0).stabs()), bh(stab_axis(p.data(), n, 1).stabs());
    std::mt19937 rng(seed);
    for (auto& b : bv) b = int(rng() % 3);  // some non-zero bounds too
    for (auto& b : bh) b = int(rng() % 3);
    for (bool zero : {true, false}) {
      std::vector<std::int32_t> v = zero ? std::vector<std::int32_t>(bv.size(), 0) : bv;
      std::vector<std::int32_t> h = zero ? std::vector<std::int32_t>(bh.size(), 0) : bh;
      Greedy r = run(p, c, v, h);
      expect_triangulation(p, r.t);
      expect_contains_inserted(r.t, r.stats.inserted);
      EXPECT_EQ(r.stats.inserted, naive_greedy(p, c, v, h));
    }
  }
}

TEST(StabbingGreedy, ReasonableOnSmallSetsWithAllPairs) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    auto p = random_points(40, 50 + seed);
    Progress quiet;
    Triangulation dt = delaunay(p.data(), p.size(), quiet);
    Greedy r = run(p, all_pairs(p.size()));
    expect_triangulation(p, r.t);
    expect_contains_inserted(r.t, r.stats.inserted);
    Triangulation flipped = stabbing_flip(p.data(), p.size(), r.t, -1, nullptr, quiet);
    std::int32_t g = stabbing(p, r.t), d = stabbing(p, dt), f = stabbing(p, flipped);
    std::printf("[ stabbing ] n 40 seed %u all pairs: Delaunay %d, greedy %d (bound %d), greedy+flip %d\n",
                seed, d, g, r.stats.lower_bound, f);
    EXPECT_LE(g, d + 1);  // reasonable: about as good as Delaunay or better
    EXPECT_LE(f, g);
    EXPECT_GE(g, r.stats.lower_bound);  // the bound holds for any completion
  }
}

TEST(StabbingGreedy, DelaunayCandidatesAndDegenerateSets) {
  std::vector<std::vector<Point>> sets = {random_points(2000, 3), integer_points(200, 15, 4),
                                          integer_points(250, 400, 5)};
  for (int x = 0; x < 10; ++x)  // a grid: equal ranks, cocircular cells, collinear hull
    for (int y = 0; y < 8; ++y) sets.back().push_back({1000.0 + x, 1000.0 + y});
  for (std::size_t i = 0; i < sets.size(); ++i) {
    SCOPED_TRACE("set " + std::to_string(i));
    const auto& p = sets[i];
    Progress quiet;
    Triangulation dt = delaunay(p.data(), p.size(), quiet);
    auto c = delaunay_candidates(p, dt);
    Greedy r = run(p, c);
    expect_triangulation(p, r.t);
    expect_contains_inserted(r.t, r.stats.inserted);
    EXPECT_GE(stabbing(p, r.t), r.stats.lower_bound);
    Greedy again = run(p, c);
    EXPECT_EQ(r.t.triangles, again.t.triangles);
    EXPECT_EQ(r.t.halfedges, again.t.halfedges);
    std::printf("[ stabbing ] set %zu (n %zu): Delaunay %d, greedy %d\n", i, p.size(),
                stabbing(p, dt), stabbing(p, r.t));
  }
}

TEST(StabbingGreedy, NeverInsertsThroughPointsOrCrossings) {
  // Collinear rows: many all-pairs candidates pass through points.
  std::vector<Point> p;
  for (int i = 0; i < 6; ++i) p.push_back({double(i), 0.0}), p.push_back({double(i), 2.0});
  p.push_back({2.5, 1.0});
  Greedy r = run(p, all_pairs(p.size()));
  expect_triangulation(p, r.t);
  for (std::size_t i = 0; i < r.stats.inserted.size(); i += 2) {
    Edge e{r.stats.inserted[i], r.stats.inserted[i + 1]};
    EXPECT_FALSE(through_point(p, e));
    for (std::size_t j = 0; j < i; j += 2)
      EXPECT_FALSE(proper_cross(p, e, {r.stats.inserted[j], r.stats.inserted[j + 1]}));
  }
  EXPECT_GT(r.stats.through_point, 0u);
  EXPECT_GT(r.stats.crossing, 0u);
  // No candidates at all: the plain constrained (= unconstrained) Delaunay completion.
  Greedy empty = run(p, {});
  expect_triangulation(p, empty.t);
  EXPECT_TRUE(empty.stats.inserted.empty());
}

TEST(StabbingGreedy, RejectsBadInput) {
  auto p = random_points(30, 9);
  auto c = all_pairs(p.size());
  std::vector<std::int32_t> zeros_v(stab_axis(p.data(), p.size(), 0).stabs(), 0);
  std::vector<std::int32_t> zeros_h(stab_axis(p.data(), p.size(), 1).stabs(), 0);
  Progress quiet;
  auto call = [&](const std::vector<Point>& q, const std::vector<std::int32_t>& cand,
                  const std::vector<std::int32_t>& bv) {
    return stabbing_greedy(q.data(), q.size(), cand.data(), cand.size() / 2, bv.data(), zeros_h.data(), quiet);
  };
  auto bad = c;
  bad[3] = 30;
  EXPECT_THROW(call(p, bad, zeros_v), std::invalid_argument);
  bad = c;
  bad[3] = bad[2];
  EXPECT_THROW(call(p, bad, zeros_v), std::invalid_argument);
  auto negative = zeros_v;
  negative[4] = -1;
  EXPECT_THROW(call(p, c, negative), std::invalid_argument);
  auto huge = zeros_v;
  huge[4] = 1 << 30;
  EXPECT_THROW(call(p, c, huge), std::invalid_argument);
  auto dup = p;
  dup[3] = dup[7];
  EXPECT_THROW(call(dup, c, zeros_v), DuplicateError);
  std::vector<Point> line;
  for (int i = 0; i < 30; ++i) line.push_back({double(i), 2.0 * i});
  EXPECT_THROW(call(line, c, zeros_v), CollinearError);
}

TEST(StabbingGreedy, CancelIsHonoured) {
  auto p = random_points(20000, 43);
  Progress quiet;
  Triangulation dt = delaunay(p.data(), p.size(), quiet);
  auto c = delaunay_candidates(p, dt);
  std::vector<std::int32_t> bv(stab_axis(p.data(), p.size(), 0).stabs(), 0);
  std::vector<std::int32_t> bh(stab_axis(p.data(), p.size(), 1).stabs(), 0);
  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(stabbing_greedy(p.data(), p.size(), c.data(), c.size() / 2, bv.data(), bh.data(), cancel),
               Canceled);
}
