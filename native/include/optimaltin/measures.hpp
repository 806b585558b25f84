// Exact combinatorial measures of a triangulation: triangle orders and convex hull membership.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// Vertices of the convex hull boundary in counter-clockwise order, with the points that lie on
// its sides (collinear boundary points) included: consecutive entries are the hull edges.
// Andrew's monotone chain keeping collinear points, after an Akl-Toussaint filter with eight
// extreme points; O(n log n).
std::vector<std::int32_t> hull_boundary(const Point* points, std::size_t n);

// Points on the boundary of the convex hull, including points inside hull edges (1) or not (0):
// hull_boundary's points.
std::vector<std::uint8_t> convex_hull_mask(const Point* points, std::size_t n);

// True when every interior edge is locally Delaunay (the apex across it is not strictly inside
// the triangle's circumcircle). By the Delaunay lemma, for a triangulation of all the points this
// certifies that every triangle has order 0. `halfedges` as in delaunay.hpp.
bool locally_delaunay(const Point* points, const std::int32_t* triangles,
                      const std::int32_t* halfedges, std::size_t m);

// Undirected edges of a triangulation with half-edges: one (a, b), a < b, per edge, in the order
// of its first half-edge. Linear.
std::vector<std::int32_t> unique_edges(const std::int32_t* triangles, const std::int32_t* halfedges,
                                       std::size_t m);

// The same for any list of triangles (no half-edges; edges may repeat any number of times):
// one (a, b), a < b, per distinct edge, in the order of its first side (triangle t's sides
// are v0 v1, v1 v2, v2 v0). Expected linear: one pass over a hash set of the sides.
std::vector<std::int32_t> unique_edges_of_triangles(const std::int32_t* triangles, std::size_t m);

// Local minima: 1 for each of the n vertices that has an edge and whose neighbours along the
// `count` edges (pairs of point indices) are all higher in the (z, index) order, else 0.
std::vector<std::uint8_t> local_minima(const double* z, std::size_t n, const std::int32_t* edges,
                                       std::size_t count);

// Planimetric length of each of the `count` edges (pairs of point indices): std::hypot of the
// coordinate differences, the C library's hypot as numpy's is.
std::vector<double> edge_lengths(const Point* points, const std::int32_t* edges, std::size_t count);

// The sum of the values rounded once, to nearest with ties to even (the value of Python's
// math.fsum), from Shewchuk's non-overlapping partial sums. Not finite when a value is not, or
// when a partial sum overflows (math.fsum raises there).
double exact_sum(const double* values, std::size_t count);

// Order of each triangle: the number of points strictly inside its circumcircle (points on the
// circle do not count); -1 for a degenerate (zero-area) triangle. Either orientation is accepted. Candidates come from a
// bucket grid searched over a box that encloses the circumcircle with certainty (the centre and
// radius are computed in interval arithmetic); each candidate is then decided by the exact
// incircle predicate. Near-linear on Delaunay-like triangulations; a triangle whose circle
// covers the whole set costs O(n).
std::vector<std::int32_t> triangle_orders(const Point* points, std::size_t n,
                                          const std::int32_t* triangles, std::size_t m,
                                          Progress& progress);

// Shape of each triangle of a TIN (floating point on the fixed structure): planimetric area,
// slope and aspect of the facet plane (aspect: downhill compass direction, clockwise from north,
// 0..360, or -1 for a flat facet), and the smallest interior angle. Degrees. Differences are
// taken from the first vertex so UTM magnitudes keep full precision.
struct TriangleShapes {
  std::vector<double> area, slope_deg, aspect_deg, min_angle_deg;
};
TriangleShapes triangle_shapes(const Point* points, const double* z,
                               const std::int32_t* triangles, std::size_t m);

}  // namespace optimaltin
