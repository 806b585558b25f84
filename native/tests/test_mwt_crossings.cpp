// Crossing tests of the LMT stage: crossed_segments against the all-pairs definition on random,
// gridded (many collinear and parallel segments, shared endpoints) and clustered segment sets,
// in Hilbert-like and in shuffled order, on 1-3 threads; an exception from the progress callback
// reaches the caller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_crossings.hpp"

using namespace optimaltin;

namespace {

bool cross(const std::vector<Point>& p, const MwtEdge& e, const MwtEdge& f) {
  if (e.s == f.s || e.s == f.t || e.t == f.s || e.t == f.t) return false;
  return orient(p[e.s], p[e.t], p[f.s]) * orient(p[e.s], p[e.t], p[f.t]) < 0 &&
         orient(p[f.s], p[f.t], p[e.s]) * orient(p[f.s], p[f.t], p[e.t]) < 0;
}

std::vector<std::uint8_t> brute_force(const std::vector<Point>& p,
                                      const std::vector<MwtEdge>& seg) {
  std::vector<std::uint8_t> out(seg.size(), 0);
  for (std::size_t k = 0; k < seg.size(); ++k)
    for (std::size_t l = k + 1; l < seg.size(); ++l)
      if (cross(p, seg[k], seg[l])) out[k] = out[l] = 1;
  return out;
}

// Segments from each point to a few of the next points in Hilbert order (short, local, as the
// pipeline's), dropping those through a third point.
std::vector<MwtEdge> local_segments(const std::vector<Point>& p, std::mt19937& rng, int reach) {
  std::vector<MwtEdge> seg;
  const int n = static_cast<int>(p.size());
  std::uniform_int_distribution<int> step(1, reach);
  for (int s = 0; s < n; ++s)
    for (int j = 0; j < 3; ++j) {
      const int t = s + step(rng);
      if (t >= n) continue;
      bool through = false;
      for (int r = 0; r < n && !through; ++r)
        through = r != s && r != t && orient(p[s], p[t], p[r]) == 0 &&
                  strictly_between(p[s], p[t], p[r]);
      if (!through) seg.push_back({s, t});
    }
  return seg;
}

std::vector<Point> hilbert_sorted(std::vector<Point> p) {
  std::vector<std::int32_t> order = hilbert_order(p.data(), p.size());
  std::vector<Point> out;
  for (std::int32_t i : order) out.push_back(p[i]);
  return out;
}

void check_all_ways(const std::vector<Point>& p, std::vector<MwtEdge> seg, std::mt19937& rng) {
  const std::vector<std::uint8_t> expected = brute_force(p, seg);
  for (unsigned threads : {1u, 2u, 3u})
    EXPECT_EQ(crossed_segments(p.data(), seg, threads), expected) << threads << " threads";
  std::vector<std::size_t> perm(seg.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<MwtEdge> shuffled;
  std::vector<std::uint8_t> expected_shuffled;
  for (std::size_t k : perm) shuffled.push_back(seg[k]), expected_shuffled.push_back(expected[k]);
  EXPECT_EQ(crossed_segments(p.data(), shuffled, 2), expected_shuffled) << "shuffled";
}

}  // namespace

TEST(MwtCrossings, RandomSegments) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n : {2, 3, 10, 100, 700}) {
    std::vector<Point> p(n);
    for (Point& q : p) q = {u(rng), u(rng)};
    p = hilbert_sorted(p);
    std::vector<MwtEdge> seg = local_segments(p, rng, n < 20 ? 2 : 12);
    const std::vector<std::uint8_t> expected = brute_force(p, seg);
    if (n == 700) {  // the instance must exercise both answers
      EXPECT_GT(std::count(expected.begin(), expected.end(), 1), 100);
      EXPECT_GT(std::count(expected.begin(), expected.end(), 0), 100);
    }
    check_all_ways(p, seg, rng);
  }
}

TEST(MwtCrossings, GridsAndClusters) {
  std::mt19937 rng(11);
  std::vector<Point> grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid.push_back({1e5 + i, 4e6 + j});  // UTM-like magnitudes
  grid = hilbert_sorted(grid);
  check_all_ways(grid, local_segments(grid, rng, 25), rng);

  std::normal_distribution<double> g(0.0, 1e-3);
  std::vector<Point> clusters;
  for (int c = 0; c < 5; ++c)
    for (int i = 0; i < 120; ++i) clusters.push_back({c * 0.3 + g(rng), (c % 2) * 0.5 + g(rng)});
  clusters = hilbert_sorted(clusters);
  check_all_ways(clusters, local_segments(clusters, rng, 40), rng);

  // Long segments across the whole set (far from list order).
  std::vector<MwtEdge> far;
  for (int k = 0; k < 300; ++k) far.push_back({k, static_cast<int>(clusters.size()) - 1 - k});
  check_all_ways(clusters, far, rng);
}

TEST(MwtCrossings, NearlyAllCrossedAroundAnEmptyRegion) {
  // Chords of a jittered circle (nearly every one crosses many), its sides (crossing none), and
  // a few segments beside it (some crossed, some not): the join stops early where every segment
  // of two nodes is known crossed, and must still find the few that are not.
  std::mt19937 rng(21);
  std::normal_distribution<double> jitter(0.0, 1e-3);
  std::vector<Point> p;
  const int m = 120;
  for (int i = 0; i < m; ++i) {
    const double a = 2 * 3.141592653589793 * i / m, r = 1 + jitter(rng);
    p.push_back({r * std::cos(a), r * std::sin(a)});
  }
  for (int i = 0; i < 6; ++i) p.push_back({3.0 + 0.1 * i, 0.05 * (i % 2)});
  std::vector<MwtEdge> seg;
  for (int s = 0; s < m; ++s)
    for (int t = s + 1; t < m; ++t)
      if (t - s == 1 || t - s == m - 1 || (s * 7 + t * 3) % 5 == 0) seg.push_back({s, t});
  for (int i = 0; i + 2 < 6; ++i) seg.push_back({m + i, m + i + 2});
  seg.push_back({m, m + 1});
  const std::vector<std::uint8_t> expected = brute_force(p, seg);
  const auto uncrossed = std::count(expected.begin(), expected.end(), 0);
  EXPECT_GT(uncrossed, m);  // the sides, and some beside the circle
  EXPECT_LT(uncrossed, static_cast<long>(seg.size()) / 4);
  check_all_ways(p, seg, rng);
  check_all_ways(hilbert_sorted(p), seg, rng);
}

TEST(MwtCrossings, ProgressExceptionReachesCaller) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> p(3000);
  for (Point& q : p) q = {u(rng), u(rng)};
  p = hilbert_sorted(p);
  std::vector<MwtEdge> seg;
  for (int s = 0; s + 5 < 3000; ++s) seg.push_back({s, s + 5});
  // The calling thread ticks at least once, however the tasks fall to the threads.
  for (unsigned threads : {1u, 2u}) {
    int calls = 0;
    auto tick = [&calls](double) {
      ++calls;
      throw std::runtime_error("stop");
    };
    EXPECT_THROW(crossed_segments(p.data(), seg, threads, tick), std::runtime_error);
    EXPECT_EQ(calls, 1);
  }
  // A callback that throws later, on one thread: the tasks stop there.
  int calls = 0;
  auto later = [&calls](double) {
    if (++calls == 3) throw std::runtime_error("stop");
  };
  EXPECT_THROW(crossed_segments(p.data(), seg, 1, later), std::runtime_error);
  EXPECT_EQ(calls, 3);
}

TEST(MwtCrossings, AxisParallelAndTouchingBoxes) {
  // A horizontal and a vertical segment (boxes of zero height and width) cross; segments whose
  // boxes only touch do not.
  const std::vector<Point> p = {{0, 1}, {2, 1}, {1, 0}, {1, 2}, {2, 2}, {3, 3}, {3, 2}, {4, 1}};
  const std::vector<MwtEdge> seg = {{0, 1}, {2, 3}, {4, 5}, {6, 7}};
  const std::vector<std::uint8_t> expected = {1, 1, 0, 0};
  EXPECT_EQ(brute_force(p, seg), expected);
  for (unsigned threads : {1u, 2u}) EXPECT_EQ(crossed_segments(p.data(), seg, threads), expected);
}
