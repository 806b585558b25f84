// Baseline for the Delaunay benchmark: CGAL's Delaunay_triangulation_2 over the Epick kernel, as
// a CGAL user would call it to get index arrays (tests/benchmarks/bench_delaunay.py runs it next
// to bench_delaunay on the same points file).
//
//   bench_cgal_delaunay --file points.bin [--dataset NAME] [--variant info|plain]
//   bench_cgal_delaunay --dist uniform|normal|clustered|grid --n N [--seed S]
//
// Same inputs as bench_delaunay (bench_inputs.hpp: points files and seeded generators).
// variant info (default): vertices carry their input index (Triangulation_vertex_base_with_info_2)
//   and the points are inserted as a range of (point, index) pairs — CGAL spatially sorts such a
//   range (Hilbert, median policy) before inserting; wall_s times that insertion. extract_s
//   times the second step a user needs: the finite faces written into an int32 (m, 3) array.
// variant plain: a range of Point_2 (also spatially sorted), nothing to extract (no indices).
// Compiled with CGAL_NDEBUG/NDEBUG (as a CGAL user's release build would be), whatever the
// project's CMAKE_CXX_FLAGS_RELEASE says.
#ifndef NDEBUG
#define NDEBUG
#endif
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include "bench_inputs.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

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
#include <utility>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using IndexedDelaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using PlainDelaunay = CGAL::Delaunay_triangulation_2<Kernel>;

using bench::Point;
using namespace bench;

struct Args {
  std::string file, dist, dataset, variant = "info";
  std::size_t n = 0;
  std::uint64_t seed = 1;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bench_cgal_delaunay: %s\nusage: bench_cgal_delaunay (--file F | --dist D --n N "
               "[--seed S]) [--dataset NAME] [--variant info|plain]\n",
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
    else if (k == "--n") a.n = static_cast<std::size_t>(std::stod(v));
    else if (k == "--seed") a.seed = std::stoull(v);
    else if (k == "--dataset") a.dataset = v;
    else if (k == "--variant") a.variant = v;
    else usage(("unknown option " + k).c_str());
  }
  if (a.file.empty() == a.dist.empty()) usage("give exactly one of --file and --dist");
  if (!a.dist.empty() && a.n == 0) usage("--dist needs --n");
  if (a.variant != "info" && a.variant != "plain") usage("--variant is info or plain");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  Args a = parse(argc, argv);
  try {
    std::vector<Point> points = a.file.empty() ? generate(a.dist, a.n, a.seed) : read_points(a.file);
    std::string dataset = !a.dataset.empty() ? a.dataset : !a.dist.empty() ? a.dist : a.file;
    const std::size_t n = points.size();
    double wall = 0, cpu = 0, extract_wall = 0, extract_cpu = 0, rss_before = 0;
    std::size_t triangles = 0, checksum = 0;
    if (a.variant == "info") {
      // The input a user has: their points with their row numbers.
      std::vector<std::pair<Kernel::Point_2, std::uint32_t>> input(n);
      for (std::size_t i = 0; i < n; ++i)
        input[i] = {Kernel::Point_2(points[i].x, points[i].y), static_cast<std::uint32_t>(i)};
      rss_before = rss_mib();
      IndexedDelaunay dt;
      double c0 = cpu_seconds();
      auto t0 = Clock::now();
      dt.insert(input.begin(), input.end());
      auto t1 = Clock::now();
      double c1 = cpu_seconds();
      std::vector<std::int32_t> index(3 * dt.number_of_faces());
      std::size_t k = 0;
      for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
        for (int i = 0; i < 3; ++i) index[k++] = static_cast<std::int32_t>(f->vertex(i)->info());
      auto t2 = Clock::now();
      double c2 = cpu_seconds();
      wall = seconds(t0, t1);
      cpu = c1 - c0;
      extract_wall = seconds(t1, t2);
      extract_cpu = c2 - c1;
      triangles = k / 3;
      for (std::size_t i = 0; i < k; i += 997) checksum += static_cast<std::size_t>(index[i]);
    } else {
      std::vector<Kernel::Point_2> input(n);
      for (std::size_t i = 0; i < n; ++i) input[i] = Kernel::Point_2(points[i].x, points[i].y);
      rss_before = rss_mib();
      PlainDelaunay dt;
      double c0 = cpu_seconds();
      auto t0 = Clock::now();
      dt.insert(input.begin(), input.end());
      auto t1 = Clock::now();
      double c1 = cpu_seconds();
      wall = seconds(t0, t1);
      cpu = c1 - c0;
      triangles = dt.number_of_faces();
    }
    std::printf(
        "{\"tool\": \"cgal\", \"variant\": \"%s\", \"n\": %zu, \"dataset\": \"%s\", "
        "\"wall_s\": %.6f, \"cpu_s\": %.6f, \"extract_s\": %.6f, \"extract_cpu_s\": %.6f, "
        "\"triangles\": %zu, \"rss_before_mib\": %.1f, \"peak_rss_mib\": %.1f, \"checksum\": %zu}\n",
        a.variant.c_str(), n, dataset.c_str(), wall, cpu, extract_wall, extract_cpu, triangles,
        rss_before, peak_rss_mib(), checksum);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_cgal_delaunay: %s\n", e.what());
    return 1;
  }
  return 0;
}
