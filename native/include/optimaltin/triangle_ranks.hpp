// Exact ranks of triangle measures, for the bottleneck objectives (minimise the largest area,
// maximise the smallest angle, minimise the longest edge). A bottleneck optimum depends only on
// the order of the measures, so the dynamic programs work on integer ranks: "minimise the
// maximum rank" is the objective for all three, and ties are exact.
//
// Keys (all compared exactly, over the input doubles):
//   max_area   twice the area, |orient determinant|                       smaller is better
//   max_edge   the longest squared edge length                            smaller is better
//   min_angle  the largest cos^2 over the corners with a positive dot      smaller is better
//              product: the smallest angle is <= 60 degrees, so its cosine is the largest and
//              >= 1/2; cos^2 = dot^2 / (|u|^2 |v|^2) is rational in the coordinates.
// Method: each key is evaluated in doubles with a rigorous a-priori error bound (edge vectors are
// single rounded differences of coordinates, so UTM magnitudes cost nothing). Triangles are sorted by the lower ends
// of their intervals and split into clusters of chained overlapping intervals; clusters are
// ordered with certainty, and only inside a cluster does a comparator look at two keys exactly:
// first by checking that the double evaluation was error free (grid and integer coordinates),
// else in GMP integers (coordinates scaled by a power of two), each triangle's exact key computed
// at most once. O(m log m); the exact path is taken only for ties and near-ties.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace optimaltin {

enum class TriangleMeasure { max_area = 0, min_angle = 1, max_edge = 2 };

// rank[t] for each of the m triangles (3 vertex ids each, any orientation): 0 for the best
// (smallest area / largest smallest angle / shortest longest edge), equal measures get equal
// ranks, and ranks are dense (0, 1, 2, ... without gaps), so a larger rank is always worse.
// Coordinates must be finite (std::invalid_argument otherwise). Degenerate triangles are
// accepted: for min_angle a collinear triangle has smallest angle 0 (cos^2 = 1) and so, by
// convention, has a triangle with a repeated vertex; they tie as the worst possible.
std::vector<std::int32_t> triangle_ranks(const Point* points, const std::int32_t* triangles,
                                         std::size_t m, TriangleMeasure measure);

// The measure in floating point, for reports: the area, the smallest interior angle in degrees,
// or the longest edge length (NaN if a coordinate difference overflows). Not used for any
// decision.
double triangle_measure_value(const Point* points, const std::int32_t* tri,
                              TriangleMeasure measure);

namespace detail {
// The double evaluation of a triangle's key (see above) and a rigorous enclosure of its exact
// value: lo <= exact key <= hi. Out of the filter's range (a nonzero difference outside
// [2^-200, 2^200], or non-finite input) the enclosure is (-inf, +inf). Exposed for the tests.
struct KeyBounds {
  double lo, key, hi;
};
KeyBounds filtered_key(const Point& a, const Point& b, const Point& c, TriangleMeasure measure);
}  // namespace detail

}  // namespace optimaltin
