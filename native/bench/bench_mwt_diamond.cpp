// Benchmark driver for the MWT diamond test (not a test): for each n, random points (uniform as
// in the paper's Table 1, or another distribution) renumbered along a Hilbert curve, or the points
// of TSPLIB files, diamond_edges with its statistics: edges, edges per point (Theorem 1:
// < 3 pi / tan(pi / 4.6) = 11.5847), neighbours visited per point (mean, sd, min, max), searches
// whose dead sectors covered 2 pi, verifications, wall and CPU seconds and microseconds per point
// (the Hilbert sort excluded), and a hash of the edge list (to compare implementations). One JSON
// line per input.
//
//   bench_mwt_diamond N [N ...] [--seeds K] [--threads T]
//                     [--dist uniform|normal|clustered|clusters30|grid] [--tsp FILE ...]
//
// clusters30: 30 gaussian clusters of sigma 0.01 with uniform centres in the unit square. TSPLIB
// files: the NODE_COORD_SECTION lines "i x y", exact duplicates removed.
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bench_inputs.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"

using optimaltin::Point;

namespace {

std::vector<Point> read_tsp(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  bool coords = false;
  std::vector<Point> p;
  std::set<std::pair<double, double>> seen;
  while (std::getline(in, line)) {
    if (!coords) {
      if (line.find("NODE_COORD_SECTION") != std::string::npos) coords = true;
      continue;
    }
    if (line.find("EOF") != std::string::npos) break;
    std::istringstream ls(line);
    double i, x, y;
    if (!(ls >> i >> x >> y)) continue;
    if (seen.insert({x, y}).second) p.push_back({x, y});
  }
  return p;
}

std::vector<Point> clusters30(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> centre(30);
  for (auto& c : centre) c = {u(rng), u(rng)};
  std::uniform_int_distribution<std::size_t> pick(0, centre.size() - 1);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<Point> p;
  std::set<std::pair<double, double>> seen;
  while (p.size() < n) {
    const Point& c = centre[pick(rng)];
    Point q{c.x + g(rng), c.y + g(rng)};
    if (seen.insert({q.x, q.y}).second) p.push_back(q);
  }
  return p;
}

void run(const std::string& what, const std::vector<Point>& input, int seed, unsigned threads) {
  std::vector<std::int32_t> order = optimaltin::hilbert_order(input.data(), input.size());
  std::vector<Point> p(input.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = input[order[i]];
  optimaltin::DiamondStats st;
  double c0 = bench::cpu_seconds();
  auto t0 = bench::Clock::now();
  std::vector<optimaltin::MwtEdge> e =
      optimaltin::diamond_edges(p.data(), p.size(), nullptr, &st, threads);
  auto t1 = bench::Clock::now();
  double c1 = bench::cpu_seconds();
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over (s, t)
  for (const auto& x : e)
    for (std::int32_t v : {x.s, x.t}) h = (h ^ static_cast<std::uint32_t>(v)) * 1099511628211ull;
  const double wall = bench::seconds(t0, t1), cpu = c1 - c0;
  const double dn = p.empty() ? 1.0 : double(p.size());
  std::printf(
      "{\"tool\": \"bench_mwt_diamond\", \"input\": \"%s\", \"n\": %zu, \"seed\": %d, "
      "\"threads\": %u, \"edges\": %zu, \"edges_per_point\": %.4f, \"visited_mean\": %.2f, "
      "\"visited_sd\": %.2f, \"visited_min\": %zu, \"visited_max\": %zu, \"full_cover\": %zu, "
      "\"verified\": %zu, \"verified_tree\": %zu, \"verified_queue\": %zu, \"seconds\": %.3f, "
      "\"cpu_seconds\": %.3f, \"us_per_point\": %.3f, "
      "\"cpu_us_per_point\": %.3f, \"hash\": \"%016llx\"}\n",
      what.c_str(), p.size(), seed, threads, e.size(), double(e.size()) / dn, st.visited_mean,
      st.visited_sd, st.visited_min, st.visited_max, st.full_cover, st.verified, st.verified_tree,
      st.verified_queue, wall, cpu,
      1e6 * wall / dn, 1e6 * cpu / dn, static_cast<unsigned long long>(h));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes;
  std::vector<std::string> tsp;
  int seeds = 1;
  unsigned threads = 1;
  std::string dist = "uniform";
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) seeds = std::stoi(argv[++i]);
    else if (arg == "--threads" && i + 1 < argc) threads = static_cast<unsigned>(std::stoi(argv[++i]));
    else if (arg == "--dist" && i + 1 < argc) dist = argv[++i];
    else if (arg == "--tsp" && i + 1 < argc) tsp.push_back(argv[++i]);
    else if (!arg.empty() && arg[0] != '-') sizes.push_back(static_cast<std::size_t>(std::stod(arg)));
    else {
      std::fprintf(stderr, "bench_mwt_diamond: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  for (const std::string& f : tsp) run(f.substr(f.find_last_of('/') + 1), read_tsp(f), 0, threads);
  if (sizes.empty() && tsp.empty()) sizes = {10, 100, 1000, 10000, 100000, 1000000};
  for (std::size_t n : sizes)
    for (int seed = 1; seed <= seeds; ++seed) {
      std::vector<Point> input = dist == "clusters30"
                                     ? clusters30(n, static_cast<std::uint64_t>(seed))
                                     : bench::generate(dist, n, static_cast<std::uint64_t>(seed));
      run(dist, input, seed, threads);
    }
  return 0;
}
