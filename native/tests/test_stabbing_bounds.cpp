// Bridge lower bound: the fast pass equals a brute force of the definition, and no triangulation
// (Delaunay and random flips of it) has fewer edges crossing a stab than the bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/stabbing_bounds.hpp"
#include "optimaltin/stabs.hpp"

using namespace optimaltin;

namespace {

// ---- brute force of the definition ---------------------------------------------------------

bool all_on_one_side(const std::vector<Point>& s, const Point& a, const Point& b) {
  bool left = false, right = false;
  for (const Point& r : s) {
    int o = orient(a, b, r);
    left |= o > 0;
    right |= o < 0;
  }
  return !(left && right);
}

// Closed segments whose union is the boundary of conv(s) (|s| >= 2): the pairs whose line
// supports s. Some overlap on collinear runs; the union is what matters.
std::vector<std::pair<Point, Point>> hull_segments(const std::vector<Point>& s) {
  std::vector<std::pair<Point, Point>> seg;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j)
      if (all_on_one_side(s, s[i], s[j])) seg.push_back({s[i], s[j]});
  return seg;
}

bool on_hull_boundary(const std::vector<Point>& s, const Point& p) {
  if (s.size() == 1) return true;
  for (const Point& r : s)
    if (!(r == p) && all_on_one_side(s, p, r)) return true;
  return false;
}

// Coordinate along the line of p and q (the points being collinear with p, q).
double along(const Point& p, const Point& q, const Point& z) { return p.x != q.x ? z.x : z.y; }

// Does the open segment (p, q) meet the closed segment [a, b]?
bool open_meets_closed(const Point& p, const Point& q, const Point& a, const Point& b) {
  int o1 = orient(p, q, a), o2 = orient(p, q, b);
  if (o1 == 0 && o2 == 0) {
    double tp = along(p, q, p), tq = along(p, q, q), ta = along(p, q, a), tb = along(p, q, b);
    double lo = std::min(tp, tq), hi = std::max(tp, tq);  // the open interval
    double c = std::min(ta, tb), d = std::max(ta, tb);    // the closed one
    return c > lo ? c < hi : d > lo;
  }
  if (o1 * o2 > 0) return false;
  return orient(a, b, p) * orient(a, b, q) < 0;
}

// |B_U| of the definition: boundary points of conv(low) seen from some point of high.
int brute_visible(const std::vector<Point>& low, const std::vector<Point>& high) {
  auto seg = hull_segments(low);  // empty for a single point: nothing can block
  int count = 0;
  for (const Point& p : low) {
    if (!on_hull_boundary(low, p)) continue;
    bool seen = false;
    for (const Point& q : high) {
      bool blocked = false;
      for (const auto& e : seg)
        if (open_meets_closed(p, q, e.first, e.second)) {
          blocked = true;
          break;
        }
      if (!blocked) {
        seen = true;
        break;
      }
    }
    count += seen;
  }
  return count;
}

std::vector<std::int32_t> brute_bounds(const std::vector<Point>& pts, int axis) {
  StabAxis ax = stab_axis(pts.data(), pts.size(), axis);
  std::vector<std::int32_t> lb(ax.stabs());
  for (std::size_t g = 0; g < ax.stabs(); ++g) {
    std::vector<Point> low, high;
    for (std::size_t i = 0; i < pts.size(); ++i)
      (ax.rank[i] <= static_cast<std::int32_t>(g) ? low : high).push_back(pts[i]);
    lb[g] = brute_visible(low, high) + brute_visible(high, low) - 1;
  }
  return lb;
}

// ---- inputs --------------------------------------------------------------------------------

std::vector<Point> dedup(std::vector<Point> p) {
  std::sort(p.begin(), p.end(), lex_less);
  p.erase(std::unique(p.begin(), p.end()), p.end());
  return p;
}

bool collinear(const std::vector<Point>& p) {
  for (std::size_t k = 2; k < p.size(); ++k)
    if (orient(p[0], p[1], p[k]) != 0) return false;
  return true;
}

std::vector<Point> random_reals(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Point> p(n);
  for (Point& q : p) q = {u(rng), u(rng)};
  return p;
}

// Small integer coordinates: many equal x and y, collinear runs, duplicates (removed).
std::vector<Point> random_ints(std::mt19937& rng, int n, int range) {
  std::uniform_int_distribution<int> u(0, range);
  std::vector<Point> p(n);
  for (Point& q : p) q = {double(u(rng)), double(u(rng))};
  return dedup(p);
}

std::vector<Point> grid(int nx, int ny) {
  std::vector<Point> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) p.push_back({double(i), double(j)});
  return p;
}

std::vector<Point> grid_with_holes(std::mt19937& rng, int m, double keep) {
  std::bernoulli_distribution b(keep);
  std::vector<Point> p;
  for (Point q : grid(m, m))
    if (b(rng)) p.push_back(q);
  return p;
}

// Points on a few lines (two slanted, one vertical, one horizontal) plus some noise.
std::vector<Point> collinear_heavy(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> t(-6, 6), line(0, 4);
  std::vector<Point> p;
  for (int i = 0; i < n; ++i) {
    int s = t(rng);
    switch (line(rng)) {
      case 0: p.push_back({double(s), double(s)}); break;
      case 1: p.push_back({double(s), double(3 - 2 * s)}); break;
      case 2: p.push_back({2.0, double(s)}); break;
      case 3: p.push_back({double(s), -1.0}); break;
      default: p.push_back({double(t(rng)), double(t(rng))});
    }
  }
  return dedup(p);
}

// Few distinct x values, arbitrary y: tall groups.
std::vector<Point> many_equal_x(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> x(0, 3);
  std::uniform_real_distribution<double> y(0.0, 1.0);
  std::vector<Point> p(n);
  for (Point& q : p) q = {double(x(rng)), y(rng)};
  return dedup(p);
}

void expect_matches_brute(const std::vector<Point>& p, const char* what, int seed) {
  if (p.size() < 3 || collinear(p)) return;
  StabBounds b = bridge_bounds(p.data(), p.size());
  EXPECT_EQ(b.vertical, brute_bounds(p, 0)) << what << " seed " << seed << " n " << p.size();
  EXPECT_EQ(b.horizontal, brute_bounds(p, 1)) << what << " seed " << seed << " n " << p.size();
}

// ---- triangulations ------------------------------------------------------------------------

std::vector<std::int32_t> twins(const std::vector<std::int32_t>& tri) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> at;
  for (std::size_t e = 0; e < tri.size(); ++e)
    at[{tri[e], tri[next_halfedge(static_cast<std::int32_t>(e))]}] = static_cast<std::int32_t>(e);
  std::vector<std::int32_t> h(tri.size(), -1);
  for (std::size_t e = 0; e < tri.size(); ++e) {
    auto it = at.find({tri[next_halfedge(static_cast<std::int32_t>(e))], tri[e]});
    if (it != at.end()) h[e] = it->second;
  }
  return h;
}

// Flips random interior edges whose quadrilateral is strictly convex.
std::vector<std::int32_t> random_flips(const std::vector<Point>& p, std::vector<std::int32_t> tri,
                                       int flips, std::mt19937& rng) {
  for (int f = 0; f < flips; ++f) {
    auto h = twins(tri);
    std::uniform_int_distribution<std::size_t> pick(0, tri.size() - 1);
    std::int32_t e = static_cast<std::int32_t>(pick(rng)), t = h[e];
    if (t < 0) continue;
    std::int32_t a = tri[e], b = tri[next_halfedge(e)], c = tri[prev_halfedge(e)];
    std::int32_t d = tri[prev_halfedge(t)];
    if (orient(p[c], p[a], p[d]) <= 0 || orient(p[d], p[b], p[c]) <= 0) continue;
    std::int32_t te = e / 3 * 3, tt = t / 3 * 3;
    tri[te] = c, tri[te + 1] = a, tri[te + 2] = d;
    tri[tt] = d, tri[tt + 1] = b, tri[tt + 2] = c;
  }
  return tri;
}

std::vector<std::int32_t> crossings(const std::vector<Point>& p,
                                    const std::vector<std::int32_t>& tri, int axis) {
  StabAxis ax = stab_axis(p.data(), p.size(), axis);
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::size_t e = 0; e < tri.size(); ++e) {
    std::int32_t a = tri[e], b = tri[next_halfedge(static_cast<std::int32_t>(e))];
    edges.insert({std::min(a, b), std::max(a, b)});
  }
  std::vector<std::int32_t> c(ax.stabs(), 0);
  for (auto [a, b] : edges) {
    std::int32_t first, last;
    ax.crossed(a, b, first, last);
    for (std::int32_t g = first; g < last; ++g) ++c[g];
  }
  return c;
}

void expect_valid(const std::vector<Point>& p, std::mt19937& rng, const char* what) {
  if (p.size() < 3 || collinear(p)) return;
  StabBounds b = bridge_bounds(p.data(), p.size());
  Progress quiet;
  std::vector<std::int32_t> tri = delaunay(p.data(), p.size(), quiet).triangles;
  for (int round = 0; round < 6; ++round) {
    auto v = crossings(p, tri, 0), h = crossings(p, tri, 1);
    for (std::size_t g = 0; g < v.size(); ++g) ASSERT_GE(v[g], b.vertical[g]) << what << " v" << g;
    for (std::size_t g = 0; g < h.size(); ++g)
      ASSERT_GE(h[g], b.horizontal[g]) << what << " h" << g;
    tri = random_flips(p, tri, 3 * static_cast<int>(p.size()), rng);
  }
}

}  // namespace

TEST(StabbingBounds, MatchesBruteForceRandomReals) {
  for (int seed = 0; seed < 300; ++seed) {
    std::mt19937 rng(seed);
    expect_matches_brute(random_reals(rng, 3 + seed % 18), "reals", seed);
  }
}

TEST(StabbingBounds, MatchesBruteForceSmallIntegers) {
  for (int seed = 0; seed < 400; ++seed) {
    std::mt19937 rng(1000 + seed);
    expect_matches_brute(random_ints(rng, 3 + seed % 22, 2 + seed % 6), "ints", seed);
  }
}

TEST(StabbingBounds, MatchesBruteForceGridsWithHoles) {
  for (int seed = 0; seed < 150; ++seed) {
    std::mt19937 rng(2000 + seed);
    expect_matches_brute(grid_with_holes(rng, 2 + seed % 5, 0.4 + 0.1 * (seed % 6)), "holes",
                         seed);
  }
}

TEST(StabbingBounds, MatchesBruteForceCollinearHeavy) {
  for (int seed = 0; seed < 200; ++seed) {
    std::mt19937 rng(3000 + seed);
    expect_matches_brute(collinear_heavy(rng, 4 + seed % 24), "collinear", seed);
  }
}

TEST(StabbingBounds, MatchesBruteForceManyEqualX) {
  for (int seed = 0; seed < 200; ++seed) {
    std::mt19937 rng(4000 + seed);
    expect_matches_brute(many_equal_x(rng, 3 + seed % 20), "equal x", seed);
  }
}

TEST(StabbingBounds, TinyHandPickedSets) {
  // Both tangents at the leftmost point: that point is counted once.
  std::vector<Point> wedge = {{0, 0}, {1, 0.1}, {1, -0.1}, {2, 1}, {2, -1}};
  expect_matches_brute(wedge, "wedge", 0);
  // Collinear low side seen from both sides of its line.
  std::vector<Point> line = {{0, 0}, {1, 0}, {2, 0}, {3, 1}, {3, -1}};
  expect_matches_brute(line, "line", 0);
  StabBounds b = bridge_bounds(line.data(), line.size());
  EXPECT_EQ(b.vertical, (std::vector<std::int32_t>{3, 4, 4}));
  std::vector<Point> triangle = {{0, 0}, {1, 0}, {0, 1}};
  expect_matches_brute(triangle, "triangle", 0);
}

TEST(StabbingBounds, GridBoundIsTwoMMinusOne) {
  for (int m = 2; m <= 8; ++m) {
    std::vector<Point> p = grid(m, m);
    StabBounds b = bridge_bounds(p.data(), p.size());
    std::vector<std::int32_t> want(m - 1, 2 * m - 1);
    EXPECT_EQ(b.vertical, want) << m;
    EXPECT_EQ(b.horizontal, want) << m;
    EXPECT_EQ(b.vertical, brute_bounds(p, 0)) << m;
  }
}

TEST(StabbingBounds, NoTriangulationBeatsTheBound) {
  for (int seed = 0; seed < 150; ++seed) {
    std::mt19937 rng(5000 + seed);
    int n = 4 + seed % 30;
    expect_valid(random_reals(rng, n), rng, "reals");
    expect_valid(random_ints(rng, n, 3 + seed % 5), rng, "ints");
    expect_valid(collinear_heavy(rng, n), rng, "collinear");
    expect_valid(many_equal_x(rng, n), rng, "equal x");
    expect_valid(grid_with_holes(rng, 3 + seed % 4, 0.6), rng, "holes");
  }
}

TEST(StabbingBounds, RejectsDegenerateInput) {
  std::vector<Point> two = {{0, 0}, {1, 1}};
  EXPECT_THROW(bridge_bounds(two.data(), two.size()), CollinearError);
  std::vector<Point> line = {{0, 0}, {1, 1}, {2, 2}, {5, 5}};
  EXPECT_THROW(bridge_bounds(line.data(), line.size()), CollinearError);
  std::vector<Point> dup = {{0, 0}, {1, 0}, {0, 1}, {1, 0}};
  EXPECT_THROW(bridge_bounds(dup.data(), dup.size()), DuplicateError);
}
