#include "optimaltin/mwt.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/input_checks.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_faces.hpp"
#include "optimaltin/mwt_halfedges.hpp"
#include "optimaltin/mwt_lmt.hpp"

namespace optimaltin {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

MwtResult minimum_weight_triangulation(const Point* input, std::size_t n,
                                       const MwtOptions& options, Progress& progress) {
  MwtResult result;
  MwtStats& stats = result.stats;
  require_distinct_spanning(input, n, "mwt");  // what every stage relies on
  auto t0 = Clock::now();
  progress.set_stage(0.0, 0.05);
  std::vector<std::int32_t> original = hilbert_order(input, n, &progress);
  std::vector<Point> sorted(n);
  for (std::size_t i = 0; i < n; ++i) sorted[i] = input[original[i]];
  const Point* points = sorted.data();
  stats.t_sort = seconds_since(t0);

  t0 = Clock::now();
  progress.set_stage(0.05, 0.35);
  DiamondStats diamond;
  unsigned threads = options.threads > 0 ? static_cast<unsigned>(options.threads)
                                         : std::max(1u, std::thread::hardware_concurrency());
  std::vector<MwtEdge> edges = diamond_edges(points, n, &progress, &diamond, threads);
  stats.diamond_edges = edges.size();
  stats.diamond_neighbours_mean = diamond.visited_mean;
  stats.diamond_neighbours_max = static_cast<double>(diamond.visited_max);
  stats.diamond_full_dead = diamond.full_cover;
  stats.t_diamond = seconds_since(t0);

  t0 = Clock::now();
  progress.set_stage(0.35, 0.5);
  MwtGraph graph = build_halfedges(points, n, edges, &progress, threads);
  std::vector<MwtEdge>().swap(edges);
  stats.t_halfedges = seconds_since(t0);

  progress.set_stage(0.5, 0.85);
  LmtStats lmt = lmt_skeleton(graph, points, options.lmt_plus, &progress, threads);
  stats.lmt_possible = lmt.possible_lmt;
  stats.lmt_certain = lmt.certain_lmt;
  stats.possible_edges = lmt.possible_plus;
  stats.certain_edges = lmt.certain_plus;
  stats.t_lmt = lmt.seconds_init + lmt.seconds_loop;
  stats.t_lmt_plus = lmt.seconds_plus;
  stats.lmt_plus_ran = lmt.ran_plus;
  stats.t_certain = lmt.seconds_certain;

  t0 = Clock::now();
  progress.set_stage(0.85, 1.0);
  MwtFaceResult faces =
      triangulate_faces(graph, points, &progress, options.max_face_runs, threads);
  stats.faces = faces.faces;
  stats.simple_faces = faces.simple_faces;
  stats.nonsimple_faces = faces.nonsimple_faces;
  stats.max_face_corners = faces.largest_face;
  stats.simple_polygons = faces.simple_polygons;
  stats.dp_runs = faces.dp_runs;
  stats.exact_decisions = faces.exact_decisions;
  stats.t_faces = seconds_since(t0);

  result.triangles.reserve(faces.triangles.size() / 3);
  for (std::size_t i = 0; i < faces.triangles.size(); i += 3)
    result.triangles.push_back({original[faces.triangles[i]], original[faces.triangles[i + 1]],
                                original[faces.triangles[i + 2]]});
  for (const MwtUnsolvedFace& face : faces.unsolved) {
    MwtOpenFace open;
    for (std::uint32_t h : face.boundary)
      open.sides.push_back({original[graph.source(h)], original[graph.target[h]]});
    for (std::size_t i = 0; i < face.triangles.size(); i += 3)
      open.triangles.push_back({original[face.triangles[i]], original[face.triangles[i + 1]],
                                original[face.triangles[i + 2]]});
    result.open_faces.push_back(std::move(open));
  }
  return result;
}

}  // namespace optimaltin
