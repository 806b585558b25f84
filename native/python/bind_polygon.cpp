// Binding of the polygon variant of the order-k optimizer (orderk.hpp): admissible triangles
// inside the polygon, its fixed edges and regions, the dynamic programs, and the faces left for
// the integer program.
#include <chrono>
#include <cmath>

#include "callbacks.hpp"
#include "objectives.hpp"
#include "optimaltin/delaunay.hpp"
#include "optimaltin/hilbert.hpp"
#include "optimaltin/edge_map.hpp"
#include "optimaltin/orderk.hpp"
#include "optimaltin/pair_objectives.hpp"
#include "optimaltin/vertex_degree.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Per integer-program face: its alive triangles, the fixed sides of those triangles (face on
// the left: every fixed side of a face has an alive triangle on its inner side) and the
// vertices whose local-minimum status it decides. Vertex ids as given.
py::list polygon_faces(const optimaltin::OrderKCandidates& c, const optimaltin::OrderKSubdivision& s,
                       const optimaltin::OrderKSolution& solution,
                       const std::vector<std::int32_t>& original,
                       const std::vector<std::int32_t>& cost) {
  const auto& faces = solution.hard_faces;
  std::vector<std::int32_t> face_of(s.regions.size(), -1);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::int32_t r : faces[f]) face_of[r] = static_cast<std::int32_t>(f);
  std::vector<std::vector<std::int32_t>> tri(faces.size()), sides(faces.size()), costs(faces.size());
  std::vector<std::uint8_t> side_taken(2 * c.num_edges(), 0);
  for (std::size_t t = 0; t < c.num_triangles(); ++t) {
    if (!s.triangle_alive[t]) continue;
    std::int32_t f = face_of[s.triangle_region[t]];
    if (f < 0) continue;
    if (!cost.empty()) costs[f].push_back(cost[t]);
    for (int i = 0; i < 3; ++i) {
      tri[f].push_back(original[c.triangles[3 * t + i]]);
      std::int32_t d = c.triangle_edges[3 * t + i];
      if (s.edge_fixed[d / 2] && !side_taken[d]) {
        side_taken[d] = 1;
        sides[f].push_back(original[c.triangles[3 * t + i]]);
        sides[f].push_back(original[c.triangles[3 * t + (i + 1) % 3]]);
      }
    }
  }
  py::list out;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    std::vector<std::int32_t> tokens;
    for (std::int32_t v : solution.hard_face_tokens[f]) tokens.push_back(original[v]);
    py::dict face;
    face["regions"] = to_numpy(std::vector<std::int32_t>(faces[f]),
                               {static_cast<py::ssize_t>(faces[f].size())});
    face["triangles"] = to_numpy(std::move(tri[f]), {static_cast<py::ssize_t>(tri[f].size() / 3), 3});
    face["fixed_sides"] = to_numpy(std::move(sides[f]), {static_cast<py::ssize_t>(sides[f].size() / 2), 2});
    face["delaunay"] = to_numpy(std::vector<std::int32_t>(), {0, 3});  // no fallback triangulation
    face["tokens"] = to_numpy(std::move(tokens), {static_cast<py::ssize_t>(tokens.size())});
    face["costs"] = to_numpy(std::move(costs[f]), {static_cast<py::ssize_t>(costs[f].size())});
    out.append(face);
  }
  return out;
}

// Every alive triangle and the sides of the fixed edges (directed, with an alive triangle on
// the left), as one face: the whole polygon for the integer program of objectives 5-7.
py::dict whole_domain(const optimaltin::OrderKCandidates& c, const optimaltin::OrderKSubdivision& s,
                      const std::vector<std::int32_t>& original) {
  std::vector<std::int32_t> tri, sides;
  std::vector<std::uint8_t> side_taken(2 * c.num_edges(), 0);
  for (std::size_t t = 0; t < c.num_triangles(); ++t) {
    if (!s.triangle_alive[t]) continue;
    for (int i = 0; i < 3; ++i) {
      tri.push_back(original[c.triangles[3 * t + i]]);
      std::int32_t d = c.triangle_edges[3 * t + i];
      if (s.edge_fixed[d / 2] && !side_taken[d]) {
        side_taken[d] = 1;
        sides.push_back(original[c.triangles[3 * t + i]]);
        sides.push_back(original[c.triangles[3 * t + (i + 1) % 3]]);
      }
    }
  }
  py::dict out;
  auto nt = static_cast<py::ssize_t>(tri.size() / 3), ns = static_cast<py::ssize_t>(sides.size() / 2);
  out["triangles"] = to_numpy(std::move(tri), {nt, 3});
  out["fixed_sides"] = to_numpy(std::move(sides), {ns, 2});
  return out;
}

// Do the boundary edges form one ring (no holes)? Following them from the first edge must
// come back after all of them.
bool single_ring(const std::int32_t* edges, py::ssize_t count, py::ssize_t n) {
  std::vector<std::int32_t> next(static_cast<std::size_t>(n), -1);
  for (py::ssize_t i = 0; i < count; ++i) next[edges[2 * i]] = edges[2 * i + 1];
  py::ssize_t steps = 0;
  std::int32_t v = edges[0];
  do {
    v = next[v];
    ++steps;
  } while (v >= 0 && v != edges[0] && steps <= count);
  return v == edges[0] && steps == count;
}

// The reverses of the boundary edges (exterior on their left), and a boundary edge as the root
// of the polygon dynamic programs.
std::vector<std::uint8_t> boundary_sides(const optimaltin::OrderKCandidates& c, std::size_t n,
                                         const std::vector<std::int32_t>& ring, std::int32_t* root) {
  optimaltin::EdgeMap ids(n);
  for (std::size_t e = 0; e < c.num_edges(); ++e)
    ids.insert(c.edges[2 * e], c.edges[2 * e + 1], static_cast<std::int32_t>(e));
  std::vector<std::uint8_t> outside(2 * c.num_edges(), 0);
  *root = -1;
  for (std::size_t i = 0; i < ring.size(); i += 2) {
    std::int32_t a = ring[i], b = ring[i + 1], d = 2 * ids.find(a, b) + (a < b ? 0 : 1);
    outside[d ^ 1] = 1;
    if (*root < 0) *root = d;
  }
  return outside;
}

}  // namespace

void bind_polygon(py::module_& m) {
  m.def(
      "polygon_orderk",
      [](PointArray xy, IndexArray boundary, IndexArray rank, int k, int objective,
         bool boundary_minima, py::object progress, py::object is_canceled,
         py::array_t<double, py::array::c_style | py::array::forcecast> z) {
        if (k < 0) throw py::value_error("k must be >= 0");
        // 5 most convex edges, 6 smallest largest area ratio of adjacent triangles (Theorem 4),
        // 7 smallest largest vertex degree (Theorem 2), by dynamic programming for a polygon
        // without points inside or holes; otherwise only the stages run and 'domain' holds the
        // alive triangles for the integer program.
        bool special = objective >= 5 && objective <= 7;
        ObjectiveChoice choice = objective_choice(special ? 1 : objective);
        const auto* input = as_points(xy, "xy");
        auto n = static_cast<std::size_t>(xy.shape(0));
        if (boundary.ndim() != 2 || boundary.shape(1) != 2 || boundary.shape(0) < 3)
          throw py::value_error("boundary must have shape (b, 2), b >= 3");
        if (rank.ndim() != 1 || static_cast<std::size_t>(rank.shape(0)) != n)
          throw py::value_error("rank must have one entry per point");
        for (py::ssize_t i = 0; i < 2 * boundary.shape(0); ++i)
          if (boundary.data()[i] < 0 || static_cast<std::size_t>(boundary.data()[i]) >= n)
            throw py::value_error("boundary vertex id out of range");
        bool simple = static_cast<py::ssize_t>(n) == boundary.shape(0) &&
                      single_ring(boundary.data(), boundary.shape(0), xy.shape(0));
        bool pairs = special && simple && objective != 7, degree = simple && objective == 7;
        if (pairs && (z.ndim() != 1 || z.shape(0) != xy.shape(0)))
          throw py::value_error("z must have one entry per point");
        auto monitor = make_progress(progress, is_canceled);
        py::dict stats;
        std::vector<std::int32_t> original, sorted_rank(n);
        std::vector<optimaltin::Point> points(n);
        optimaltin::OrderKCandidates c;
        optimaltin::OrderKSubdivision s;
        optimaltin::OrderKSolution solution;
        optimaltin::PairSolution pair_solution;
        TriangleCosts costs;
        double t_delaunay, t_candidates, t_subdivision, t_optimize;
        {
          py::gil_scoped_release release;
          // Renumbered along a Hilbert curve (locality); ids are mapped back on output.
          auto t0 = Clock::now();
          monitor.set_stage(0.0, 0.1);
          original = optimaltin::hilbert_order(input, n);
          std::vector<std::int32_t> renumber(n);
          for (std::size_t i = 0; i < n; ++i) {
            points[i] = input[original[i]];
            renumber[original[i]] = static_cast<std::int32_t>(i);
            sorted_rank[i] = rank.data()[original[i]];
          }
          std::vector<std::int32_t> ring(boundary.data(), boundary.data() + 2 * boundary.shape(0));
          std::vector<std::uint8_t> on_boundary(n, 0);
          for (auto& v : ring) v = renumber[v], on_boundary[v] = 1;
          auto dt = optimaltin::delaunay(points.data(), n, monitor);
          t_delaunay = seconds_since(t0);
          t0 = Clock::now();
          monitor.set_stage(0.1, 0.6);
          c = optimaltin::polygon_order_k_candidates(points.data(), n, dt, ring, k, monitor);
          t_candidates = seconds_since(t0);
          t0 = Clock::now();
          monitor.set_stage(0.6, 0.75);
          s = optimaltin::polygon_subdivision(points.data(), n, c, ring, monitor);
          t_subdivision = seconds_since(t0);
          t0 = Clock::now();
          monitor.set_stage(0.75, 1.0);
          if (choice.native == optimaltin::OrderKObjective::bottleneck)
            costs = triangle_costs(points.data(), c, choice.measure);
          if ((pairs || degree) && !s.infeasible) {
            std::int32_t root = -1;
            auto outside = boundary_sides(c, n, ring, &root);
            if (degree) {
              auto best = optimaltin::optimize_max_degree(c, s, outside, root, monitor);
              solution.triangles = best.triangles;
              solution.dp_value = best.value;
              solution.infeasible = best.infeasible;
            } else {
              std::vector<double> sorted_z(n);
              for (std::size_t i = 0; i < n; ++i) sorted_z[i] = z.data()[original[i]];
              pair_solution = optimaltin::optimize_pairs(
                  points.data(), sorted_z.data(), c, s, outside, root,
                  objective == 5 ? optimaltin::PairObjective::convex_edges
                                 : optimaltin::PairObjective::area_ratio, monitor);
              solution.triangles = pair_solution.triangles;
              solution.dp_value = static_cast<double>(pair_solution.value);
              solution.infeasible = pair_solution.infeasible;
            }
          } else if (!s.infeasible && !special)
            solution = optimaltin::order_k_optimize(
                points.data(), sorted_rank.data(), n, on_boundary.data(), c, s, choice.native,
                boundary_minima, monitor, costs.rank.empty() ? nullptr : costs.rank.data());
          t_optimize = seconds_since(t0);
        }
        py::dict out;
        std::vector<std::int32_t> tri, orders, sizes, components;
        for (std::int32_t t : solution.triangles) {
          for (int i = 0; i < 3; ++i) tri.push_back(original[c.triangles[3 * t + i]]);
          orders.push_back(c.orders[t]);
        }
        for (const auto& r : s.regions) sizes.push_back(r.dt_triangles), components.push_back(r.components());
        auto nt = static_cast<py::ssize_t>(orders.size());
        auto nr = static_cast<py::ssize_t>(sizes.size());
        out["infeasible"] = s.infeasible || solution.infeasible;
        out["triangles"] = to_numpy(std::move(tri), {nt, 3});
        out["orders"] = to_numpy(std::move(orders), {nt});
        out["region_triangles"] = to_numpy(std::move(sizes), {nr});
        out["region_components"] = to_numpy(std::move(components), {nr});
        out["dp_value"] = solution.dp_value;
        out["pair_ratio"] = pair_solution.ratio;
        out["hard_faces"] = s.infeasible ? py::list() : polygon_faces(c, s, solution, original, costs.rank);
        if (special && !simple && !s.infeasible) out["domain"] = whole_domain(c, s, original);
        out["rank_measure"] = to_numpy(std::move(costs.rank_measure),
                                       {static_cast<py::ssize_t>(costs.rank_measure.size())});
        std::int64_t alive = 0, fixed = 0, alive_triangles = 0;
        for (std::size_t e = 0; e < s.edge_alive.size(); ++e) alive += s.edge_alive[e], fixed += s.edge_fixed[e];
        for (auto a : s.triangle_alive) alive_triangles += a;
        stats["candidate_edges"] = c.num_edges();
        stats["candidate_triangles"] = c.num_triangles();
        stats["useful_edges"] = alive;
        stats["useful_triangles"] = alive_triangles;
        stats["fixed_edges"] = fixed;
        stats["coupled_vertices"] = solution.coupled_vertices;
        stats["enumerated_clusters"] = solution.enumerated_clusters;
        stats["seconds_delaunay"] = t_delaunay;
        stats["seconds_candidates"] = t_candidates;
        stats["seconds_subdivision"] = t_subdivision;
        stats["seconds_optimize"] = t_optimize;
        out["stats"] = stats;
        return out;
      },
      py::arg("xy"), py::arg("boundary"), py::arg("rank"), py::arg("k"), py::arg("objective"),
      py::arg("boundary_minima") = false, py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(),
      py::arg("z") = py::array_t<double>(std::vector<py::ssize_t>{0}),
      "Optimal order-k triangulation of a polygon: xy holds its vertices and the points inside, "
      "boundary its edges (directed, polygon on the left: outer ring counter-clockwise, holes "
      "clockwise). objective: 0 fewest local minima, 1 least length, 2-4 bottleneck (largest "
      "smallest angle, smallest largest area, shortest longest edge; dp_value and the faces' "
      "'costs' are exact ranks, 'rank_measure' their values). Faces the integer program must "
      "solve are in 'hard_faces'; 'infeasible' is true when no order-k triangulation exists. "
      "5 (most convex edges: dp_value = non-convex interior edges) and 6 (smallest largest "
      "area ratio of adjacent triangles: 'pair_ratio') need z and a polygon without points "
      "inside or holes (Theorem 4).");
}
