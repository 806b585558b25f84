// Diamond test and its quadtree: the edge set equals an O(n^3) brute force of the same exact rule
// (no tree, no dead sectors, its own interval-filtered rational arithmetic, independent of the
// production predicates) on random, grid, cocircular, collinear, clustered and UTM-offset inputs;
// the incremental nearest-neighbour search returns every point once in order of distance; the
// exact triangle predicate agrees with rational arithmetic on points within ulps of its boundary;
// any number of threads gives the same edges and statistics.
#include <gtest/gtest.h>

#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_quadtree.hpp"

using namespace optimaltin;

namespace {

using EdgeSet = std::set<std::pair<std::int32_t, std::int32_t>>;
using Q = CGAL::Exact_rational;
using I = CGAL::Interval_nt<false>;  // needs the FPU rounding upwards

// Sign of f(NT) for a polynomial f in the input doubles: interval first, rationals if undecided.
// Callers set the rounding upwards (CGAL::Protect_FPU_rounding<true>) around oracle code only:
// the production predicates assume round-to-nearest.
template <class F>
int sign_of(F f) {
  I v = f(I(0));
  if (v.inf() > 0) return 1;
  if (v.sup() < 0) return -1;
  if (v.inf() == 0 && v.sup() == 0) return 0;
  return static_cast<int>(CGAL::sign(f(Q(0))));
}

int oracle_orient(const Point& a, const Point& b, const Point& c) {
  return sign_of([&](auto z) {
    using NT = decltype(z);
    // NT(...): evaluate now (gmpxx expression templates would refer to dead locals).
    return NT((NT(b.x) - NT(a.x)) * (NT(c.y) - NT(a.y)) - (NT(b.y) - NT(a.y)) * (NT(c.x) - NT(a.x)));
  });
}

// c * dot(q - o, p - o) - sigma * cross(q - o, p - o) > 0
bool oracle_angle_below(const Point& o, const Point& q, const Point& p, int sigma) {
  return sign_of([&](auto z) {
           using NT = decltype(z);
           NT ax = NT(q.x) - NT(o.x), ay = NT(q.y) - NT(o.y);
           NT bx = NT(p.x) - NT(o.x), by = NT(p.y) - NT(o.y);
           return NT(NT(kDiamondTan) * (ax * bx + ay * by) - NT(sigma) * (ax * by - ay * bx));
         }) > 0;
}

bool oracle_inside(const Point& s, const Point& t, const Point& p, int side) {
  return oracle_orient(s, t, p) == side && oracle_angle_below(s, t, p, side) &&
         oracle_angle_below(t, s, p, -side);
}

bool oracle_inside_upward(const Point& s, const Point& t, const Point& p, int side) {
  CGAL::Protect_FPU_rounding<true> upward;
  return oracle_inside(s, t, p, side);
}

bool oracle_between(const Point& a, const Point& b, const Point& c) {  // given collinear
  if (a.x != b.x) return std::min(a.x, b.x) < c.x && c.x < std::max(a.x, b.x);
  return std::min(a.y, b.y) < c.y && c.y < std::max(a.y, b.y);
}

EdgeSet brute_diamond(const std::vector<Point>& p) {
  CGAL::Protect_FPU_rounding<true> upward;
  EdgeSet out;
  auto n = static_cast<std::int32_t>(p.size());
  for (std::int32_t i = 0; i < n; ++i)
    for (std::int32_t j = i + 1; j < n; ++j) {
      bool left = false, right = false, between = false;
      for (std::int32_t k = 0; k < n && !between && !(left && right); ++k) {
        if (k == i || k == j) continue;
        int o = oracle_orient(p[i], p[j], p[k]);
        if (o == 0) {
          between = oracle_between(p[i], p[j], p[k]);
        } else {
          bool& side = o > 0 ? left : right;
          if (!side) side = oracle_inside(p[i], p[j], p[k], o);
        }
      }
      if (!between && !(left && right)) out.insert({i, j});
    }
  return out;
}

std::vector<Point> hilbert_sorted(const std::vector<Point>& in) {
  std::vector<std::int32_t> order = hilbert_order(in.data(), in.size());
  std::vector<Point> p(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) p[i] = in[order[i]];
  return p;
}

std::vector<Point> dedup(std::vector<Point> p) {
  std::vector<Point> out;
  std::set<std::pair<double, double>> seen;
  for (const Point& q : p)
    if (seen.insert({q.x, q.y}).second) out.push_back(q);
  return out;
}

EdgeSet fast_diamond(const std::vector<Point>& p, DiamondStats* stats = nullptr) {
  std::vector<MwtEdge> e = diamond_edges(p.data(), p.size(), nullptr, stats);
  EdgeSet out;
  for (std::size_t i = 0; i < e.size(); ++i) {
    EXPECT_LT(e[i].s, e[i].t);
    if (i > 0) {
      EXPECT_TRUE(e[i - 1].s < e[i].s || (e[i - 1].s == e[i].s && e[i - 1].t < e[i].t));
    }
    out.insert({e[i].s, e[i].t});
  }
  EXPECT_EQ(out.size(), e.size()) << "reported twice";
  return out;
}

// Sorts along the Hilbert curve, then: fast == brute, and sanity of the brute force itself
// (every nearest-neighbour edge passes; with >= 5 points in general position not all pairs).
void expect_matches(const std::vector<Point>& input, const std::string& what) {
  std::vector<Point> p = hilbert_sorted(dedup(input));
  DiamondStats stats;
  EdgeSet fast = fast_diamond(p, &stats), brute = brute_diamond(p);
  EXPECT_EQ(stats.edges, fast.size());
  EXPECT_EQ(fast.size(), brute.size()) << what << " n " << p.size();
  if (fast != brute) {
    int shown = 0;
    for (const auto& e : brute)
      if (!fast.count(e) && shown++ < 5)
        ADD_FAILURE() << what << ": missing " << e.first << "-" << e.second;
    for (const auto& e : fast)
      if (!brute.count(e) && shown++ < 10)
        ADD_FAILURE() << what << ": extra " << e.first << "-" << e.second;
  }
  auto n = static_cast<std::int32_t>(p.size());
  for (std::int32_t i = 0; i < n; ++i) {  // the nearest neighbour's edge always passes
    std::int32_t best = -1;
    for (std::int32_t j = 0; j < n; ++j)
      if (j != i && (best < 0 || distance2(p[i], p[j]) < distance2(p[i], p[best]))) best = j;
    if (best >= 0) {
      EXPECT_TRUE(brute.count({std::min(i, best), std::max(i, best)})) << what;
    }
  }
}

std::vector<Point> uniform(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, scale);
  std::vector<Point> p(n);
  for (auto& q : p) q = {u(rng), u(rng)};
  return p;
}

std::vector<Point> grid(int w, int h, double step = 1.0, double x0 = 0.0, double y0 = 0.0) {
  std::vector<Point> p;
  for (int i = 0; i < w; ++i)
    for (int j = 0; j < h; ++j) p.push_back({x0 + i * step, y0 + j * step});
  return p;
}

TEST(MwtDiamond, ConstantIsJustBelowTheBaseAngle) {
  double exact = std::tan(3.14159265358979323846 / 4.6);
  EXPECT_LT(kDiamondTan, exact);
  EXPECT_GT(kDiamondTan, exact - 1e-9);
}

TEST(MwtDiamond, TinyInputs) {
  EXPECT_TRUE(diamond_edges(nullptr, 0).empty());
  std::vector<Point> one = {{1, 2}};
  EXPECT_TRUE(diamond_edges(one.data(), 1).empty());
  std::vector<Point> two = {{1, 2}, {3, 5}};
  ASSERT_EQ(diamond_edges(two.data(), 2).size(), 1u);
  // Three collinear points: the long edge has the middle point in its interior.
  std::vector<Point> three = {{0, 0}, {1, 1}, {2, 2}};
  std::vector<MwtEdge> e = diamond_edges(three.data(), 3);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].s, 0);
  EXPECT_EQ(e[0].t, 1);
  EXPECT_EQ(e[1].s, 1);
  EXPECT_EQ(e[1].t, 2);
}

TEST(MwtDiamond, KnownSmallCase) {
  // Base 0-1 of length 2; points 2 and 3 just inside its two triangles (apex height 0.81..):
  // edge 0-1 fails. Moving point 3 onto the far side of the apex rays makes it pass.
  std::vector<Point> p = {{0, 0}, {2, 0}, {1, 0.5}, {1, -0.5}};
  EdgeSet e = fast_diamond(p);
  EXPECT_FALSE(e.count({0, 1}));
  EXPECT_EQ(e, brute_diamond(p));
  p[3] = {1, -0.82};
  e = fast_diamond(p);
  EXPECT_TRUE(e.count({0, 1}));
  EXPECT_EQ(e, brute_diamond(p));
}

TEST(MwtDiamond, TrianglePredicateOnItsBoundary) {
  Point s{0, 0}, t{1, 0};
  Point on{0.25, kDiamondTan * 0.25};  // exactly on the ray from s at angle atan(c)
  EXPECT_FALSE(diamond_triangle_contains(s, t, on, 1));
  EXPECT_FALSE(oracle_inside_upward(s, t, on, 1));
  Point in{0.25, std::nextafter(on.y, 0.0)};
  EXPECT_TRUE(diamond_triangle_contains(s, t, in, 1));
  EXPECT_FALSE(diamond_triangle_contains(s, t, in, -1));
  Point mirrored{0.75, -kDiamondTan * 0.25};  // on the ray from t, right side
  EXPECT_FALSE(diamond_triangle_contains(s, t, mirrored, -1));
  Point mirrored_in{0.75, std::nextafter(mirrored.y, 0.0)};
  EXPECT_TRUE(diamond_triangle_contains(s, t, mirrored_in, -1));
  EXPECT_FALSE(diamond_triangle_contains(s, t, Point{0.5, 0.0}, 1));  // on the base

  // Random bases (also at UTM offsets), points within a few ulps of a boundary ray: the
  // filtered predicate must agree with rational arithmetic.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), f(0.05, 0.45);
  std::uniform_int_distribution<int> ulps(-4, 4);
  int disagreements = 0, inside = 0, outside = 0;
  for (int k = 0; k < 20000; ++k) {
    double ox = k % 2 ? 5e5 : 0.0, oy = k % 2 ? 6e6 : 0.0;
    Point a{ox + u(rng), oy + u(rng)}, b{ox + u(rng), oy + u(rng)};
    double dx = b.x - a.x, dy = b.y - a.y, w = f(rng);
    int side = k % 4 < 2 ? 1 : -1;
    bool from_t = (k / 4) % 2;
    Point base = from_t ? b : a;
    double sx = from_t ? -dx : dx, sy = from_t ? -dy : dy;
    // along the base direction by w, then sideways by c * w (on the boundary ray, rounded)
    double nx = -sy * side * (from_t ? -1 : 1), ny = sx * side * (from_t ? -1 : 1);
    Point p{base.x + w * sx + kDiamondTan * w * nx, base.y + w * sy + kDiamondTan * w * ny};
    for (int i = ulps(rng); i > 0; --i) p.x = std::nextafter(p.x, INFINITY);
    for (int i = ulps(rng); i > 0; --i) p.y = std::nextafter(p.y, -INFINITY);
    bool fast = diamond_triangle_contains(a, b, p, side);
    bool exact = oracle_inside_upward(a, b, p, side);
    disagreements += fast != exact;
    (exact ? inside : outside) += 1;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(inside, 1000);  // the generator really straddles the boundary
  EXPECT_GT(outside, 1000);
}

TEST(MwtDiamond, BoxFilterNeverHidesABlocker) {
  // Points within a few ulps of the triangles' boundary rays, and points exactly on the segment:
  // a box holding a point strictly inside an open triangle, or strictly between s and t, must
  // never be reported free of blockers (the filter the verification applies before the exact
  // tests). Boxes far from the triangles must be, or the filter does nothing.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), f(0.05, 0.95), grow(0.0, 1e-9);
  std::uniform_int_distribution<int> ulps(-4, 4);
  int blockers = 0, free_boxes = 0;
  for (int k = 0; k < 40000; ++k) {
    double ox = k % 2 ? 5e5 : 0.0, oy = k % 2 ? 6e6 : 0.0;
    Point a{ox + u(rng), oy + u(rng)}, b{ox + u(rng), oy + u(rng)};
    double dx = b.x - a.x, dy = b.y - a.y, w = f(rng) * 0.5;
    int side = k % 4 < 2 ? 1 : -1;
    bool from_t = (k / 4) % 2;
    Point base = from_t ? b : a;
    double sx = from_t ? -dx : dx, sy = from_t ? -dy : dy;
    double nx = -sy * side * (from_t ? -1 : 1), ny = sx * side * (from_t ? -1 : 1);
    double depth = kDiamondTan * (k % 3 == 0 ? 1.0 : f(rng));  // on the ray, or inside
    Point p{base.x + w * sx + depth * w * nx, base.y + w * sy + depth * w * ny};
    for (int i = ulps(rng); i > 0; --i) p.x = std::nextafter(p.x, INFINITY);
    for (int i = ulps(rng); i > 0; --i) p.y = std::nextafter(p.y, -INFINITY);
    bool left = side > 0 || k % 8 == 7, right = side < 0 || k % 8 == 7;
    if (oracle_inside_upward(a, b, p, side)) {
      ++blockers;
      EXPECT_TRUE(diamond_box_may_block(a, b, left, right, p.x, p.y, p.x, p.y));
      double g = grow(rng);
      EXPECT_TRUE(diamond_box_may_block(a, b, left, right, p.x - g, p.y - g, p.x + g, p.y));
    }
    // Far on the other side of the base (beyond the open triangle's reach).
    Point q{base.x + 0.5 * sx - 3 * nx, base.y + 0.5 * sy - 3 * ny};
    if (!left || !right) free_boxes += !diamond_box_may_block(a, b, left, right, q.x, q.y, q.x, q.y);
  }
  EXPECT_GT(blockers, 10000);
  EXPECT_GT(free_boxes, 10000);
  // Exactly on the segment (lattice points), also at UTM offsets: a blocker for either side.
  for (double ox : {0.0, 5e5})
    for (int i = 1; i < 4; ++i) {
      Point s{ox, ox * 12}, t{ox + 4, ox * 12 + 2}, p{ox + i, ox * 12 + 0.5 * i};
      for (int open = 1; open < 4; ++open)
        EXPECT_TRUE(diamond_box_may_block(s, t, open & 1, open & 2, p.x, p.y, p.x, p.y));
      EXPECT_FALSE(diamond_box_may_block(s, t, true, true, p.x, p.y + 10, p.x + 1, p.y + 11));
    }
}

TEST(MwtQuadtree, NearestNeighboursInOrderAndComplete) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Point> in = trial < 2   ? uniform(2000, trial)
                            : trial < 4 ? grid(30, 40)
                                        : std::vector<Point>{};
    if (trial >= 4) {  // clustered: 20 tight clusters, plus identical-cell crowds
      std::normal_distribution<double> g(0.0, trial == 4 ? 1e-3 : 1e-9);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int c = 0; c < 20; ++c) {
        double cx = u(rng), cy = u(rng);
        for (int i = 0; i < 100; ++i) in.push_back({cx + g(rng), cy + g(rng)});
      }
      in = dedup(in);
    }
    std::vector<Point> p = hilbert_sorted(in);
    MwtQuadtree tree(p.data(), p.size());
    // Structure: leaves partition the array, children's ranges and boxes nest.
    std::vector<int> covered(p.size(), 0);
    for (const auto& b : tree.nodes()) {
      if (b.num_children == 0) {
        EXPECT_LE(b.end - b.begin, MwtQuadtree::kLeafSize);
        for (std::uint32_t i = b.begin; i < b.end; ++i) {
          ++covered[i];
          EXPECT_TRUE(p[i].x >= b.xmin && p[i].x <= b.xmax && p[i].y >= b.ymin && p[i].y <= b.ymax);
        }
      } else {
        std::uint32_t at = b.begin;
        for (std::uint32_t c = b.child; c < b.child + b.num_children; ++c) {
          EXPECT_EQ(tree.nodes()[c].begin, at);
          at = tree.nodes()[c].end;
        }
        EXPECT_EQ(at, b.end);
      }
    }
    for (int c : covered) EXPECT_EQ(c, 1);

    NearestNeighborSearch search(tree);
    for (int q = 0; q < 20; ++q) {
      Point from = p[static_cast<std::size_t>(q * 97) % p.size()];
      if (q % 2) from = {from.x + 0.013, from.y - 0.007};
      search.start(from);
      std::vector<int> seen(p.size(), 0);
      std::int32_t i;
      double d2, last = -1.0;
      std::size_t count = 0;
      while (search.next(i, d2)) {
        EXPECT_GE(d2, last);
        EXPECT_EQ(d2, distance2(p[i], from));
        last = d2;
        ++seen[i];
        ++count;
      }
      EXPECT_EQ(count, p.size());
      for (int v : seen) EXPECT_EQ(v, 1);
    }
    // Part way through a search, for_each_queued(limit) reaches (through the queued nodes and
    // the opened leaves) every point not yet returned with key <= limit, and none returned.
    for (int q = 0; q < 20; ++q) {
      Point from = p[static_cast<std::size_t>(q * 61) % p.size()];
      search.start(from);
      std::vector<char> returned(p.size(), 0);
      std::int32_t i;
      double d2 = 0.0;
      for (int k = 0; k <= q * 7 && search.next(i, d2); ++k) returned[i] = 1;
      const double limit = d2 * (1 + 0.1 * (q % 3));
      std::vector<int> reached(p.size(), 0);
      search.for_each_queued(
          limit,
          [&](std::uint32_t node) {
            return tree.for_each_in_box(node, -1e300, -1e300, 1e300, 1e300, [&](std::int32_t j) {
              ++reached[j];
              return true;
            });
          },
          [&](std::int32_t j) {
            ++reached[j];
            return true;
          });
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (returned[j]) EXPECT_EQ(reached[j], 0) << j;
        else if (distance2(p[j], from) <= limit) EXPECT_EQ(reached[j], 1) << j;
      }
    }
    // Box queries return exactly the points in the box.
    std::uniform_real_distribution<double> u(-0.1, 1.1);
    for (int q = 0; q < 20; ++q) {
      double x0 = u(rng), x1 = u(rng), y0 = u(rng), y1 = u(rng);
      if (trial == 2 || trial == 3) x0 *= 30, x1 *= 30, y0 *= 40, y1 *= 40;
      if (x0 > x1) std::swap(x0, x1);
      if (y0 > y1) std::swap(y0, y1);
      std::set<std::int32_t> got, want;
      tree.for_each_in_box(x0, y0, x1, y1, [&](std::int32_t k) {
        EXPECT_TRUE(got.insert(k).second);
        return true;
      });
      for (std::size_t k = 0; k < p.size(); ++k)
        if (p[k].x >= x0 && p[k].x <= x1 && p[k].y >= y0 && p[k].y <= y1)
          want.insert(static_cast<std::int32_t>(k));
      EXPECT_EQ(got, want);
    }
  }
}

TEST(MwtDiamond, RandomUniformMatchesBruteForce) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    std::size_t n = 10 + (seed * 53) % 291;
    expect_matches(uniform(n, seed), "uniform seed " + std::to_string(seed));
  }
}

TEST(MwtDiamond, GridsMatchBruteForce) {
  expect_matches(grid(5, 5), "grid 5x5");
  expect_matches(grid(10, 10), "grid 10x10");
  expect_matches(grid(20, 20), "grid 20x20");
  expect_matches(grid(7, 13, 0.5, -3.0, 2.0), "grid 7x13 half steps");
  std::mt19937_64 rng(11);
  for (int k = 0; k < 4; ++k) {
    std::vector<Point> g = grid(12, 12);
    std::shuffle(g.begin(), g.end(), rng);
    g.resize(g.size() - 3 - 4 * k);  // a few points removed
    expect_matches(g, "grid 12x12 minus " + std::to_string(3 + 4 * k));
  }
}

TEST(MwtDiamond, CocircularMatchesBruteForce) {
  // The 32 integer points on x^2 + y^2 = 1105 (exactly cocircular), with and without centre.
  std::vector<Point> c;
  for (int x = -34; x <= 34; ++x)
    for (int y = -34; y <= 34; ++y)
      if (x * x + y * y == 1105) c.push_back({double(x), double(y)});
  ASSERT_EQ(c.size(), 32u);
  expect_matches(c, "circle 1105");
  c.push_back({0, 0});
  expect_matches(c, "circle 1105 + centre");
  // Rounded trigonometric circle (nearly cocircular) with centre.
  std::vector<Point> r;
  for (int i = 0; i < 120; ++i) r.push_back({std::cos(i * 0.05235987755982988), std::sin(i * 0.05235987755982988)});
  r.push_back({0, 0});
  expect_matches(r, "circle 120 + centre");
}

TEST(MwtDiamond, CollinearHeavyMatchesBruteForce) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 6; ++k) {
    std::vector<Point> p;
    std::uniform_int_distribution<int> pos(-40, 40);
    for (int i = 0; i < 40; ++i) p.push_back({double(pos(rng)), 3.0});                 // horizontal
    for (int i = 0; i < 40; ++i) p.push_back({-7.0, double(pos(rng))});                // vertical
    for (int i = 0; i < 40; ++i) { int x = pos(rng); p.push_back({double(x), 2.0 * x + 1}); }
    for (int i = 0; i < 40; ++i) { int x = pos(rng); p.push_back({double(x), -0.5 * x - 4}); }
    std::uniform_real_distribution<double> u(-40.0, 40.0);
    for (int i = 0; i < 10 * k; ++i) p.push_back({u(rng), u(rng)});
    expect_matches(p, "lines " + std::to_string(k));
  }
  std::vector<Point> line;  // all on one line
  for (int i = 0; i < 50; ++i) line.push_back({0.1 * i, 0.3 * i});
  expect_matches(line, "one line");
}

TEST(MwtDiamond, ClusteredMatchesBruteForce) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    std::normal_distribution<double> g(0.0, k % 2 ? 1e-3 : 1e-6);
    std::vector<Point> p;
    for (int c = 0; c < 2 + k; ++c) {
      double cx = u(rng), cy = u(rng);
      for (int i = 0; i < 250 / (2 + k); ++i) p.push_back({cx + g(rng), cy + g(rng)});
    }
    expect_matches(p, "clustered " + std::to_string(k));
  }
}

TEST(MwtDiamond, UtmOffsetsMatchBruteForce) {
  std::mt19937_64 rng(13);
  for (int k = 0; k < 6; ++k) {
    std::uniform_int_distribution<int> mm(0, k < 3 ? 300 : 20);
    std::vector<Point> p;
    for (int i = 0; i < 200; ++i)
      p.push_back({512345.0 + 0.001 * mm(rng), 6123456.0 + 0.001 * mm(rng)});
    expect_matches(p, "utm mm " + std::to_string(k));
  }
  expect_matches(grid(15, 15, 0.001, 512345.678, 6123456.789), "utm grid mm");
}

TEST(MwtDiamond, ClusteredWithOutliersMatchesBruteForce) {
  // Tight gaussian clusters seen from isolated points far away (long searches, N far beyond one
  // block, the verification through pruned nodes), and TSPLIB-like inputs: rows of points on a
  // coarse integer grid with gaps, plus dense blobs (as in fl3795).
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    std::normal_distribution<double> g(0.0, k % 2 ? 0.01 : 1e-4);
    std::vector<Point> p;
    for (int c = 0; c < 3; ++c) {
      double cx = u(rng), cy = u(rng);
      for (int i = 0; i < 110; ++i) p.push_back({cx + g(rng), cy + g(rng)});
    }
    for (int i = 0; i < 12 + 4 * k; ++i) p.push_back({u(rng) * 3 - 1, u(rng) * 3 - 1});
    expect_matches(p, "clusters + outliers " + std::to_string(k));
  }
  for (int k = 0; k < 3; ++k) {
    std::uniform_int_distribution<int> coord(0, 60);
    std::vector<Point> p;
    for (int i = 0; i < 150; ++i) p.push_back({10.0 * coord(rng), 10.0 * (coord(rng) / 3 * 3)});
    std::normal_distribution<double> g(0.0, 3.0);
    for (int i = 0; i < 150; ++i) p.push_back({300.0 + std::round(g(rng)), 200.0 + std::round(g(rng))});
    expect_matches(p, "tsp-like " + std::to_string(k));
  }
}

TEST(MwtDiamond, VerificationPathsAreExercised) {
  // Random points: decided through N and the pruned nodes alone; grids (ties of distance) also
  // look at the queued nodes; points around a large empty disk (long scans of N) take the
  // fallback through the whole tree.
  DiamondStats st;
  fast_diamond(hilbert_sorted(uniform(2000, 5)), &st);
  EXPECT_GT(st.verified, 0u);
  EXPECT_EQ(st.verified_queue, 0u);
  DiamondStats sg;
  fast_diamond(hilbert_sorted(grid(30, 30)), &sg);
  EXPECT_GT(sg.verified_queue, 0u);
  EXPECT_LT(sg.verified_queue + sg.verified_tree, sg.verified);
  std::vector<Point> ring = uniform(300, 6);
  for (int i = 0; i < 400; ++i)
    ring.push_back({3 + std::cos(i * 0.0157079632679), 3 + std::sin(i * 0.0157079632679)});
  DiamondStats sr;
  fast_diamond(hilbert_sorted(ring), &sr);
  EXPECT_GT(sr.verified_tree, 0u);
  EXPECT_LT(sr.verified_tree, sr.verified);
}

TEST(MwtDiamond, NearTieOfDistancesInsideTheTriangle) {
  // p strictly inside the left triangle of st, truly closer to s than t but with a computed
  // squared distance >= that of t (so the search may meet p after t), q inside the right
  // triangle: st fails; only the verification can see p.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.5, 1.0), w(1.0, 40.0);
  int found = 0;
  for (int k = 0; k < 2000000 && found < 6; ++k) {
    Point s{0.0, 0.0}, t{u(rng), u(rng) - 0.75};
    double lam = w(rng) * 1e-16;
    // towards s, turned 30 degrees to the left of t->s
    double dx = -t.x, dy = -t.y;
    Point p{t.x + lam * (0.866 * dx + 0.5 * dy), t.y + lam * (0.866 * dy - 0.5 * dx)};
    if (!(distance2(s, p) >= distance2(s, t)) || !oracle_inside_upward(s, t, p, 1)) continue;
    {
      CGAL::Protect_FPU_rounding<true> upward;
      if (oracle_orient(s, t, p) != 1) continue;
    }
    Point q{0.5 * t.x + 0.1 * t.y, 0.5 * t.y - 0.1 * t.x};
    if (!oracle_inside_upward(s, t, q, -1)) continue;
    ++found;
    std::vector<Point> pts = {s, t, p, q};
    EdgeSet e = fast_diamond(pts);
    EXPECT_FALSE(e.count({0, 1}));
    EXPECT_EQ(e, brute_diamond(pts));
    expect_matches(pts, "near tie");
  }
  EXPECT_GE(found, 3);
}

TEST(MwtDiamond, BlockersAtTheTrianglesAngleAtTheSource) {
  // s, t, a point r inside the right triangle of st and a point p left of st, nearer s than t,
  // whose angle at s is alpha' (1 + eps): just outside the left triangle for eps > 0 (st passes),
  // just inside for eps < 0, while its angle at t is well inside. The local test's pseudo-angle
  // shortcut decides the angle at s only outside a margin around alpha'; every rotation, scale,
  // offset and side must still agree with the brute force.
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double alpha = std::atan(kDiamondTan);
  int passed = 0;
  for (int k = 0; k < 4000; ++k) {
    const double eps = (k % 2 ? 1.0 : -1.0) * std::pow(10.0, -1.0 - (k / 2) % 14);
    const double turn = 2 * M_PI * u(rng), scale = std::pow(10.0, 6 * u(rng) - 3);
    const double rho = 0.2 + 0.4 * u(rng), side = k % 4 < 2 ? 1.0 : -1.0;
    const Point s{1e3 * u(rng), 1e3 * u(rng)};
    auto at = [&](double angle, double dist) {
      return Point{s.x + scale * dist * std::cos(turn + angle),
                   s.y + scale * dist * std::sin(turn + angle)};
    };
    const std::vector<Point> pts = {s, at(0.0, 1.0), at(side * alpha * (1 + eps), rho),
                                    at(-side * alpha / 2, 0.5)};
    const EdgeSet fast = fast_diamond(pts), brute = brute_diamond(pts);
    ASSERT_EQ(fast, brute) << "k " << k << " eps " << eps;
    passed += brute.count({0, 1}) > 0;
  }
  EXPECT_GT(passed, 1000);  // most configurations with eps > 0 keep st
}

TEST(MwtDiamond, ThreadsGiveTheSameResult) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<Point> clustered;
  for (int c = 0; c < 30; ++c) {
    double cx = u(rng), cy = u(rng);
    for (int i = 0; i < 300; ++i) clustered.push_back({cx + g(rng), cy + g(rng)});
  }
  // Small inputs run on the threads too (chunks of 16 sources).
  std::vector<std::vector<Point>> inputs = {hilbert_sorted(uniform(8000, 29)),
                                            hilbert_sorted(dedup(clustered)),
                                            hilbert_sorted(grid(70, 90)),
                                            hilbert_sorted(uniform(300, 31))};
  for (const auto& p : inputs) {
    DiamondStats s1;
    std::vector<MwtEdge> e1 = diamond_edges(p.data(), p.size(), nullptr, &s1, 1);
    for (unsigned threads : {2u, 5u}) {
      DiamondStats st;
      std::vector<MwtEdge> e = diamond_edges(p.data(), p.size(), nullptr, &st, threads);
      ASSERT_EQ(e.size(), e1.size()) << threads;
      bool same = true;
      for (std::size_t i = 0; i < e.size(); ++i) same &= e[i].s == e1[i].s && e[i].t == e1[i].t;
      EXPECT_TRUE(same) << threads;
      EXPECT_EQ(st.edges, s1.edges);
      EXPECT_EQ(st.visited_mean, s1.visited_mean);
      EXPECT_EQ(st.visited_max, s1.visited_max);
      EXPECT_EQ(st.full_cover, s1.full_cover);
      EXPECT_EQ(st.verified, s1.verified);
      EXPECT_EQ(st.verified_tree, s1.verified_tree);
      EXPECT_EQ(st.verified_queue, s1.verified_queue);
    }
  }
  // Sorted by (s, t), no duplicates, also for the clustered input.
  std::vector<MwtEdge> e = diamond_edges(inputs[1].data(), inputs[1].size(), nullptr, nullptr, 2);
  for (std::size_t i = 1; i < e.size(); ++i)
    EXPECT_TRUE(e[i - 1].s < e[i].s || (e[i - 1].s == e[i].s && e[i - 1].t < e[i].t));
  // Cancel from the calling thread stops the workers too.
  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(diamond_edges(inputs[0].data(), inputs[0].size(), &cancel, nullptr, 2), Canceled);
}

TEST(MwtDiamond, StatsAndCancel) {
  std::vector<Point> p = hilbert_sorted(uniform(3000, 17));
  DiamondStats st;
  std::vector<MwtEdge> e = diamond_edges(p.data(), p.size(), nullptr, &st);
  EXPECT_EQ(st.points, p.size());
  EXPECT_EQ(st.edges, e.size());
  double per_point = double(e.size()) / double(p.size());
  EXPECT_GT(per_point, 9.0);  // ~11.5 for uniform points (boundary effects lower it a little)
  EXPECT_LT(per_point, 13.0);
  EXPECT_GT(st.visited_mean, 10.0);
  EXPECT_LT(st.visited_mean, 300.0);  // the dead sectors really prune
  EXPECT_LE(st.visited_max, p.size() - 1);
  EXPECT_GT(st.full_cover, p.size() / 2);

  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(diamond_edges(p.data(), p.size(), &cancel), Canceled);
}

}  // namespace
