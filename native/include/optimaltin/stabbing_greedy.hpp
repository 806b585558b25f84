// Greedy construction for a low stabbing number in the style of the BER ("Bridge Error Rate")
// heuristic of Alvarez, Fekete & Schmidt, "Computing triangulations with minimum stabbing
// number", §4.1: insert the candidate edges that raise the stab lower bounds as little as
// possible, then complete to a triangulation.
//
// Definitions (stabs.hpp): for the set E' of inserted edges and a stab S, ends(S) = number of
// distinct endpoints of edges of E' crossing S. The L edges of a triangulation crossing S, in
// order along S, each share an endpoint with the next (they bound a common triangle), so they
// have at most L + 1 distinct endpoints; hence a triangulation containing E' has load >= ends(S) - 1 on
// S, and LB(S) = max(base(S), ends(S) - 1) bounds its load from below, base(S) being a bound
// supplied by the caller (the bridge bound of Theorem 3, or 0).
//
// Algorithm: the edges of a vertex v crossing stabs on one side of v cross a contiguous range of
// gaps starting at v's rank, so per axis and side only its reach is kept; inserting e = (a, b)
// adds 1 to ends(S) exactly on the part of e's range not yet reached by a's edges on that side,
// and likewise for b: range adds on a segment tree (stabbing_flip.hpp). score(e) = max over the
// stabs e crosses (both axes) of LB(S) after inserting e, a range maximum over at most three
// pieces per axis; ties go to the shorter edge, then the lower index. Scores only grow, so a
// lazy priority queue suffices: candidates wait in buckets by a lower bound of their score; the
// bucket of the current level is swept in (length, index) order, each candidate re-scored and
// moved up when its score grew (scoring stops at the first piece above the level: a lower bound
// is a valid key), otherwise inserted unless it passes through an input point (uniform grid of
// the points). Each inserted edge marks dead the candidates it crosses (uniform grid of the
// candidates), which are dropped when their turn comes. E' is finally completed by CGAL's
// constrained Delaunay triangulation (its constraints do not cross, so no intersection is ever
// constructed).
//
// Cost: O(m log m) to sort, O(log n) per scoring, and one scoring per candidate and level it
// waits (the scores rise with the level: up to m times the final level, the dominant term);
// the grid cells a segment passes (few for short candidates, O(sqrt n) for long ones); the
// constrained triangulation, O(n log n) expected.
// Exactness: length ties by exact squared-distance comparison (floating filter, CGAL fallback);
// crossings and points on segments by exact orient; ranges by comparing input coordinates. The
// grids only propose candidates: their cell ranges are padded by one cell, so rounding in the
// cell arithmetic cannot hide one. Deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

struct StabbingGreedyStats {
  std::vector<std::int32_t> inserted;  // the edges of E', pairs (a, b) in insertion order
  std::size_t rescored = 0;            // candidates moved to a higher bucket
  std::size_t crossing = 0;            // candidates dropped: crossing E' or already in it
  std::size_t through_point = 0;       // candidates dropped: passing through an input point
  std::int32_t lower_bound = 0;  // max over stabs of LB(S) for the final E'
};

// candidate_edges: m pairs of point indices; base_vertical / base_horizontal: one bound in 0..3n
// per stab of the x / y axis (stab_axis(points, n, 0 / 1).stabs() entries). Points must be distinct
// and not all collinear (DuplicateError, CollinearError); bad indices or bounds:
// std::invalid_argument. Returns a triangulation of all n points (delaunay.hpp conventions)
// containing every inserted edge. Canceled when `progress` asks.
Triangulation stabbing_greedy(const Point* points, std::size_t n,
                              const std::int32_t* candidate_edges, std::size_t m,
                              const std::int32_t* base_vertical,
                              const std::int32_t* base_horizontal, Progress& progress,
                              StabbingGreedyStats* stats = nullptr);

}  // namespace optimaltin
