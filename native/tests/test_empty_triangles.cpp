// Empty triangles: the output equals an O(n^4) brute force of the definition, as sets of
// vertex triples, on random, grid, collinear and cocircular inputs; every triple is ccw.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/empty_triangles.hpp"

using namespace optimaltin;

namespace {

using Triple = std::array<std::int32_t, 3>;

std::set<Triple> brute_empty(const std::vector<Point>& p) {
  std::set<Triple> out;
  auto n = static_cast<std::int32_t>(p.size());
  for (std::int32_t i = 0; i < n; ++i)
    for (std::int32_t j = i + 1; j < n; ++j)
      for (std::int32_t k = j + 1; k < n; ++k) {
        int o = orient(p[i], p[j], p[k]);
        if (o == 0) continue;
        std::int32_t a = i, b = o > 0 ? j : k, c = o > 0 ? k : j;  // ccw
        bool empty = true;
        for (std::int32_t r = 0; r < n && empty; ++r)
          if (r != i && r != j && r != k)
            empty = !(orient(p[a], p[b], p[r]) >= 0 && orient(p[b], p[c], p[r]) >= 0 &&
                      orient(p[c], p[a], p[r]) >= 0);
        if (empty) out.insert({i, j, k});
      }
  return out;
}

std::set<Triple> fast_empty(const std::vector<Point>& p) {
  Progress quiet;
  std::vector<std::int32_t> t = empty_triangles(p.data(), p.size(), quiet);
  EXPECT_EQ(t.size() % 3, 0u);
  std::set<Triple> out;
  for (std::size_t m = 0; m + 2 < t.size(); m += 3) {
    EXPECT_GT(orient(p[t[m]], p[t[m + 1]], p[t[m + 2]]), 0);
    Triple s = {t[m], t[m + 1], t[m + 2]};
    std::sort(s.begin(), s.end());
    EXPECT_TRUE(out.insert(s).second) << "reported twice";
  }
  return out;
}

void expect_matches(const std::vector<Point>& p, const char* what, int seed) {
  std::set<Triple> fast = fast_empty(p), brute = brute_empty(p);
  EXPECT_EQ(fast.size(), brute.size()) << what << " seed " << seed << " n " << p.size();
  EXPECT_TRUE(fast == brute) << what << " seed " << seed << " n " << p.size();
}

std::vector<Point> dedup_keep_order(const std::vector<Point>& p) {
  std::vector<Point> out;
  for (const Point& q : p)
    if (std::find(out.begin(), out.end(), q) == out.end()) out.push_back(q);
  return out;
}

std::vector<Point> random_reals(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(n);
  for (Point& q : p) q = {u(rng), u(rng)};
  return p;
}

std::vector<Point> random_ints(std::mt19937& rng, int n, int range) {
  std::uniform_int_distribution<int> u(0, range);
  std::vector<Point> p(n);
  for (Point& q : p) q = {double(u(rng)), double(u(rng))};
  return dedup_keep_order(p);
}

std::vector<Point> shuffled_grid(std::mt19937& rng, int nx, int ny) {
  std::vector<Point> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) p.push_back({double(i), double(j)});
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

// Points on a few lines through common points, plus noise.
std::vector<Point> collinear_heavy(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> t(-5, 5), line(0, 4);
  std::vector<Point> p;
  for (int i = 0; i < n; ++i) {
    int s = t(rng);
    switch (line(rng)) {
      case 0: p.push_back({double(s), double(s)}); break;
      case 1: p.push_back({double(s), double(-s)}); break;
      case 2: p.push_back({0.0, double(s)}); break;
      case 3: p.push_back({double(s), 1.0}); break;
      default: p.push_back({double(t(rng)), double(t(rng))});
    }
  }
  return dedup_keep_order(p);
}

// Exactly cocircular integer points (Pythagorean: radius 5 and 25), optionally with the centre.
std::vector<Point> cocircular(std::mt19937& rng, bool centre) {
  std::vector<Point> p;
  for (int x = -25; x <= 25; ++x)
    for (int y = -25; y <= 25; ++y)
      if (x * x + y * y == 625 || x * x + y * y == 25) p.push_back({double(x), double(y)});
  if (centre) p.push_back({0, 0});
  std::shuffle(p.begin(), p.end(), rng);
  if (p.size() > 40) p.resize(40);
  return p;
}

}  // namespace

TEST(EmptyTriangles, MatchesBruteForceRandom) {
  for (int seed = 0; seed < 120; ++seed) {
    std::mt19937 rng(seed);
    expect_matches(random_reals(rng, 3 + seed % 38), "reals", seed);
  }
}

TEST(EmptyTriangles, MatchesBruteForceSmallIntegers) {
  for (int seed = 0; seed < 150; ++seed) {
    std::mt19937 rng(100 + seed);
    expect_matches(random_ints(rng, 3 + seed % 38, 2 + seed % 7), "ints", seed);
  }
}

TEST(EmptyTriangles, MatchesBruteForceGrids) {
  std::mt19937 rng(7);
  for (int nx = 1; nx <= 6; ++nx)
    for (int ny = 1; ny <= 6; ++ny)
      expect_matches(shuffled_grid(rng, nx, ny), "grid", nx * 10 + ny);
}

TEST(EmptyTriangles, MatchesBruteForceCollinearHeavy) {
  for (int seed = 0; seed < 100; ++seed) {
    std::mt19937 rng(300 + seed);
    expect_matches(collinear_heavy(rng, 4 + seed % 36), "collinear", seed);
  }
}

TEST(EmptyTriangles, MatchesBruteForceCocircular) {
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(400 + seed);
    expect_matches(cocircular(rng, seed % 2 == 0), "cocircular", seed);
  }
}

TEST(EmptyTriangles, DegenerateInputs) {
  Progress quiet;
  std::vector<Point> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_TRUE(empty_triangles(line.data(), line.size(), quiet).empty());
  std::vector<Point> two = {{0, 0}, {1, 0}};
  EXPECT_TRUE(empty_triangles(two.data(), two.size(), quiet).empty());
  std::vector<Point> dup = {{0, 0}, {1, 0}, {0, 1}, {0, 0}};
  EXPECT_THROW(empty_triangles(dup.data(), dup.size(), quiet), DuplicateError);
  // Convex position: every triangle is empty.
  std::vector<Point> hexagon;
  for (int k = 0; k < 6; ++k)
    hexagon.push_back({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3)});
  EXPECT_EQ(empty_triangles(hexagon.data(), hexagon.size(), quiet).size(), 3u * 20u);
}

TEST(EmptyTriangles, CancelThrows) {
  std::mt19937 rng(1);
  std::vector<Point> p = random_reals(rng, 300);
  Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
  EXPECT_THROW(empty_triangles(p.data(), p.size(), cancel), Canceled);
}
