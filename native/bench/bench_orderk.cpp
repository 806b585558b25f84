// Benchmark driver for the order-k stages of the native core (not a test): the points renumbered
// along a Hilbert curve as the Python binding does, then the Delaunay triangulation, the
// order-k candidates, the subdivision and the dynamic programs, each timed.
//
//   bench_orderk --dist uniform|normal|clustered|grid --n N --k K [--seed S] [--threads T]
//                [--objective minima|length]
//
// z for the minima objective: sin(6x) + sin(9y + 1) + 0.5 sin(23(x + y)) on the unit square
// (a rough synthetic terrain; ranks by (z, index)). Prints one JSON line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/orderk.hpp"

int main(int argc, char** argv) {
  std::string dist = "uniform", objective = "minima";
  std::size_t n = 100000;
  int k = 3, threads = 0;
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string key = argv[i], value = argv[i + 1];
    if (key == "--dist") dist = value;
    else if (key == "--n") n = static_cast<std::size_t>(std::stod(value));
    else if (key == "--k") k = std::stoi(value);
    else if (key == "--seed") seed = std::stoull(value);
    else if (key == "--threads") threads = std::stoi(value);
    else if (key == "--objective") objective = value;
    else {
      std::fprintf(stderr, "bench_orderk: unknown option %s\n", key.c_str());
      return 2;
    }
  }
  std::vector<optimaltin::Point> input = bench::generate(dist, n, seed);
  optimaltin::Progress progress;
  auto t0 = bench::Clock::now();
  std::vector<std::int32_t> order = optimaltin::hilbert_order(input.data(), n);
  std::vector<optimaltin::Point> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = input[order[i]];
  auto t1 = bench::Clock::now();
  optimaltin::Triangulation dt = optimaltin::delaunay(p.data(), n, progress);
  auto t2 = bench::Clock::now();
  auto c = optimaltin::order_k_candidates(p.data(), n, dt, k, progress, threads);
  auto t3 = bench::Clock::now();
  auto s = optimaltin::order_k_subdivision(p.data(), n, dt, c, progress);
  auto t4 = bench::Clock::now();
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i)
    z[i] = std::sin(6 * p[i].x) + std::sin(9 * p[i].y + 1) + 0.5 * std::sin(23 * (p[i].x + p[i].y));
  std::vector<std::int32_t> by_height(n), rank(n);
  std::iota(by_height.begin(), by_height.end(), 0);
  std::sort(by_height.begin(), by_height.end(), [&](std::int32_t a, std::int32_t b) {
    return z[a] < z[b] || (z[a] == z[b] && order[a] < order[b]);
  });
  for (std::size_t i = 0; i < n; ++i) rank[by_height[i]] = static_cast<std::int32_t>(i);
  auto t5 = bench::Clock::now();
  auto hull = optimaltin::hull_vertices(dt, n);
  auto sol = optimaltin::order_k_optimize(
      p.data(), rank.data(), n, hull.data(), c, s,
      objective == "length" ? optimaltin::OrderKObjective::length : optimaltin::OrderKObjective::minima,
      false, progress);
  auto t6 = bench::Clock::now();
  std::printf(
      "{\"tool\": \"bench_orderk\", \"dist\": \"%s\", \"n\": %zu, \"k\": %d, \"objective\": \"%s\", "
      "\"threads\": %d, \"hilbert_s\": %.4f, \"delaunay_s\": %.4f, \"candidates_s\": %.4f, "
      "\"subdivision_s\": %.4f, \"optimize_s\": %.4f, \"candidate_edges\": %zu, "
      "\"candidate_triangles\": %zu, \"regions\": %zu, \"hard_faces\": %zu, \"value\": %.17g, "
      "\"peak_rss_mib\": %.1f}\n",
      dist.c_str(), n, k, objective.c_str(), threads, bench::seconds(t0, t1),
      bench::seconds(t1, t2), bench::seconds(t2, t3), bench::seconds(t3, t4),
      bench::seconds(t5, t6), c.num_edges(), c.num_triangles(), s.regions.size(),
      sol.hard_faces.size(), sol.dp_value, bench::peak_rss_mib());
  return 0;
}
