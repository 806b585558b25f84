// Exact comparison of two total edge lengths (sums of square roots), for the minimum-weight
// triangulation's dynamic program (mwt_faces), where "optimal" must mean optimal: grids and
// symmetric inputs tie exactly, and sums of lengths of double coordinates can differ far below
// double resolution.
//
// Method, cheapest first:
//   1. Cancel the edges common to both multisets, then the terms whose squared lengths are equal
//      (when dx^2 + dy^2 is exact in doubles, which covers integer and grid coordinates).
//   2. Evaluate the difference in doubles with a rigorous a-priori error bound (every length
//      within 4u of its true value, u = 2^-53, plus u per addition); decide if the bound excludes 0.
//   3. The same in long double where it is wider than double (x87: 64-bit significand, and an
//      exponent range in which squares of differences of doubles cannot over- or underflow),
//      with u = 2^-64: near-ties of symmetric inputs (regular polygons) end here.
//   4. Otherwise, exactly: each squared length a_i is a rational (dx, dy are exact differences of
//      doubles, GMP mpq). First the sum as it stands is evaluated with 128-bit intervals (MPFR,
//      directed rounding); if they do not exclude 0, terms are grouped into classes whose
//      squared lengths have a perfect rational square as ratio (same square-free part): then
//      sqrt(a_i) = q_i sqrt(a_rep) with q_i = sqrt(a_i / a_rep) rational, and the difference is
//      sum_c C_c sqrt(a_rep(c)) with rational C_c. Square roots of rationals with distinct
//      square-free parts are linearly independent over Q, so the difference is 0 iff every C_c is
//      0. Otherwise it is nonzero and its sign is found by interval evaluation at doubling
//      precision until the interval excludes 0, which terminates because the value is nonzero.
// Cost: steps 1-3 are O(k log k) for k edges; step 4 is O(k) GMP and MPFR operations, plus,
// for a (nearly) zero difference, O(k * classes) for the grouping and MPFR evaluations whose
// precision grows only with how close to 0 the difference is.
#pragma once

#include <vector>

#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"

namespace optimaltin {

// The exact sign (-1, 0, +1) of sum_{e in a} |e| - sum_{e in b} |e|, edges as point-index pairs
// (either orientation; multisets), lengths Euclidean over the double coordinates.
int compare_total_length(const Point* points, const std::vector<MwtEdge>& a,
                         const std::vector<MwtEdge>& b);

}  // namespace optimaltin
