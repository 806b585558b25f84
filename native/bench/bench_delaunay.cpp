// Benchmark driver for the Optimal TIN Delaunay core (not a test; run by
// tests/benchmarks/bench_delaunay.py, which repeats it and compares it with CGAL in the same run).
//
//   bench_delaunay --file points.bin [--dataset NAME]
//   bench_delaunay --dist uniform|normal|clustered|grid --n N [--seed S]
//   bench_delaunay --dist ... --n N --dump points.bin      (write the points, do not triangulate)
//
// points.bin: uint64 n (little endian), then n pairs of float64 x, y. Generated distributions are
// seeded (std::mt19937_64, libstdc++'s distributions) so the same arguments give the same points:
//   uniform    x, y uniform in [0, 1)
//   normal     x, y standard normal
//   clustered  100 centres uniform in [0, 1)^2, each point normal (sigma 0.005) around a centre
//              chosen uniformly
//   grid       the first n nodes of a ceil(sqrt n)-wide integer grid, row by row (cocircular)
// Prints one JSON line: tool, n, dataset, wall_s and cpu_s (the triangulation call only, no I/O,
// no generation), triangles, and the process's resident memory before the call and at its peak.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "optimaltin/delaunay.hpp"

namespace {

using optimaltin::Point;
using namespace bench;

struct Args {
  std::string file, dist, dataset, dump;
  std::size_t n = 0;
  std::uint64_t seed = 1;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bench_delaunay: %s\nusage: bench_delaunay (--file F | --dist D --n N [--seed S]) "
               "[--dataset NAME] [--dump F]\n",
               why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (i + 1 >= argc) usage(("missing value after " + k).c_str());
    std::string v = argv[++i];
    if (k == "--file") a.file = v;
    else if (k == "--dist") a.dist = v;
    else if (k == "--n") a.n = static_cast<std::size_t>(std::stod(v));  // accepts 1e6
    else if (k == "--seed") a.seed = std::stoull(v);
    else if (k == "--dataset") a.dataset = v;
    else if (k == "--dump") a.dump = v;
    else usage(("unknown option " + k).c_str());
  }
  if (a.file.empty() == a.dist.empty()) usage("give exactly one of --file and --dist");
  if (!a.dist.empty() && a.n == 0) usage("--dist needs --n");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  Args a = parse(argc, argv);
  try {
    std::vector<Point> points = a.file.empty() ? generate(a.dist, a.n, a.seed) : read_points(a.file);
    if (!a.dump.empty()) {
      write_points(a.dump, points);
      return 0;
    }
    std::string dataset = !a.dataset.empty() ? a.dataset : !a.dist.empty() ? a.dist : a.file;
    double rss_before = rss_mib();
    optimaltin::Progress quiet;
    double c0 = cpu_seconds();
    auto t0 = std::chrono::steady_clock::now();
    optimaltin::Triangulation tri = optimaltin::delaunay(points.data(), points.size(), quiet);
    auto t1 = std::chrono::steady_clock::now();
    double c1 = cpu_seconds();
    std::printf(
        "{\"tool\": \"optimaltin\", \"n\": %zu, \"dataset\": \"%s\", \"wall_s\": %.6f, "
        "\"cpu_s\": %.6f, \"triangles\": %zu, \"rss_before_mib\": %.1f, \"peak_rss_mib\": %.1f}\n",
        points.size(), dataset.c_str(), std::chrono::duration<double>(t1 - t0).count(), c1 - c0,
        tri.size(), rss_before, peak_rss_mib());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_delaunay: %s\n", e.what());
    return 1;
  }
  return 0;
}
