// All empty triangles of a point set.
//
// Definition: a triangle of three input points is empty when it is non-degenerate and no other
// input point lies in the closed triangle (inside or on an edge).
// Algorithm: every triangle is found once, from its lowest vertex a in (y, x) order. The points
// after a in that order lie at angles [0, pi) around a; sorted by angle (orient(a, p, q) > 0) they
// fall into rays from a, and only the nearest point b of a ray can be a vertex (b lies on the
// segment from a to any farther point of the ray). For a candidate b_i, the later rays are
// scanned in angle order keeping q, the most counter-clockwise point seen from b_i among the
// points of the rays strictly between ray i and the current ray j (all left of the line a b_i, so
// that order is total). Triangle a, b_i, b_j is empty iff that wedge holds no point or
// orient(b_i, b_j, q) < 0: the wedge points are then all strictly beyond the edge b_i b_j, and
// every other point (on ray i or j past b_i, b_j, outside the wedge, or before a) lies outside
// the triangle. Then ray j joins the wedge; only its nearest point can become q, because b_i lies
// right of ray j, so seen from b_i the farther points of the ray are clockwise of the nearest.
// Complexity: per apex an O(n log n) sort and an O(r^2) scan of its r <= n rays, O(n^3) worst
// case; the output has Theta(n^2) triangles in expectation for uniform points. Exact: every
// decision is orient_filtered or a comparison of input doubles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// Flat triples (3 per triangle, counter-clockwise) of every empty triangle; none for fewer than
// 3 points or collinear input. Two equal points: DuplicateError (delaunay.hpp); more than
// (2^31 - 1) / 3 triangles: std::length_error. Progress ticks; cancel throws Canceled.
std::vector<std::int32_t> empty_triangles(const Point* points, std::size_t n, Progress& progress);

}  // namespace optimaltin
