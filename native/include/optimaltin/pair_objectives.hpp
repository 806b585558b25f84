// Functions of edge-adjacent triangle pairs over the order-k triangulations of a polygon with no
// points inside and no holes (Silveira & van Kreveld, Theorem 4): the fewest non-convex interior
// edges (so the most convex ones), or the smallest largest area ratio of two adjacent triangles.
//
// Dynamic program (the paper's S[i, j, t]): node (d, a) is the part of the polygon left of the
// directed edge d = x -> y, with the triangle on the right of d having apex a (none at the
// root, a boundary edge). Choosing the admissible triangle (x, y, w) on the left adds the
// measure of the pair it forms with (y, x, a) across d and leaves the nodes (x -> w, y) and
// (w -> y, x); the reverse of a boundary edge ends the recursion (no pair across the boundary).
// O(k) apexes per edge and O(k) triangles per node: O(k^3 n) after the candidates.
//
// Measures, both exact:
//   convex edges: an interior edge x-y between (x, y, w) and (y, x, a) is convex when a lies
//     strictly above the plane through x, y, w (the surface is a convex function across it:
//     a valley or a slope bending up); cost 1 for every interior edge that is not convex, so the
//     minimum cost is the interior edges minus the most convex edges (CGAL's exact orientation).
//   area ratio: max(A, A') / min(A, A') of the two triangles' areas, ranked exactly (products of
//     exact determinants in GMP), minimised as a bottleneck.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "optimaltin/orderk.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

enum class PairObjective { convex_edges = 0, area_ratio = 1 };

struct PairSolution {
  std::vector<std::int32_t> triangles;  // candidate triangle ids
  std::int64_t value = 0;  // non-convex interior edges, or the largest pair rank (-1: no pair)
  double ratio = 1.0;      // area ratio: the largest ratio (floating point, for reports)
  bool infeasible = false;
};

// root: a directed boundary edge (polygon on its left); outside[d] marks the directed edges
// with the exterior on their left (the reverses of the boundary edges). z: heights (convex edges).
PairSolution optimize_pairs(const Point* points, const double* z, const OrderKCandidates& c,
                            const OrderKSubdivision& s, const std::vector<std::uint8_t>& outside,
                            std::int32_t root, PairObjective objective, Progress& progress);

// The two measures on their own (for the integer program of the coupled cases):
// Is a strictly above the plane through x, y, w (counter-clockwise)? Exact.
bool convex_edge(const Point* p, const double* z, std::int32_t x, std::int32_t y, std::int32_t w,
                 std::int32_t a);
// Dense exact ranks of max(A, A') / min(A, A') over pairs of the m triangles (3 vertex ids
// each); ratios, when given, receives each pair's ratio in floating point.
std::vector<std::int32_t> area_ratio_ranks(
    const Point* p, const std::int32_t* triangles, std::size_t m,
    const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs, std::vector<double>* ratios);

}  // namespace optimaltin
