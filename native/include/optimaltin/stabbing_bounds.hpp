// Bridge lower bound on the axis-parallel stabbing number (Alvarez, Fekete & Schmidt, Theorem 3).
//
// Definition: for a stab S (stabs.hpp) let P_U be the points on its low side (x-rank <= g for
// vertical stab g) and P_L the rest. B_U is the set of points of P_U on the boundary of conv(P_U)
// (hull vertices and points inside hull edges) that are visible from some q in P_L, i.e. the open
// segment pq avoids conv(P_U); B_L likewise. Every triangulation of all the points has at least
// LB(S) = |B_U| + |B_L| - 1 edges crossing S.
// Proof: the c edges crossing S, ordered along S, pairwise consecutive bound one triangle and share
// an endpoint, so they have at most c + 1 endpoints. A visible p in B_U with witness q is one of
// them: pq crosses S inside conv(P), in the union R of the triangles crossing S; if p were not a
// vertex of R, then walking from S to p the segment would leave R through its left boundary
// chain, whose edges join points of P_U and so lie in conv(P_U) (or through a hull edge of R,
// possible only along it, which passes its P_U end), against visibility. So c >= |B_U| + |B_L| - 1.
//
// Algorithm, O(n log n) (one sort per axis, then linear passes): with P_U sorted by (x, y),
// Andrew's monotone chains keeping collinear points give the upper chain U (leftmost bottom ..
// rightmost top, including the left vertical run) and the lower chain L (leftmost bottom ..
// rightmost bottom, then the right vertical run up to the rightmost top). Let t_U be the left end
// of the edge of the GLOBAL upper chain (all points, collinear kept) crossing S, and t'_U that of
// the global lower chain. Then B_U = U[from t_U] + L[from t'_U]:
//  - right of t_U, each edge line of U passes strictly below the P_L end of the tangent, which
//    therefore sees the point; the right vertical run is seen from anywhere in P_L;
//  - left of t_U the chain is part of the global upper hull, so every q in P_L lies on or below
//    the supporting line of the point's next edge (on it only beyond that edge): hidden.
// U and L share the leftmost bottom and the rightmost top point, so
//   |B_U| = (|U| - pos t_U) + (|L| - pos t'_U) - 1 - [pos t_U = pos t'_U = 0],
// except when P_U is collinear (then U = L = P_U, and every point is visible because some point
// of P_L lies off the line): |B_U| = |P_U|. One left-to-right pass keeps the prefix chains with
// each point's stack position; B_L is the same pass over the mirrored points (-x, y) with the
// gaps reversed, horizontal stabs the same over (y, x).
//
// Exactness: turns are decided by orient_filtered (exact); sorting, grouping, mirroring and
// swapping compare or negate input doubles (exact). Checked against a brute force of the
// definition in tests/test_stabbing_bounds.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace optimaltin {

struct StabBounds {
  std::vector<std::int32_t> vertical;    // vertical[g]: gap g of stab_axis(points, n, 0)
  std::vector<std::int32_t> horizontal;  // horizontal[g]: gap g of stab_axis(points, n, 1)
};

// Fewer than 3 points or all collinear: CollinearError; two equal points: DuplicateError (both
// std::invalid_argument, delaunay.hpp). Coordinates must be finite.
StabBounds bridge_bounds(const Point* points, std::size_t n);

}  // namespace optimaltin
