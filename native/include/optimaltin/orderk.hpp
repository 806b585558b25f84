// Optimal order-k Delaunay triangulations of a point set (Silveira & van Kreveld, sections 2-6).
//
// Three stages, each exact (every combinatorial decision by orient/incircle):
//  1. order_k_candidates: the empty triangles with at most k points strictly inside their
//     circumcircle that a triangulation can use (reached from the convex hull through edges with
//     a triangle on each side); the O(k^2 n) order-k triangles of Lemma 3, found edge by edge by
//     the pencil sweep of Lemma 2.
//  2. order_k_subdivision: prune edges that cannot be in a triangulation, the fixed edges (Delaunay
//     edges crossed by no surviving edge) and the polygons ("regions") they bound, with their
//     components inside.
//  3. order_k_optimize: the memoized dynamic program of Theorem 1 (total edge length) or Theorem 3
//     (local minima, with flags for the shared vertices) on every simply connected region, the
//     coupling of local minima across regions, and the list of faces left for the exact integer
//     program (regions with components inside, or couplings too large to enumerate).
// The design and the proofs are in docs/algorithms/orderktin.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// Directed edge ids: 2e is edges[2e] -> edges[2e+1] (the smaller vertex first), 2e+1 the reverse.
inline std::int32_t reverse_edge(std::int32_t d) { return d ^ 1; }

struct OrderKCandidates {
  int k = 0;
  std::vector<std::int32_t> edges;           // 2 per edge, smaller vertex first
  std::vector<std::int32_t> edge_halfedge;   // per edge: a Delaunay half-edge of it, or -1
  std::vector<std::int32_t> triangles;       // 3 per triangle, counter-clockwise
  std::vector<std::int32_t> triangle_edges;  // 3 per triangle: directed id of v_i -> v_{i+1}
  std::vector<std::int32_t> orders;          // per triangle: points strictly inside the circle
  std::vector<std::int32_t> halfedge_edge;   // per Delaunay half-edge: its candidate edge
  std::size_t num_edges() const { return edges.size() / 2; }
  std::size_t num_triangles() const { return orders.size(); }
};

// threads: parallel sweeps (0 = all cores); the result is the same for any number.
OrderKCandidates order_k_candidates(const Point* points, std::size_t n, const Triangulation& dt,
                                    int k, Progress& progress, int threads = 0);

// Polygon variant: the admissible triangles inside a polygon (its vertices and the points inside
// are the n points; `dt` their Delaunay triangulation). boundary: 2 vertex ids per boundary edge,
// directed with the polygon on its left (outer ring counter-clockwise, holes clockwise). The
// order of a triangle counts every one of the n points, also those the boundary hides; the
// boundary edges themselves have no order condition. edge_halfedge / halfedge_edge stay -1.
OrderKCandidates polygon_order_k_candidates(const Point* points, std::size_t n,
                                            const Triangulation& dt,
                                            const std::vector<std::int32_t>& boundary, int k,
                                            Progress& progress, int threads = 0);

struct OrderKSubdivision {
  std::vector<std::uint8_t> edge_alive, triangle_alive;
  std::vector<std::uint8_t> edge_fixed;         // alive Delaunay edges crossed by no alive edge
  std::vector<std::int32_t> edge_region;        // region of an alive non-fixed edge, else -1
  std::vector<std::int32_t> triangle_region;    // region of an alive triangle, else -1
  std::vector<std::int32_t> dt_triangle_region; // region of each Delaunay triangle
  // Alive triangles on the left of each directed edge (CSR); an entry is 3t + i where the
  // directed edge is the triangle's side v_i -> v_{i+1}.
  std::vector<std::int32_t> left_offsets, left_entries;
  struct Region {
    std::int32_t dt_triangles = 0;   // size in Delaunay triangles (the paper's Table 2)
    std::int32_t walks = 0;          // closed boundary walks (outer boundary + holes)
    std::int32_t isolated = 0;       // vertices inside touching no fixed edge
    bool repeated_vertex = false;    // a boundary walk passes a vertex twice
    std::int32_t root_edge = -1;     // a directed candidate edge of the outer walk, region on its left
    std::int32_t components() const { return walks - 1 + isolated; }  // the paper's Table 1
    bool simply_connected() const { return walks == 1 && isolated == 0; }
  };
  std::vector<Region> regions;
  // Polygon variant: no order-k triangulation exists (a boundary edge has no admissible triangle
  // inside, or a hole or point is joined to no outer boundary).
  bool infeasible = false;
};

OrderKSubdivision order_k_subdivision(const Point* points, std::size_t n, const Triangulation& dt,
                                      const OrderKCandidates& candidates, Progress& progress);

// Polygon variant of the subdivision: the fixed edges are the surviving edges crossed by no
// surviving edge (the boundary edges among them) and the regions are the faces they bound
// inside the polygon. boundary as for polygon_order_k_candidates. dt_triangle_region stays
// empty; Region::dt_triangles counts the triangles of any triangulation of the region.
OrderKSubdivision polygon_subdivision(const Point* points, std::size_t n,
                                      const OrderKCandidates& candidates,
                                      const std::vector<std::int32_t>& boundary,
                                      Progress& progress);

// bottleneck: minimise the largest of per-triangle costs (exact ranks of a measure, see
// triangle_ranks.hpp), given to order_k_optimize.
enum class OrderKObjective { minima = 0, length = 1, bottleneck = 2 };

struct OrderKSolution {
  std::vector<std::int32_t> triangles;  // candidate triangle ids chosen by the dynamic programs
  // Faces for the exact integer program: each a list of region ids (a region with components
  // inside, or a cluster of regions coupled through shared vertices).
  std::vector<std::vector<std::int32_t>> hard_faces;
  // Vertices whose local-minimum status each hard face decides (minima objective).
  std::vector<std::vector<std::int32_t>> hard_face_tokens;
  // Objective over the dynamic-program regions (+ fixed parts); for bottleneck the largest cost
  // (-1 when no region was solved by dynamic programming).
  double dp_value = 0.0;
  std::int64_t coupled_vertices = 0;  // vertices shared by several regions that can lower them
  std::int64_t enumerated_clusters = 0;
  bool infeasible = false;  // a region has no order-k triangulation (polygon variant only)
};

// threads: the regions' dynamic programs run in parallel (0 = all cores); the result is the
// same for any number.
// rank[v]: position of v in the (z, index) order. The minima objective counts vertex v when every
// neighbour has a larger rank; vertices with boundary[v] != 0 (the convex hull of a point set,
// the rings of a polygon) only with hull_minima.
OrderKSolution order_k_optimize(const Point* points, const std::int32_t* rank, std::size_t n,
                                const std::uint8_t* boundary, const OrderKCandidates& candidates,
                                const OrderKSubdivision& subdivision, OrderKObjective objective,
                                bool hull_minima, Progress& progress,
                                const std::int32_t* triangle_cost = nullptr, int threads = 0);

// Vertices on the convex hull of a Delaunay triangulation (ends of its hull half-edges).
std::vector<std::uint8_t> hull_vertices(const Triangulation& dt, std::size_t n);

}  // namespace optimaltin
