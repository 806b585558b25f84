// Exact triangle ranks against a brute-force oracle that computes every key in GMP rationals with
// independent formulas (shoelace area, law of cosines): random triangles, exact ties (congruent
// copies, vertex permutations, grids), near-ties one ulp apart, UTM magnitudes, and the filter's
// enclosure of the exact key on adversarial shapes.
#include <gtest/gtest.h>
#include <gmpxx.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimaltin/triangle_ranks.hpp"

using namespace optimaltin;

namespace {

constexpr TriangleMeasure kMeasures[] = {TriangleMeasure::max_area, TriangleMeasure::min_angle,
                                         TriangleMeasure::max_edge};

const char* name(TriangleMeasure m) {
  return m == TriangleMeasure::max_area ? "max_area"
         : m == TriangleMeasure::min_angle ? "min_angle"
                                           : "max_edge";
}

// Triangles with their own three points each.
struct Tris {
  std::vector<Point> p;
  std::vector<std::int32_t> t;
  void add(Point a, Point b, Point c) {
    for (const Point& q : {a, b, c}) {
      t.push_back(static_cast<std::int32_t>(p.size()));
      p.push_back(q);
    }
  }
  std::size_t m() const { return t.size() / 3; }
  std::vector<std::int32_t> ranks(TriangleMeasure measure) const {
    return triangle_ranks(p.data(), t.data(), m(), measure);
  }
};

mpq_class sq_dist(const mpq_class& ax, const mpq_class& ay, const mpq_class& bx,
                  const mpq_class& by) {
  mpq_class dx = ax - bx, dy = ay - by;
  return mpq_class(dx * dx + dy * dy);
}

// The key in the module's convention (twice the area; the largest cos^2 over the acute corners,
// 1 for a degenerate triangle; the longest squared edge), by other formulas than the module's.
mpq_class oracle_key(const Point& a, const Point& b, const Point& c, TriangleMeasure measure) {
  mpq_class ax(a.x), ay(a.y), bx(b.x), by(b.y), cx(c.x), cy(c.y);
  if (measure == TriangleMeasure::max_area) {
    mpq_class s = ax * (by - cy) + bx * (cy - ay) + cx * (ay - by);
    return mpq_class(abs(s));
  }
  mpq_class lab = sq_dist(ax, ay, bx, by), lbc = sq_dist(bx, by, cx, cy);
  mpq_class lca = sq_dist(cx, cy, ax, ay);
  if (measure == TriangleMeasure::max_edge) return std::max({lab, lbc, lca});
  if (lab == 0 || lbc == 0 || lca == 0) return mpq_class(1);
  // cos A = (b^2 + c^2 - a^2) / (2 b c), a the side opposite A.
  const mpq_class* sides[3][3] = {{&lab, &lca, &lbc}, {&lab, &lbc, &lca}, {&lbc, &lca, &lab}};
  mpq_class best(0);
  for (auto& s : sides) {
    mpq_class num = *s[0] + *s[1] - *s[2];
    if (num <= 0) continue;
    mpq_class c2 = num * num / (4 * *s[0] * *s[1]);
    if (c2 > best) best = c2;
  }
  return best;
}

std::vector<std::int32_t> oracle_ranks(const Tris& s, TriangleMeasure measure) {
  std::vector<mpq_class> keys;
  for (std::size_t i = 0; i < s.m(); ++i)
    keys.push_back(oracle_key(s.p[s.t[3 * i]], s.p[s.t[3 * i + 1]], s.p[s.t[3 * i + 2]], measure));
  std::vector<mpq_class> distinct = keys;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<std::int32_t> r;
  for (const mpq_class& k : keys)
    r.push_back(static_cast<std::int32_t>(
        std::lower_bound(distinct.begin(), distinct.end(), k) - distinct.begin()));
  return r;
}

// Ranks equal the oracle's for every measure, and every filter interval encloses the exact key.
void expect_oracle(const Tris& s, const std::string& label) {
  for (TriangleMeasure measure : kMeasures) {
    std::vector<std::int32_t> got = s.ranks(measure), want = oracle_ranks(s, measure);
    ASSERT_EQ(got.size(), want.size());
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < got.size(); ++i) wrong += got[i] != want[i];
    EXPECT_EQ(wrong, 0u) << label << " " << name(measure) << ": " << wrong << " of " << s.m()
                         << " ranks differ";
    std::size_t outside = 0;
    for (std::size_t i = 0; i < s.m(); ++i) {
      const Point &a = s.p[s.t[3 * i]], &b = s.p[s.t[3 * i + 1]], &c = s.p[s.t[3 * i + 2]];
      detail::KeyBounds kb = detail::filtered_key(a, b, c, measure);
      mpq_class exact = oracle_key(a, b, c, measure);
      if (std::isfinite(kb.lo) && mpq_class(kb.lo) > exact) ++outside;
      if (std::isfinite(kb.hi) && mpq_class(kb.hi) < exact) ++outside;
    }
    EXPECT_EQ(outside, 0u) << label << " " << name(measure) << ": filter misses the exact key";
  }
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A dyadic coordinate k / 2^20, k < 2^20 * span: translations by integers stay exact.
double dyadic(std::mt19937_64& rng, double span) {
  return std::ldexp(std::floor(uniform(rng, 0, span * 1048576.0)), -20);
}

Point perturbed(Point q, int coordinate, int ulps) {
  double& x = coordinate == 0 ? q.x : q.y;
  for (int i = 0; i < std::abs(ulps); ++i) x = std::nextafter(x, ulps > 0 ? INFINITY : -INFINITY);
  return q;
}

}  // namespace

TEST(TriangleRanks, Empty) {
  for (TriangleMeasure m : kMeasures) EXPECT_TRUE(triangle_ranks(nullptr, nullptr, 0, m).empty());
  Tris s;
  s.add({0, 0}, {1, 0}, {0, 1});
  for (TriangleMeasure m : kMeasures) EXPECT_EQ(s.ranks(m), std::vector<std::int32_t>{0});
}

TEST(TriangleRanks, RejectsNonFinite) {
  Tris s;
  s.add({0, 0}, {1, 0}, {0, NAN});
  EXPECT_THROW(s.ranks(TriangleMeasure::max_area), std::invalid_argument);
}

TEST(TriangleRanks, SmallByHand) {
  Tris s;
  s.add({0, 0}, {2, 0}, {0, 2});  // area 2, edge^2 8, min angle 45
  s.add({0, 0}, {1, 0}, {0, 1});  // area 1/2, edge^2 2, min angle 45
  s.add({0, 0}, {4, 0}, {0, 1});  // area 2, edge^2 17, min angle ~14
  s.add({5, 5}, {5, 6}, {4, 5});  // congruent to the second, other orientation
  EXPECT_EQ(s.ranks(TriangleMeasure::max_area), (std::vector<std::int32_t>{1, 0, 1, 0}));
  EXPECT_EQ(s.ranks(TriangleMeasure::max_edge), (std::vector<std::int32_t>{1, 0, 2, 0}));
  EXPECT_EQ(s.ranks(TriangleMeasure::min_angle), (std::vector<std::int32_t>{0, 0, 1, 0}));
}

TEST(TriangleRanks, MinAngleEquilateralBeatsSliverAndMirrorTies) {
  Tris s;
  s.add({0, 0}, {1, 0}, {0.5, 0.8660254037844386});  // equilateral-ish
  s.add({0, 0}, {1, 0}, {0.5, 0.01});                 // sliver
  s.add({0.1, 0.2}, {0.7, 0.35}, {0.3, 0.9});         // a generic triangle ...
  s.add({-0.1, 0.2}, {-0.7, 0.35}, {-0.3, 0.9});      // ... and its mirror image
  std::vector<std::int32_t> r = s.ranks(TriangleMeasure::min_angle);
  EXPECT_EQ(r[0], 0);
  EXPECT_EQ(r[2], r[3]);
  EXPECT_LT(r[2], r[1]);
  EXPECT_EQ(r[1], 2);
  expect_oracle(s, "equilateral/sliver/mirror");
}

TEST(TriangleRanks, MinAngleDegenerateIsWorst) {
  Tris s;
  s.add({0, 0}, {1, 0}, {0, 1});
  s.add({0, 0}, {1, 1}, {3, 3});  // collinear: smallest angle 0
  s.add({0, 0}, {1, 0}, {1, 0});  // repeated vertex: 0 by convention
  s.add({0, 0}, {1e6, 0}, {5e5, 1e-9});
  s.add({2, 2}, {2, 2}, {2, 2});  // all three equal
  EXPECT_EQ(s.ranks(TriangleMeasure::min_angle), (std::vector<std::int32_t>{0, 2, 2, 1, 2}));
  EXPECT_EQ(s.ranks(TriangleMeasure::max_area), (std::vector<std::int32_t>{2, 0, 0, 1, 0}));
}

TEST(TriangleRanks, DegenerateTiesAlone) {
  // Zero-width enclosures only (repeated vertices): equal keys must still share a rank.
  Tris s;
  s.add({0, 0}, {0, 0}, {1, 0});
  s.add({3, 3}, {3, 3}, {3, 3});
  for (TriangleMeasure m : {TriangleMeasure::max_area, TriangleMeasure::min_angle})
    EXPECT_EQ(s.ranks(m), (std::vector<std::int32_t>{0, 0})) << name(m);
}

TEST(TriangleRanks, MinAngleSimilarTrianglesTie) {
  // Angles are scale invariant: small integer triangles scaled by exact factors (k * s is exact
  // for these s) tie exactly, whether the scaled arithmetic is exact in doubles (3 / 128) or not
  // (1 + 2^-30: products need 61 bits, so the key goes through GMP). 0.1 is not exact: near-ties.
  std::mt19937_64 rng(9);
  const double scales[] = {1, 3.0 / 128, 1 + std::ldexp(1, -30), 1 - std::ldexp(1, -40), 0.1};
  const int kExact = 4;  // the first four scales give exactly similar copies
  Tris s;
  int bases = 0;
  while (bases < 200) {
    Point q[3];
    for (Point& v : q) v = {std::round(uniform(rng, 0, 6)), std::round(uniform(rng, 0, 6))};
    if (orient(q[0], q[1], q[2]) == 0) continue;
    ++bases;
    for (double f : scales) s.add({q[0].x * f, q[0].y * f}, {q[1].x * f, q[1].y * f},
                                  {q[2].x * f, q[2].y * f});
  }
  std::vector<std::int32_t> r = s.ranks(TriangleMeasure::min_angle);
  const int n = sizeof(scales) / sizeof(scales[0]);
  for (int i = 0; i < bases; ++i)
    for (int k = 1; k < kExact; ++k) ASSERT_EQ(r[n * i], r[n * i + k]);
  expect_oracle(s, "similar");
}

TEST(TriangleRanks, MeasureValues) {
  std::vector<Point> p = {{0, 0}, {1, 0}, {0, 1}, {0.5, std::sqrt(3.0) / 2}};
  std::int32_t right[3] = {0, 1, 2}, equilateral[3] = {0, 1, 3};
  EXPECT_DOUBLE_EQ(triangle_measure_value(p.data(), right, TriangleMeasure::max_area), 0.5);
  EXPECT_DOUBLE_EQ(triangle_measure_value(p.data(), right, TriangleMeasure::max_edge),
                   std::sqrt(2.0));
  EXPECT_NEAR(triangle_measure_value(p.data(), right, TriangleMeasure::min_angle), 45, 1e-12);
  EXPECT_NEAR(triangle_measure_value(p.data(), equilateral, TriangleMeasure::min_angle), 60,
              1e-12);
  EXPECT_NEAR(triangle_measure_value(p.data(), equilateral, TriangleMeasure::max_area),
              std::sqrt(3.0) / 4, 1e-15);
  // UTM magnitude: differences from a vertex keep full precision.
  std::vector<Point> utm = {{500000.25, 5000000.5}, {500001.25, 5000000.5}, {500000.25, 5000001.5}};
  EXPECT_DOUBLE_EQ(triangle_measure_value(utm.data(), right, TriangleMeasure::max_area), 0.5);
  EXPECT_NEAR(triangle_measure_value(utm.data(), right, TriangleMeasure::min_angle), 45, 1e-12);
  // Any magnitude: scaled, no overflow.
  std::vector<Point> huge = {{0, 0}, {1e300, 0}, {0, 1e300}};
  EXPECT_DOUBLE_EQ(triangle_measure_value(huge.data(), right, TriangleMeasure::max_edge),
                   std::sqrt(2.0) * 1e300);
}

TEST(TriangleRanks, RandomTriangles) {
  std::mt19937_64 rng(1);
  Tris s;
  for (int i = 0; i < 3000; ++i)
    s.add({uniform(rng, 0, 1), uniform(rng, 0, 1)}, {uniform(rng, 0, 1), uniform(rng, 0, 1)},
          {uniform(rng, 0, 1), uniform(rng, 0, 1)});
  expect_oracle(s, "random");
}

TEST(TriangleRanks, CongruentCopiesTie) {
  std::mt19937_64 rng(2);
  Tris s;
  const int kBases = 300, kCopies = 5;
  for (int i = 0; i < kBases; ++i) {
    Point q[3];
    for (Point& v : q) v = {dyadic(rng, 1), dyadic(rng, 1)};
    for (int c = 0; c < kCopies; ++c) {
      // Exact transforms: an integer translation, the mirror x -> -x, a rotation by 90 degrees,
      // and a vertex permutation.
      double ox = std::floor(uniform(rng, -1000, 1000)), oy = std::floor(uniform(rng, -1000, 1000));
      Point r[3];
      for (int k = 0; k < 3; ++k) {
        Point v = q[k];
        if (c == 1) v = {-v.x, v.y};
        if (c == 2) v = {-v.y, v.x};
        r[k] = c == 0 ? v : Point{v.x + ox, v.y + oy};
      }
      if (c == 3) std::swap(r[0], r[2]);
      if (c == 4) std::rotate(r, r + 1, r + 3);
      s.add(r[0], r[1], r[2]);
    }
  }
  for (TriangleMeasure m : kMeasures) {
    std::vector<std::int32_t> r = s.ranks(m);
    for (int i = 0; i < kBases; ++i)
      for (int c = 1; c < kCopies; ++c) ASSERT_EQ(r[kCopies * i], r[kCopies * i + c]) << name(m);
  }
  expect_oracle(s, "congruent");
}

TEST(TriangleRanks, VertexPermutationsOfGenericTrianglesTie) {
  // Full-precision coordinates: the double keys differ with the vertex order, the exact path
  // must find the ties.
  std::mt19937_64 rng(3);
  Tris s;
  for (int i = 0; i < 200; ++i) {
    Point q[3];
    for (Point& v : q) v = {uniform(rng, -1, 1), uniform(rng, -1, 1)};
    int perm[3] = {0, 1, 2};
    do s.add(q[perm[0]], q[perm[1]], q[perm[2]]);
    while (std::next_permutation(perm, perm + 3));
  }
  for (TriangleMeasure m : kMeasures) {
    std::vector<std::int32_t> r = s.ranks(m);
    for (int i = 0; i < 200; ++i)
      for (int k = 1; k < 6; ++k) ASSERT_EQ(r[6 * i], r[6 * i + k]) << name(m);
  }
  expect_oracle(s, "permutations");
}

TEST(TriangleRanks, GridTriangles) {
  // Right isosceles and 1x2 triangles on grids: massive exact ties, at several spacings and
  // origins (0.5 exact; 0.1 inexact, so near-ties; UTM integer origins).
  struct Grid {
    double x0, y0, h;
  };
  for (Grid g : {Grid{0, 0, 1}, Grid{-3, 7, 0.5}, Grid{0, 0, 0.1}, Grid{500000, 5000000, 1},
                 Grid{500000.3, 5000000.7, 0.1}}) {
    Tris s;
    auto at = [&](int i, int j) { return Point{g.x0 + i * g.h, g.y0 + j * g.h}; };
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        for (int k = 1; k <= 2; ++k) {
          s.add(at(i, j), at(i + k, j), at(i, j + k));
          s.add(at(i + k, j + k), at(i, j + k), at(i + k, j));
          s.add(at(i, j), at(i + 2 * k, j), at(i, j + k));
          s.add(at(i, j), at(i + k, j + 2 * k), at(i, j + 2 * k));
        }
    expect_oracle(s, "grid h=" + std::to_string(g.h) + " x0=" + std::to_string(g.x0));
    if (g.h == 1 || g.h == 0.5) {  // exact grid: 2 sizes x 2 shapes, all ties
      for (TriangleMeasure m : kMeasures) {
        std::vector<std::int32_t> r = s.ranks(m);
        EXPECT_LE(*std::max_element(r.begin(), r.end()), 3) << name(m);
      }
    }
  }
}

TEST(TriangleRanks, TieAcrossDoubleAndGmpKeys) {
  // The first triangle's products round (its key needs GMP), the second's arithmetic is exact in
  // doubles (its key stays a double); both have twice the area 1 + 2^-30.
  double e = std::ldexp(1, -30);
  Tris s;
  s.add({0, 0}, {1 + e, 1 + e}, {1 + 2 * e, 2 + 2 * e});
  s.add({0, 0}, {1 + e, 0}, {0, 1});
  s.add({0, 0}, {1 + e, 0}, {0, std::nextafter(1.0, 2.0)});
  EXPECT_EQ(s.ranks(TriangleMeasure::max_area), (std::vector<std::int32_t>{0, 0, 1}));
  expect_oracle(s, "cross-path tie");
}

TEST(TriangleRanks, RoundedDifferencesAreNotExact) {
  // 1 - 2^-60 is not a double: the first triangle's differences round to the second's, after
  // which all the arithmetic looks exact. Its true legs are shorter.
  double e = std::ldexp(1, -60);
  Tris s;
  s.add({e, 0}, {1, 0}, {e, 1});
  s.add({0, 0}, {1, 0}, {0, 1});
  EXPECT_EQ(s.ranks(TriangleMeasure::max_area), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(s.ranks(TriangleMeasure::max_edge), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(s.ranks(TriangleMeasure::min_angle), (std::vector<std::int32_t>{1, 0}));
  expect_oracle(s, "rounded differences");
}

TEST(TriangleRanks, NearTiesOneUlpApart) {
  std::mt19937_64 rng(4);
  for (double origin : {0.0, 1.0, 5e5, 5e6}) {
    Tris s;
    for (int i = 0; i < 300; ++i) {
      Point q[3];
      for (Point& v : q) v = {origin + uniform(rng, 0, 2), origin + uniform(rng, 0, 2)};
      s.add(q[0], q[1], q[2]);
      for (int ulps : {-2, -1, 1, 2}) {
        Point r[3] = {q[0], q[1], q[2]};
        int k = static_cast<int>(rng() % 3), coordinate = static_cast<int>(rng() % 2);
        r[k] = perturbed(r[k], coordinate, ulps);
        s.add(r[0], r[1], r[2]);
      }
    }
    expect_oracle(s, "near ties at " + std::to_string(origin));
  }
}

TEST(TriangleRanks, NearTiesPairwise) {
  // Two triangles at a time, so each rank is one exact comparison (filter or exact path).
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1500; ++i) {
    double ox = i % 2 ? 5e5 : 0, oy = i % 2 ? 5e6 : 0;
    Point q[3];
    for (Point& v : q) v = {ox + uniform(rng, 0, 1), oy + uniform(rng, 0, 1)};
    Point r[3] = {q[0], q[1], q[2]};
    int k = static_cast<int>(rng() % 3);
    r[k] = perturbed(r[k], static_cast<int>(rng() % 2), static_cast<int>(rng() % 9) - 4);
    Tris s;
    s.add(q[0], q[1], q[2]);
    s.add(r[1], r[2], r[0]);
    for (TriangleMeasure m : kMeasures) ASSERT_EQ(s.ranks(m), oracle_ranks(s, m)) << name(m);
  }
}

TEST(TriangleRanks, UtmMagnitudes) {
  std::mt19937_64 rng(6);
  Tris s;
  for (int i = 0; i < 2000; ++i) {
    Point a{500000 + uniform(rng, 0, 1000), 5000000 + uniform(rng, 0, 1000)};
    Point b{a.x + uniform(rng, -1, 1), a.y + uniform(rng, -1, 1)};
    Point c{a.x + uniform(rng, -1, 1), a.y + uniform(rng, -1, 1)};
    s.add(a, b, c);
  }
  // Congruent copies at UTM magnitude (multiples of 2^-20, integer translations: exact).
  for (int i = 0; i < 300; ++i) {
    Point a{500000 + dyadic(rng, 100), 5000000 + dyadic(rng, 100)};
    Point b{a.x + dyadic(rng, 2) - 1, a.y + dyadic(rng, 2) - 1};
    Point c{a.x + dyadic(rng, 2) - 1, a.y + dyadic(rng, 2) - 1};
    s.add(a, b, c);
    double ox = std::floor(uniform(rng, -500, 500)), oy = std::floor(uniform(rng, -500, 500));
    s.add({c.x + ox, c.y + oy}, {b.x + ox, b.y + oy}, {a.x + ox, a.y + oy});
  }
  expect_oracle(s, "UTM");
}

TEST(TriangleRanks, FilterEnclosureAdversarial) {
  // Slivers, needles, near-right angles and mixed magnitudes (inexact differences), plus
  // triangles outside the filter's range; the ranks and every enclosure must hold.
  std::mt19937_64 rng(7);
  auto any_magnitude = [&]() {
    double x = std::ldexp(uniform(rng, 1, 2), static_cast<int>(rng() % 60) - 20);
    return rng() % 2 ? x : -x;
  };
  Tris s;
  for (int i = 0; i < 1500; ++i) {
    Point a{uniform(rng, 0, 1), uniform(rng, 0, 1)}, b{uniform(rng, 0, 1), uniform(rng, 0, 1)};
    double t = uniform(rng, -0.5, 1.5), h = std::ldexp(uniform(rng, -1, 1), -(int)(rng() % 50));
    Point dir{b.x - a.x, b.y - a.y};
    s.add(a, b, {a.x + t * dir.x - h * dir.y, a.y + t * dir.y + h * dir.x});  // sliver/needle
    s.add(a, b, {b.x - (1 + h) * dir.y, b.y + dir.x});                        // near-right
    s.add({any_magnitude(), any_magnitude()}, {any_magnitude(), any_magnitude()},
          {any_magnitude(), any_magnitude()});
    Point u{5e5 + uniform(rng, 0, 1), 5e6 + uniform(rng, 0, 1)};
    s.add(u, {u.x + 1e-3 * uniform(rng, -1, 1), u.y + 1e-3 * uniform(rng, -1, 1)},
          {u.x + 1e5 * uniform(rng, -1, 1), u.y + 1e5 * uniform(rng, -1, 1)});
  }
  s.add({1e250, 0}, {0, 1e250}, {1e250, 1e250});  // differences beyond 2^200: unfiltered
  s.add({1e-250, 0}, {0, 1e-250}, {1e-250, 1e-250});
  s.add({0, 0}, {1e250, 0}, {0, 1});
  s.add({1, 1}, {1 + std::ldexp(1, -220), 1}, {1, 2});
  s.add({1e-300, 0}, {1e300, 0}, {0, 1});  // integer coordinates of ~2000 bits
  s.add({5e-324, 0}, {0, 1e-320}, {1, 1});  // subnormal coordinates
  s.add({5e-324, 0}, {0, 1e-320}, {1e-310, 1e-310});
  s.add({-1e300, -1e300}, {1e300, 1e300}, {-1e300, 1e300});
  expect_oracle(s, "adversarial");

  // How much of the bound the actual error uses (informational).
  for (TriangleMeasure m : kMeasures) {
    double worst = 0;
    for (std::size_t i = 0; i < s.m(); ++i) {
      const Point &a = s.p[s.t[3 * i]], &b = s.p[s.t[3 * i + 1]], &c = s.p[s.t[3 * i + 2]];
      detail::KeyBounds kb = detail::filtered_key(a, b, c, m);
      if (!std::isfinite(kb.lo) || kb.hi == kb.key) continue;
      mpq_class err = mpq_class(kb.key) - oracle_key(a, b, c, m);
      double ratio = std::fabs(err.get_d()) / (kb.hi - kb.key);
      worst = std::max(worst, ratio);
    }
    std::cout << name(m) << ": largest |error| / bound = " << worst << "\n";
    EXPECT_LE(worst, 1.0);
  }
}

TEST(TriangleRanks, Deterministic) {
  std::mt19937_64 rng(8);
  Tris s;
  for (int i = 0; i < 500; ++i) {
    Point q[3];
    for (Point& v : q) v = {std::round(uniform(rng, 0, 4)), std::round(uniform(rng, 0, 4))};
    if (orient(q[0], q[1], q[2]) != 0) s.add(q[0], q[1], q[2]);
  }
  for (TriangleMeasure m : kMeasures) EXPECT_EQ(s.ranks(m), s.ranks(m));
  expect_oracle(s, "small integer grid");
}
