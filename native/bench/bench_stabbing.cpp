// Benchmark driver for the stabbing-number heuristics (not a test): uniform random points
// renumbered along a Hilbert curve (as the Python layer does), their Delaunay triangulation, the
// flip heuristic from Delaunay, the BER-style greedy with the Delaunay edges plus the other
// diagonal of every strictly convex Delaunay quad as candidates (zero base bounds), and the flip
// heuristic from the greedy result. Times and stabbing numbers, one JSON line.
//
//   bench_stabbing N [--seed S] [--dist uniform|normal|clustered|grid] [--no-greedy] [--k K]
#include <cstdio>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/stabbing_flip.hpp"
#include "optimaltin/stabbing_greedy.hpp"
#include "optimaltin/stabs.hpp"

using optimaltin::Point;
using optimaltin::Triangulation;

namespace {

std::vector<std::int32_t> delaunay_candidates(const std::vector<Point>& p, const Triangulation& dt) {
  std::vector<std::int32_t> c;
  for (std::size_t i = 0; i < dt.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = dt.halfedges[e];
    if (f >= 0 && f < e) continue;
    std::int32_t a = dt.triangles[e], b = dt.triangles[optimaltin::next_halfedge(e)];
    c.push_back(a), c.push_back(b);
    if (f < 0) continue;
    std::int32_t v = dt.triangles[optimaltin::prev_halfedge(e)];
    std::int32_t w = dt.triangles[optimaltin::prev_halfedge(f)];
    if (optimaltin::orient(p[v], p[a], p[w]) > 0 && optimaltin::orient(p[v], p[w], p[b]) > 0)
      c.push_back(v), c.push_back(w);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_stabbing N [--seed S] [--dist D] [--no-greedy] [--k K]\n");
    return 2;
  }
  auto n = static_cast<std::size_t>(std::stod(argv[1]));
  std::uint64_t seed = 1;
  std::string dist = "uniform";
  bool greedy = true;
  int k = -1;
  for (int i = 2; i < argc; ++i) {
    std::string key = argv[i];
    if (key == "--no-greedy") greedy = false;
    else if (key == "--seed" && i + 1 < argc) seed = std::stoull(argv[++i]);
    else if (key == "--dist" && i + 1 < argc) dist = argv[++i];
    else if (key == "--k" && i + 1 < argc) k = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "bench_stabbing: unknown option %s\n", key.c_str());
      return 2;
    }
  }
  std::vector<Point> input = bench::generate(dist, n, seed);
  std::vector<std::int32_t> order = optimaltin::hilbert_order(input.data(), n);
  std::vector<Point> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = input[order[i]];
  optimaltin::Progress progress;

  auto t0 = bench::Clock::now();
  Triangulation dt = optimaltin::delaunay(p.data(), n, progress);
  auto t1 = bench::Clock::now();
  optimaltin::StabbingFlipStats fs;
  Triangulation flipped = optimaltin::stabbing_flip(p.data(), n, dt, k, k >= 0 ? &dt : nullptr,
                                                    progress, &fs);
  auto t2 = bench::Clock::now();
  std::printf(
      "{\"tool\": \"bench_stabbing\", \"dist\": \"%s\", \"n\": %zu, \"k\": %d, \"delaunay_s\": %.3f, "
      "\"flip_s\": %.3f, \"delaunay_stabbing\": %d, \"flip_stabbing\": %d, \"phase1_flips\": %zu, "
      "\"phase2_flips\": %zu, \"sweeps\": %zu, \"walked_stabs\": %zu, \"evaluated\": %zu",
      dist.c_str(), n, k, bench::seconds(t0, t1), bench::seconds(t1, t2), fs.start_stabbing,
      fs.final_stabbing, fs.phase1_flips, fs.phase2_flips, fs.sweeps, fs.walked_stabs, fs.evaluated);
  if (greedy) {
    std::vector<std::int32_t> c = delaunay_candidates(p, dt);
    std::vector<std::int32_t> bv(optimaltin::stab_axis(p.data(), n, 0).stabs(), 0);
    std::vector<std::int32_t> bh(optimaltin::stab_axis(p.data(), n, 1).stabs(), 0);
    optimaltin::StabbingGreedyStats gs;
    auto t3 = bench::Clock::now();
    Triangulation g = optimaltin::stabbing_greedy(p.data(), n, c.data(), c.size() / 2, bv.data(),
                                                  bh.data(), progress, &gs);
    auto t4 = bench::Clock::now();
    optimaltin::StabbingFlipStats gf;
    optimaltin::stabbing_flip(p.data(), n, g, -1, nullptr, progress, &gf);
    auto t5 = bench::Clock::now();
    std::printf(
        ", \"candidates\": %zu, \"inserted\": %zu, \"greedy_s\": %.3f, \"greedy_stabbing\": %d, "
        "\"greedy_bound\": %d, \"rescored\": %zu, \"crossing\": %zu, \"greedy_flip_s\": %.3f, "
        "\"greedy_flip_stabbing\": %d, \"greedy_flip_phase1\": %zu, \"greedy_flip_phase2\": %zu",
        c.size() / 2, gs.inserted.size() / 2, bench::seconds(t3, t4), gf.start_stabbing,
        gs.lower_bound, gs.rescored, gs.crossing, bench::seconds(t4, t5), gf.final_stabbing,
        gf.phase1_flips, gf.phase2_flips);
  }
  std::printf(", \"peak_rss_mib\": %.1f}\n", bench::peak_rss_mib());
  return 0;
}
