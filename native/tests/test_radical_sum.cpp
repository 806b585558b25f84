// Exact comparison of total lengths: equal sums written differently, near-ties far below double
// resolution (known sign by a series expansion), and random comparisons against an independent
// 4000-bit MPFR evaluation.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <random>
#include <vector>

#include "optimaltin/radical_sum.hpp"

using namespace optimaltin;

namespace {

// Points: p[2i] = origin_i, p[2i+1] = origin_i + (dx, dy); edge i joins them.
struct Builder {
  std::vector<Point> p;
  MwtEdge add(double ox, double oy, double dx, double dy) {
    p.push_back({ox, oy});
    p.push_back({ox + dx, oy + dy});
    auto i = static_cast<std::int32_t>(p.size());
    return {i - 2, i - 1};
  }
};

int compare(const Builder& b, const std::vector<MwtEdge>& x, const std::vector<MwtEdge>& y) {
  return compare_total_length(b.p.data(), x, y);
}

// Reference: sum a - sum b at 4000 bits (exact squares, one rounding per sqrt and addition).
// Returns the sign, or 2 when |value| < 2^-3000 (treated as zero by the caller).
int reference_sign(const std::vector<Point>& p, const std::vector<MwtEdge>& a,
                   const std::vector<MwtEdge>& b) {
  mpfr_t sum, dx, dy, t;
  for (mpfr_ptr x : {sum, dx, dy, t}) mpfr_init2(x, 4000);
  mpfr_set_zero(sum, 1);
  auto acc = [&](const std::vector<MwtEdge>& edges, int sign) {
    for (const MwtEdge& e : edges) {
      mpfr_set_d(dx, p[e.t].x, MPFR_RNDN);
      mpfr_sub_d(dx, dx, p[e.s].x, MPFR_RNDN);  // exact at 4000 bits
      mpfr_set_d(dy, p[e.t].y, MPFR_RNDN);
      mpfr_sub_d(dy, dy, p[e.s].y, MPFR_RNDN);
      mpfr_hypot(t, dx, dy, MPFR_RNDN);
      if (sign > 0)
        mpfr_add(sum, sum, t, MPFR_RNDN);
      else
        mpfr_sub(sum, sum, t, MPFR_RNDN);
    }
  };
  acc(a, 1);
  acc(b, -1);
  int s = mpfr_sgn(sum);
  if (s != 0 && mpfr_get_exp(sum) < -3000) s = 2;
  if (s == 0) s = 2;
  for (mpfr_ptr x : {sum, dx, dy, t}) mpfr_clear(x);
  return s;
}

}  // namespace

TEST(RadicalSum, EqualSumsWrittenDifferently) {
  Builder b;
  // sqrt 8 + sqrt 2 = 3 sqrt 2.
  MwtEdge e8 = b.add(0, 0, 2, 2), e2 = b.add(10, 0, 1, 1);
  MwtEdge f1 = b.add(20, 0, -1, 1), f2 = b.add(30, 5, 1, -1), f3 = b.add(40, 7, -1, -1);
  EXPECT_EQ(compare(b, {e8, e2}, {f1, f2, f3}), 0);
  EXPECT_EQ(compare(b, {f1, f2, f3}, {e8, e2}), 0);
  EXPECT_EQ(compare(b, {e8, e2}, {f1, f2}), 1);
  EXPECT_EQ(compare(b, {f1, f2}, {e8, e2}), -1);
  // sqrt 5 + sqrt 20 = sqrt 45, at a dyadic scale and offset (coordinates not integers).
  const double s = 0.375;
  MwtEdge g5 = b.add(0.125, 3.5, s * 1, s * 2), g20 = b.add(-7.25, 1, s * 4, s * -2);
  MwtEdge g45 = b.add(100.5, -3, s * -6, s * 3);
  EXPECT_EQ(compare(b, {g5, g20}, {g45}), 0);
  // Mixed classes: (sqrt 2 + sqrt 8) + sqrt 5 + sqrt 20 = 3 sqrt 2 + sqrt 45 ... scaled by 1.
  MwtEdge h5 = b.add(1, 1, 1, 2), h20 = b.add(2, 2, 2, 4), h45 = b.add(3, 3, 3, 6);
  EXPECT_EQ(compare(b, {e8, h5, e2, h20}, {f1, h45, f2, f3}), 0);
  EXPECT_EQ(compare(b, {e8, h5, e2, h20}, {f1, h45, f2}), 1);
  // Common edges cancel; empty sides.
  EXPECT_EQ(compare(b, {e8, e2}, {e2, e8}), 0);
  EXPECT_EQ(compare(b, {}, {}), 0);
  EXPECT_EQ(compare(b, {e2}, {}), 1);
  EXPECT_EQ(compare(b, {}, {e2}), -1);
  // The same edge reversed is the same length.
  EXPECT_EQ(compare(b, {e8}, {MwtEdge{e8.t, e8.s}}), 0);
}

TEST(RadicalSum, NearTiesBelowDoubleResolution) {
  // X + sqrt(X^2 + 25) - sqrt(X^2 + 9) - sqrt(X^2 + 16) = -36 / X^3 + O(X^-5): first orders
  // agree (0 + 25 = 9 + 16), the difference is ~1e-19 relative at X = 1e5.
  for (double X : {1e4, 1e5, 1e6, 3e7}) {
    Builder b;
    MwtEdge a0 = b.add(0, 0, X, 0), a5 = b.add(1, 2, X, 5);
    MwtEdge b3 = b.add(5, 5, X, 3), b4 = b.add(-3, 7, X, 4);
    EXPECT_EQ(compare(b, {a0, a5}, {b3, b4}), -1) << X;
    EXPECT_EQ(compare(b, {b3, b4}, {a0, a5}), 1) << X;
    EXPECT_EQ(reference_sign(b.p, {a0, a5}, {b3, b4}), -1) << X;
  }
  // Large coordinates, relative difference ~1e-16: one coordinate moved by one ulp.
  double big = 12345678.0;
  std::vector<Point> p = {{0, 0},           {big, 0.75 * big},
                          {3, -1},          {3 + 0.75 * big, -1 + big},
                          {0, 0},           {std::nextafter(big, 2 * big), 0.75 * big},
                          {-big, 4}};
  MwtEdge x{0, 1}, y{2, 3}, z{4, 5}, w{1, 6};
  EXPECT_EQ(compare_total_length(p.data(), {x}, {y}), 0);
  EXPECT_EQ(compare_total_length(p.data(), {x}, {z}), -1);
  EXPECT_EQ(compare_total_length(p.data(), {x, w}, {z, w}), -1);
  EXPECT_EQ(compare_total_length(p.data(), {y, w}, {w, z}), -1);
  EXPECT_EQ(compare_total_length(p.data(), {z, w}, {y, w}), 1);
  EXPECT_EQ(reference_sign(p, {x, w}, {z, w}), -1);
}

// Near-ties across the zones of the floating filters (doubles, then long double, then exact):
// sqrt(X^2 + a^2) + sqrt(X^2 + b^2) - sqrt(X^2 + c^2) - sqrt(X^2 + d^2) with a^2 + b^2 = c^2 + d^2
// is about (c^4 + d^4 - a^4 - b^4) / (8 X^3), from 1e-8 to 1e-30 of the total as X grows.
TEST(RadicalSum, NearTiesAcrossTheFilters) {
  const int quads[][4] = {{0, 5, 3, 4}, {1, 7, 5, 5}, {1, 8, 4, 7}, {2, 9, 6, 7}, {0, 25, 7, 24},
                          {5, 5, 1, 7}, {3, 11, 7, 9}};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> exponent(2.0, 9.0), origin(-1e3, 1e3);
  int checked = 0;
  for (int round = 0; round < 4000; ++round) {
    const int* q = quads[round % 7];
    const double X = std::round(std::pow(10.0, exponent(rng)));
    Builder b;
    std::vector<MwtEdge> lhs, rhs;
    for (int i = 0; i < 4; ++i) {
      MwtEdge e = b.add(std::round(origin(rng)), std::round(origin(rng)), X, q[i]);
      (i < 2 ? lhs : rhs).push_back(e);
    }
    const int expected = reference_sign(b.p, lhs, rhs);
    if (expected == 2) continue;  // below 2^-3000: not a case for this test
    ASSERT_EQ(compare(b, lhs, rhs), expected) << "X = " << X << " quad " << round % 7;
    ASSERT_EQ(compare(b, rhs, lhs), -expected);
    ++checked;
  }
  EXPECT_GT(checked, 3900);
}

TEST(RadicalSum, RandomAgainstMpfr) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> coord(-1000.0, 1000.0);
  std::uniform_int_distribution<int> small(-6, 6);
  int decided_zero = 0;
  for (int round = 0; round < 3000; ++round) {
    std::vector<Point> p;
    int mode = round % 3;
    for (int i = 0; i < 12; ++i) {
      if (mode == 0)
        p.push_back({coord(rng), coord(rng)});
      else
        p.push_back({static_cast<double>(small(rng)), static_cast<double>(small(rng))});
    }
    std::uniform_int_distribution<int> pick(0, 11), count(0, 6);
    auto edges = [&] {
      std::vector<MwtEdge> e;
      for (int k = count(rng); k > 0; --k) {
        int s = pick(rng), t = pick(rng);
        if (s != t) e.push_back({s, t});
      }
      return e;
    };
    std::vector<MwtEdge> a = edges(), b = edges();
    if (mode == 0 && !a.empty()) {
      // A near tie: b = a with one edge rebuilt from a translated, one-ulp-perturbed copy.
      b = a;
      Point s = p[a[0].s], t = p[a[0].t];
      p.push_back({s.x + 1, s.y});
      p.push_back({std::nextafter(t.x + 1, 1e9), t.y});
      b[0] = {12, 13};
    }
    int got = compare_total_length(p.data(), a, b);
    int ref = reference_sign(p, a, b);
    if (ref == 2) {
      EXPECT_EQ(got, 0) << "round " << round;
      ++decided_zero;
    } else {
      EXPECT_EQ(got, ref) << "round " << round;
    }
    EXPECT_EQ(compare_total_length(p.data(), b, a), -got);
  }
  EXPECT_GT(decided_zero, 10);  // the integer rounds tie now and then
}
