// The order-k triangulation of a polygon with no points inside and no holes that minimises the
// largest vertex degree (Silveira & van Kreveld, Theorem 2; the formula of their reference [14]).
//
// Decision for a bound D, by dynamic programming over the directed edges d = x -> y (the part
// of the polygon left of d, d included): F_d(a) is the least degree y can have there when x has
// degree at most a and every vertex strictly between them at most D (infinite when impossible).
// Choosing the admissible triangle (x, y, w) on the left of d leaves x -> w and w -> y, and
//   F_d(a) = 1 + min over w of F_{w->y}(D - F_{x->w}(a - 1)),
// since w's degree is the sum of its two parts and the edge d adds one at x and at y. The
// reverse of a boundary edge is the edge alone: F(a) = 1 for a >= 1. D is feasible iff
// F_root(D) <= D at a boundary edge root. F_d is non-increasing, so one pass is O(k D) per
// edge: O(k^2 n D) per bound; the least D is found by doubling and bisection from an upper
// bound (the degree of any triangulation), O(k^2 n D* log D*) in all, within Theorem 2's
// O(k^2 n^2 log n).
#pragma once

#include <cstdint>
#include <vector>

#include "optimaltin/orderk.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

struct MaxDegreeSolution {
  std::vector<std::int32_t> triangles;  // candidate triangle ids
  std::int32_t value = 0;               // the least largest vertex degree
  bool infeasible = false;              // the polygon has no order-k triangulation
};

// root: a directed boundary edge (polygon on its left); outside[d] marks the directed edges
// with the exterior on their left (the reverses of the boundary edges).
MaxDegreeSolution optimize_max_degree(const OrderKCandidates& c, const OrderKSubdivision& s,
                                      const std::vector<std::uint8_t>& outside, std::int32_t root,
                                      Progress& progress);

}  // namespace optimaltin
