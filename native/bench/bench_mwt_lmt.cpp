// LMT-skeleton figures in the form of Haas's Table 2 (uniform points in the unit square by
// default): diamond edges, possible and certain edges after LMT and after LMT+, the seconds of
// each stage and the peak memory; the plain loop also in CPU seconds (all threads) and, with
// --threads k > 1 (parallel loops, Haas §4.4), the number of edges left for the root (plain loop,
// LMT+).
// Usage: bench_mwt_lmt [--seeds k] [--no-plus] [--threads k]
//                      [--dist uniform|normal|clustered|grid] [--file points.bin] n1 n2 ...
// (default: 1000 10000 100000; --file: the points of a file, bench_inputs.hpp format, instead)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_halfedges.hpp"
#include "optimaltin/mwt_lmt.hpp"

using namespace optimaltin;

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes;
  int seeds = 1;
  bool plus = true;
  unsigned threads = 1;
  std::string dist = "uniform", file;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--seeds") && a + 1 < argc)
      seeds = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--dist") && a + 1 < argc)
      dist = argv[++a];
    else if (!std::strcmp(argv[a], "--threads") && a + 1 < argc)
      threads = static_cast<unsigned>(std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--file") && a + 1 < argc)
      file = argv[++a];
    else if (!std::strcmp(argv[a], "--no-plus"))
      plus = false;
    else
      sizes.push_back(static_cast<std::size_t>(std::atof(argv[a])));
  }
  std::vector<Point> from_file;
  if (!file.empty()) from_file = bench::read_points(file), sizes = {from_file.size()}, seeds = 1;
  if (sizes.empty()) sizes = {1000, 10000, 100000};
  std::printf("%9s %4s %11s %10s %10s %10s %10s | %7s %7s %7s %7s %7s %7s %7s | %3s %7s %8s %8s\n",
              "n", "seed", "diamond", "poss.LMT", "poss.LMT+", "cert.LMT", "cert.LMT+", "t_diam",
              "t_half", "t_init", "t_loop", "t_cert", "t_plus", "MiB", "thr", "cpuloop", "root",
              "root+");
  for (std::size_t n : sizes)
    for (int seed = 0; seed < seeds; ++seed) {
      std::vector<Point> raw = file.empty() ? bench::generate(dist, n, 1000 + seed) : from_file;
      std::vector<std::int32_t> order = hilbert_order(raw.data(), n);
      std::vector<Point> p(n);
      for (std::size_t i = 0; i < n; ++i) p[i] = raw[order[i]];
      auto t0 = bench::Clock::now();
      std::vector<MwtEdge> edges = diamond_edges(p.data(), n);
      auto t1 = bench::Clock::now();
      MwtGraph g = build_halfedges(p.data(), n, edges, nullptr, threads);
      auto t2 = bench::Clock::now();
      const LmtPlus mode = plus ? LmtPlus::kAlways : LmtPlus::kNever;
      LmtStats s = lmt_skeleton(g, p.data(), mode, nullptr, threads);
      std::printf("%9zu %4d %11zu %10zu %10zu %10zu %10zu |"
                  " %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.0f | %3u %7.3f %8zu %8zu\n",
                  n, seed, s.edges, s.possible_lmt, s.possible_plus, s.certain_lmt, s.certain_plus,
                  bench::seconds(t0, t1), bench::seconds(t1, t2), s.seconds_init, s.seconds_loop,
                  s.seconds_certain, s.seconds_plus, bench::peak_rss_mib(), threads,
                  s.cpu_seconds_loop, s.loop_root_edges, s.plus_root_edges);
      std::fflush(stdout);
    }
  return 0;
}
