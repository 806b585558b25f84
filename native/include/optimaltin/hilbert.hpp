// Ordering of points along a Hilbert curve over their bounding box.
//
// Consecutive points in this order are close in the plane, which keeps point location walks of
// the incremental Delaunay construction short (and gives the MWT quadtree its array order).
// Coordinates are quantised to a 2^16 x 2^16 grid over the bounding square; points in one cell
// keep their input order. O(n) with a three-pass radix sort.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// Hilbert index of cell (x, y) on a 2^order x 2^order grid.
std::uint32_t hilbert_index(std::uint32_t x, std::uint32_t y, int order = 16);

// Curve levels of the grid the keys below use.
constexpr int kHilbertLevels = 16;

// Hilbert index of every point on the 2^16 x 2^16 grid over the points' bounding square.
std::vector<std::uint32_t> hilbert_keys(const Point* points, std::size_t n,
                                        Progress* progress = nullptr);

// Permutation of 0..n-1 that visits the points in Hilbert order (of hilbert_keys, ties in input
// order).
std::vector<std::int32_t> hilbert_order(const Point* points, std::size_t n,
                                        Progress* progress = nullptr);

// Biased randomised insertion order (Amenta, Choi & Rote 2003): a seeded shuffle cut into rounds
// of growing size (the last round holds 3/4 of the points), each round in Hilbert order. Early
// rounds give a coarse triangulation of the whole domain, so later cavities stay small.
std::vector<std::int32_t> brio_order(const Point* points, std::size_t n,
                                     Progress* progress = nullptr);

}  // namespace optimaltin
