// Delaunay triangulation of a planar point set (the k = 0 base of every optimizer).
//
// Definition: among the Delaunay triangulations of the points, the one of the points under the
// symbolic perturbation of incircle_perturbed() (predicates.hpp). It is unique, so it does not
// depend on insertion order, input row order or an exact translation; every point on the convex
// hull boundary is a vertex; no triangle is degenerate; circumcircles are empty (points on a
// circle allowed).
// Algorithm: Bowyer-Watson insertion in BRIO order with a visibility walk from the last
// triangle, over a triangulation of the sphere (ghost triangles join hull edges to a vertex at
// infinity, so points outside the hull need no special case). Expected O(n log n) for the sort
// (linear radix sort here) plus O(1) per point on well-distributed input.
// Preconditions: finite coordinates; otherwise DuplicateError (two equal points) or
// CollinearError (fewer than 3 points, or all collinear).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

struct CollinearError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
struct DuplicateError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Flat arrays (docs/data-model.md): triangle t has vertices triangles[3t..3t+2], counter-clockwise;
// half-edge e = 3t + i runs from triangles[e] to triangles[next(e)]; halfedges[e] is its twin or
// -1 on the convex hull.
struct Triangulation {
  std::vector<std::int32_t> triangles;
  std::vector<std::int32_t> halfedges;
  std::size_t size() const { return triangles.size() / 3; }
};

inline std::int32_t next_halfedge(std::int32_t e) { return e % 3 == 2 ? e - 2 : e + 1; }
inline std::int32_t prev_halfedge(std::int32_t e) { return e % 3 == 0 ? e + 2 : e - 1; }

Triangulation delaunay(const Point* points, std::size_t n, Progress& progress);

}  // namespace optimaltin
