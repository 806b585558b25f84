// The diamond test: the first filter of the minimum-weight triangulation pipeline.
//
// Every edge of a minimum-weight triangulation has the diamond property (Das & Joseph; base angle
// pi/4.6 by Drysdale, McElfresh & Snoeyink): of the two isosceles triangles with base st and base
// angle alpha, one on each side, at least one contains no input point. diamond_edges returns all
// edges that pass, O(n) of them on well-spread inputs (~11.6 n for uniform points), with one
// incremental nearest-neighbour search per point over a quadtree, pruned by dead sectors (Haas,
// SoCG 2018, §4.1-4.2).
//
// The filter is safe for the optimality proof: an edge is dropped only when it certainly fails.
// The rule, evaluated exactly: with c = kDiamondTan (a double slightly below tan(pi/4.6), i.e. a
// slightly smaller base angle, a slightly weaker but still valid exclusion region), p is inside
// the triangle of st on side sigma (+1 left of s->t, -1 right) iff sigma * orient(s, t, p) > 0 and
// sigma * cross(t - s, p - s) < c * dot(t - s, p - s) and the same at t. Edge st fails iff both
// triangles hold an input point, or an input point lies strictly between s and t on the segment.
// Floating point only ever makes dead sectors smaller, and every edge that survives the search's
// local test is verified against every point that can lie in its triangles (those the search met,
// the contents of the tree nodes it pruned, or, when rounding leaves that in doubt, the whole
// tree), so the output is exactly the set of edges passing this rule.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// tan(pi / 4.6) = 0.81356034376264503898..., rounded down at the tenth decimal; the double
// nearest this literal is within 1e-16 of it, so c < tan(pi / 4.6) by more than 6e-11.
constexpr double kDiamondTan = 0.8135603437;

// The figures of Table 1 of the paper, and ours.
struct DiamondStats {
  std::size_t points = 0;
  std::size_t edges = 0;             // edges returned
  double visited_mean = 0.0;         // points popped by a point's search (itself excluded)
  double visited_sd = 0.0;
  std::size_t visited_min = 0, visited_max = 0;
  std::size_t full_cover = 0;        // searches whose dead sectors ended up covering all of 2 pi
  std::size_t verified = 0;          // local test undecided: verified against the quadtree
  std::size_t verified_tree = 0;     // of these, searched from the root (not only pruned nodes)
  std::size_t verified_queue = 0;    // of the others, also in the queued nodes (near ties)
};

// True when p is strictly inside the isosceles triangle with base st, base angle atan(c) and
// apex on side `side` of s->t (+1 left, -1 right); exact.
bool diamond_triangle_contains(const Point& s, const Point& t, const Point& p, int side);

// False only when no point of the closed box [xmin, xmax] x [ymin, ymax] lies strictly inside
// an open triangle of st (left_open: the left one counts, right_open: the right one) or strictly
// between s and t: the filter the verification of an edge applies to quadtree nodes and points
// before the exact tests. Conservative under rounding (true when in doubt).
bool diamond_box_may_block(const Point& s, const Point& t, bool left_open, bool right_open,
                           double xmin, double ymin, double xmax, double ymax);

// All edges {s, t}, s < t (indices into `points`, which the caller has put in Hilbert order),
// that pass the diamond test, sorted by (s, t). Points must be distinct. `threads` > 1 runs the
// searches on that many threads (the calling one included; only it calls `progress`); the result
// and the statistics do not depend on it.
std::vector<MwtEdge> diamond_edges(const Point* points, std::size_t n,
                                   Progress* progress = nullptr, DiamondStats* stats = nullptr,
                                   unsigned threads = 1);

}  // namespace optimaltin
