// Flip heuristic for fewer local minima in an order-k Delaunay triangulation (the baseline the
// exact optimizer is benchmarked against), in the style of de Kok, van Kreveld & Löffler,
// "Generating realistic terrains with higher-order Delaunay triangulations" (CGTA 2007).
//
// Definitions (docs/data-model.md): the order of a triangle is the number of input points
// strictly inside its circumcircle; a local minimum is a vertex all of whose neighbours have a
// higher `rank` (rank[v] = position of v when the points are sorted by (z, index)); hull
// vertices count only when `hull_minima`.
//
// Algorithm: a work queue of the current local minima. For a minimum v, every edge ab of its link
// whose flip to vc (c the apex across ab) gives v a lower neighbour c is a candidate; it is taken
// when the quad v, a, c, b is strictly convex, both new triangles have order <= k and the exact
// change in the number of counted minima is negative (removing ab may turn the higher of a, b
// into a minimum). Among the candidates of v the one with the lowest maximum order, then the
// lowest c, wins. When v has no such single flip and `two_flips` is set, two consecutive flips
// are tried: ab -> vc, then one of the two far edges of the new triangles (cb or ac) -> vd, so
// that v reaches a vertex d two triangles away; both quads must be strictly convex in turn and
// the three final triangles order <= k (the intermediate triangle may have any order, it is
// removed again). Every accepted move strictly lowers the count, so the loop terminates; it
// stops when no minimum has an improving move.
//
// Exactness: orientation and in-circle decisions are exact (predicates.hpp). The order of a
// candidate triangle is counted with early stop past k by a walk over the adjacency of the input
// Delaunay triangulation restricted to the closed circumdisk (complete by the lemma in
// docs/algorithms/orderktin.md, "closed disks are Delaunay-connected").
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// `dt` must be a Delaunay triangulation of all n points (as returned by delaunay(); any Delaunay
// triangulation of degenerate input is fine), `rank` a permutation of 0..n-1, k >= 0; otherwise
// std::invalid_argument. Returns a triangulation of the same points with the same array
// conventions and the same number of triangles, every triangle of order <= k, and at most as many
// counted local minima as `dt`. Deterministic. Canceled when `progress` asks for it.
// seeds: the minima to work on first (all vertices when null); the minima that the moves
// create are worked on too. Ids out of range: std::invalid_argument.
// check_dt false skips the checks that dt is a Delaunay triangulation with consistent twins
// (about half the time at 1e6 points when few minima are seeded): only for a dt that delaunay()
// or orderk returned unchanged. Sizes and index ranges are checked either way.
Triangulation flip_minima_heuristic(const Point* points, const std::int32_t* rank, std::size_t n,
                                    const Triangulation& dt, int k, bool hull_minima,
                                    Progress& progress, bool two_flips = true,
                                    const std::vector<std::int32_t>* seeds = nullptr,
                                    bool check_dt = true);

}  // namespace optimaltin
