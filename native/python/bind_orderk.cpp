// Binding of the order-k optimizer (orderk.hpp): the three native stages in one call, returning the
// triangles chosen by the dynamic programs and the faces left for the integer program.
#include <chrono>
#include <cmath>

#include "callbacks.hpp"
#include "objectives.hpp"
#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/orderk.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The stages run on the points renumbered along a Hilbert curve (neighbours in the plane are
// neighbours in memory, which roughly halves the time on unsorted input); every vertex id
// returned is mapped back to the caller's numbering.
struct Run {
  std::vector<std::int32_t> original;  // original id of each renumbered vertex
  std::vector<optimaltin::Point> points;
  optimaltin::Triangulation dt;
  optimaltin::OrderKCandidates candidates;
  optimaltin::OrderKSubdivision subdivision;
  optimaltin::OrderKSolution solution;
  TriangleCosts costs;  // bottleneck objectives
  double t_delaunay = 0, t_candidates = 0, t_subdivision = 0, t_optimize = 0;
};

const optimaltin::Point* checked_points(const PointArray& xy) {
  const auto* points = as_points(xy, "xy");
  for (py::ssize_t i = 0; i < xy.shape(0); ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
      throw py::value_error("xy row " + std::to_string(i) + " is not finite");
  return points;
}

std::vector<std::int32_t> to_original(const Run& run, std::vector<std::int32_t> ids) {
  for (auto& v : ids) v = run.original[v];
  return ids;
}

void structure(Run& run, const optimaltin::Point* input, std::size_t n, int k,
               optimaltin::Progress& monitor) {
  auto t0 = Clock::now();
  monitor.set_stage(0.0, 0.1);
  run.original = optimaltin::hilbert_order(input, n);
  run.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) run.points[i] = input[run.original[i]];
  const optimaltin::Point* points = run.points.data();
  run.dt = optimaltin::delaunay(points, n, monitor);
  run.t_delaunay = seconds_since(t0);
  t0 = Clock::now();
  monitor.set_stage(0.1, 0.6);
  run.candidates = optimaltin::order_k_candidates(points, n, run.dt, k, monitor);
  run.t_candidates = seconds_since(t0);
  t0 = Clock::now();
  monitor.set_stage(0.6, 0.75);
  run.subdivision = optimaltin::order_k_subdivision(points, n, run.dt, run.candidates, monitor);
  run.t_subdivision = seconds_since(t0);
}

// with_candidates: also every candidate triangle, its order and whether it survived (for tests).
py::dict structure_dict(const Run& run, bool with_candidates) {
  const auto& s = run.subdivision;
  std::vector<std::int32_t> sizes, components;
  for (const auto& r : s.regions) sizes.push_back(r.dt_triangles), components.push_back(r.components());
  auto len = static_cast<py::ssize_t>(s.regions.size());
  std::int64_t alive = 0, fixed = 0, triangles = 0;
  for (std::size_t e = 0; e < s.edge_alive.size(); ++e) alive += s.edge_alive[e], fixed += s.edge_fixed[e];
  for (auto a : s.triangle_alive) triangles += a;
  py::dict out;
  out["region_triangles"] = to_numpy(std::move(sizes), {len});
  if (with_candidates) {
    const auto& c = run.candidates;
    auto nc = static_cast<py::ssize_t>(c.num_triangles());
    out["candidate_triangles"] = to_numpy(to_original(run, c.triangles), {nc, 3});
    out["candidate_orders"] = to_numpy(std::vector<std::int32_t>(c.orders), {nc});
    out["candidate_alive"] = to_numpy(std::vector<std::uint8_t>(s.triangle_alive), {nc});
    // Sides of the fixed edges (directed, their triangle on the left): hull edges once, the
    // others both ways.
    std::vector<std::int32_t> sides;
    for (std::size_t h = 0; h < run.dt.triangles.size(); ++h)
      if (s.edge_fixed[c.halfedge_edge[h]]) {
        sides.push_back(run.dt.triangles[h]);
        sides.push_back(run.dt.triangles[optimaltin::next_halfedge(static_cast<std::int32_t>(h))]);
      }
    auto ns = static_cast<py::ssize_t>(sides.size() / 2);
    out["fixed_sides"] = to_numpy(to_original(run, std::move(sides)), {ns, 2});
  }
  out["region_components"] = to_numpy(std::move(components), {len});
  py::dict stats;
  stats["candidate_edges"] = run.candidates.num_edges();
  stats["candidate_triangles"] = run.candidates.num_triangles();
  stats["useful_edges"] = alive;
  stats["useful_triangles"] = triangles;
  stats["fixed_edges"] = fixed;
  stats["seconds_delaunay"] = run.t_delaunay;
  stats["seconds_candidates"] = run.t_candidates;
  stats["seconds_subdivision"] = run.t_subdivision;
  out["stats"] = stats;
  return out;
}

// Per integer-program face: its candidate triangles, fixed sides (face on the left), counted
// vertices and Delaunay triangles (a valid fallback), gathered in one pass over the arrays.
py::list face_dicts(const Run& run) {
  const auto& c = run.candidates;
  const auto& s = run.subdivision;
  const auto& faces = run.solution.hard_faces;
  std::vector<std::int32_t> face_of(s.regions.size(), -1);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::int32_t r : faces[f]) face_of[r] = static_cast<std::int32_t>(f);
  std::vector<std::vector<std::int32_t>> tri(faces.size()), sides(faces.size()),
      delaunay(faces.size()), costs(faces.size());
  for (std::size_t t = 0; t < c.num_triangles(); ++t)
    if (s.triangle_alive[t] && face_of[s.triangle_region[t]] >= 0) {
      std::int32_t f = face_of[s.triangle_region[t]];
      tri[f].insert(tri[f].end(), &c.triangles[3 * t], &c.triangles[3 * t + 3]);
      if (!run.costs.rank.empty()) costs[f].push_back(run.costs.rank[t]);
    }
  for (std::size_t h = 0; h < run.dt.triangles.size(); ++h) {
    std::int32_t f = face_of[s.dt_triangle_region[h / 3]];
    if (f < 0) continue;
    if (h % 3 == 0)
      delaunay[f].insert(delaunay[f].end(), &run.dt.triangles[h], &run.dt.triangles[h + 3]);
    if (s.edge_fixed[c.halfedge_edge[h]]) {
      sides[f].push_back(run.dt.triangles[h]);
      sides[f].push_back(run.dt.triangles[optimaltin::next_halfedge(static_cast<std::int32_t>(h))]);
    }
  }
  py::list out;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& tokens = run.solution.hard_face_tokens[f];
    auto nt = static_cast<py::ssize_t>(tri[f].size() / 3);
    auto ns = static_cast<py::ssize_t>(sides[f].size() / 2);
    auto nd = static_cast<py::ssize_t>(delaunay[f].size() / 3);
    py::dict face;
    face["regions"] = to_numpy(std::vector<std::int32_t>(faces[f]),
                               {static_cast<py::ssize_t>(faces[f].size())});
    face["triangles"] = to_numpy(to_original(run, std::move(tri[f])), {nt, 3});
    face["fixed_sides"] = to_numpy(to_original(run, std::move(sides[f])), {ns, 2});
    face["delaunay"] = to_numpy(to_original(run, std::move(delaunay[f])), {nd, 3});
    face["tokens"] = to_numpy(to_original(run, tokens), {static_cast<py::ssize_t>(tokens.size())});
    face["costs"] = to_numpy(std::move(costs[f]), {static_cast<py::ssize_t>(costs[f].size())});
    out.append(face);
  }
  return out;
}

}  // namespace

void bind_orderk(py::module_& m) {
  m.def(
      "orderk_structure",
      [](PointArray xy, int k, py::object progress, py::object is_canceled) {
        if (k < 0) throw py::value_error("k must be >= 0");
        const auto* points = checked_points(xy);
        auto n = static_cast<std::size_t>(xy.shape(0));
        auto monitor = make_progress(progress, is_canceled);
        Run run;
        {
          py::gil_scoped_release release;
          structure(run, points, n, k, monitor);
        }
        return structure_dict(run, true);
      },
      py::arg("xy"), py::arg("k"), py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(),
      "Fixed edges and regions of the order-k triangulations: region sizes in Delaunay triangles, "
      "the candidate triangles (their order, whether they survived the pruning), the sides of "
      "the fixed edges (directed, triangle side on the left), components inside each region, "
      "and counts.");

  m.def(
      "orderk",
      [](PointArray xy, IndexArray rank, int k, int objective, bool hull_minima,
         py::object progress, py::object is_canceled) {
        if (k < 0) throw py::value_error("k must be >= 0");
        ObjectiveChoice choice = objective_choice(objective);
        const auto* points = checked_points(xy);
        auto n = static_cast<std::size_t>(xy.shape(0));
        if (rank.ndim() != 1 || static_cast<std::size_t>(rank.shape(0)) != n)
          throw py::value_error("rank must have one entry per point");
        auto monitor = make_progress(progress, is_canceled);
        Run run;
        {
          py::gil_scoped_release release;
          structure(run, points, n, k, monitor);
          auto t0 = Clock::now();
          monitor.set_stage(0.75, 1.0);
          std::vector<std::int32_t> sorted_rank(n);
          for (std::size_t i = 0; i < n; ++i) sorted_rank[i] = rank.data()[run.original[i]];
          auto hull = optimaltin::hull_vertices(run.dt, n);
          if (choice.native == optimaltin::OrderKObjective::bottleneck)
            run.costs = triangle_costs(run.points.data(), run.candidates, choice.measure);
          run.solution = optimaltin::order_k_optimize(
              run.points.data(), sorted_rank.data(), n, hull.data(), run.candidates, run.subdivision,
              choice.native, hull_minima, monitor,
              run.costs.rank.empty() ? nullptr : run.costs.rank.data());
          run.t_optimize = seconds_since(t0);
        }
        py::dict out = structure_dict(run, false);
        const auto& c = run.candidates;
        std::vector<std::int32_t> tri, orders;
        for (std::int32_t t : run.solution.triangles) {
          tri.insert(tri.end(), &c.triangles[3 * t], &c.triangles[3 * t + 3]);
          orders.push_back(c.orders[t]);
        }
        auto nt = static_cast<py::ssize_t>(orders.size());
        out["triangles"] = to_numpy(to_original(run, std::move(tri)), {nt, 3});
        out["orders"] = to_numpy(std::move(orders), {nt});
        auto m3 = static_cast<py::ssize_t>(run.dt.size());
        out["dt_triangles"] = to_numpy(to_original(run, run.dt.triangles), {m3, 3});
        out["dt_halfedges"] = to_numpy(std::vector<std::int32_t>(run.dt.halfedges), {3 * m3});
        out["dp_value"] = run.solution.dp_value;
        out["rank_measure"] = to_numpy(std::vector<double>(run.costs.rank_measure),
                                       {static_cast<py::ssize_t>(run.costs.rank_measure.size())});
        out["hard_faces"] = face_dicts(run);
        py::dict stats = out["stats"];
        stats["coupled_vertices"] = run.solution.coupled_vertices;
        stats["enumerated_clusters"] = run.solution.enumerated_clusters;
        stats["seconds_optimize"] = run.t_optimize;
        return out;
      },
      py::arg("xy"), py::arg("rank"), py::arg("k"), py::arg("objective"),
      py::arg("hull_minima") = false, py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(),
      "Optimal order-k triangulation by the dynamic programs; faces the integer program must "
      "solve are returned in 'hard_faces'. objective: 0 fewest local minima, 1 least length, "
      "2-4 bottleneck (largest smallest angle, smallest largest area, shortest longest edge; "
      "dp_value and the faces' 'costs' are exact ranks, 'rank_measure' their values).");
}
