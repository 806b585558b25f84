// The half-edge array of the candidate edges (Haas §4.3): one CSR array sorted by source, each
// source's half-edges in counter-clockwise order, twins, and the convex hull flags.
#pragma once

#include <cstddef>
#include <vector>

#include "optimaltin/measures.hpp"  // hull_boundary
#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// The graph of `edges` (s < t, no duplicates, no edge through a third point) over `points`,
// every half-edge Possible. Hull half-edges are flagged and marked Certain: they are in every
// triangulation. Throws std::invalid_argument if a convex hull edge is missing from `edges`
// (the candidate stage must keep them all). `threads` > 1 sorts the sources' half-edges on that
// many threads (only the calling one ticks `progress`); the graph does not depend on it.
MwtGraph build_halfedges(const Point* points, std::size_t n, const std::vector<MwtEdge>& edges,
                         Progress* progress = nullptr, unsigned threads = 1);

// True when direction b - o comes strictly before c - o counter-clockwise from the positive
// x axis (exact).
bool angle_less(const Point& o, const Point& b, const Point& c);

}  // namespace optimaltin
