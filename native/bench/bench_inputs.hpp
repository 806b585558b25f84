// Inputs and measurements shared by the benchmark drivers (ours and the CGAL baseline), so that
// both triangulate exactly the same points: points files (uint64 n, then n pairs of float64 x, y),
// seeded generators, CPU time and this process's memory.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace bench {

using optimaltin::Point;

inline std::vector<Point> read_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  std::vector<Point> p(n);
  in.read(reinterpret_cast<char*>(p.data()), static_cast<std::streamsize>(n * sizeof(Point)));
  if (!in) throw std::runtime_error("short file " + path);
  return p;
}

inline void write_points(const std::string& path, const std::vector<Point>& p) {
  std::ofstream out(path, std::ios::binary);
  std::uint64_t n = p.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(p.data()), static_cast<std::streamsize>(n * sizeof(Point)));
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::vector<Point> generate(const std::string& dist, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Point> p(n);
  if (dist == "uniform") {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (auto& q : p) q = {u(rng), u(rng)};
  } else if (dist == "normal") {
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& q : p) q = {g(rng), g(rng)};
  } else if (dist == "clustered") {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Point> centre(100);
    for (auto& c : centre) c = {u(rng), u(rng)};
    std::uniform_int_distribution<std::size_t> pick(0, centre.size() - 1);
    std::normal_distribution<double> g(0.0, 0.005);
    for (auto& q : p) {
      const Point& c = centre[pick(rng)];
      q = {c.x + g(rng), c.y + g(rng)};
    }
  } else if (dist == "grid") {
    auto side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (std::size_t i = 0; i < n; ++i)
      p[i] = {static_cast<double>(i % side), static_cast<double>(i / side)};
  } else {
    throw std::invalid_argument("unknown distribution " + dist);
  }
  return p;
}

inline double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// A "VmRSS:" / "VmHWM:" line of /proc/self/status, in MiB. VmHWM is the peak of this program
// image alone; getrusage's ru_maxrss would also count the RSS of the parent that forked it
// (the kernel keeps the pre-exec high-water mark), which is large when the parent is Python.
inline double status_mib(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::strlen(key))) / 1024.0;
  return -1.0;
}
inline double rss_mib() { return status_mib("VmRSS:"); }
inline double peak_rss_mib() { return status_mib("VmHWM:"); }

using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace bench
