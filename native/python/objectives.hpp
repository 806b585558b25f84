// The OBJECTIVE values of orderktin and polygontin, and the exact triangle costs of the
// bottleneck objectives (shared by bind_orderk.cpp and bind_polygon.cpp).
#pragma once

#include <algorithm>
#include <vector>

#include "callbacks.hpp"
#include "optimaltin/orderk.hpp"
#include "optimaltin/triangle_ranks.hpp"

// 0 fewest local minima, 1 least total length, 2 largest smallest angle, 3 smallest largest
// triangle area, 4 shortest longest edge.
struct ObjectiveChoice {
  optimaltin::OrderKObjective native;
  optimaltin::TriangleMeasure measure;  // bottleneck objectives only
};

inline ObjectiveChoice objective_choice(int objective) {
  using optimaltin::OrderKObjective;
  using optimaltin::TriangleMeasure;
  switch (objective) {
    case 0: return {OrderKObjective::minima, TriangleMeasure::max_area};
    case 1: return {OrderKObjective::length, TriangleMeasure::max_area};
    case 2: return {OrderKObjective::bottleneck, TriangleMeasure::min_angle};
    case 3: return {OrderKObjective::bottleneck, TriangleMeasure::max_area};
    case 4: return {OrderKObjective::bottleneck, TriangleMeasure::max_edge};
    default: throw py::value_error("objective must be 0, 1, 2, 3 or 4");
  }
}

// Exact ranks of the candidate triangles under the measure (larger = worse), and the measure's
// value for each rank (for reports and checks).
struct TriangleCosts {
  std::vector<std::int32_t> rank;
  std::vector<double> rank_measure;
};

inline TriangleCosts triangle_costs(const optimaltin::Point* points,
                                    const optimaltin::OrderKCandidates& c,
                                    optimaltin::TriangleMeasure measure) {
  TriangleCosts out;
  out.rank = optimaltin::triangle_ranks(points, c.triangles.data(), c.num_triangles(), measure);
  std::int32_t top = -1;
  for (std::int32_t r : out.rank) top = std::max(top, r);
  out.rank_measure.assign(static_cast<std::size_t>(top + 1), 0.0);
  for (std::size_t t = 0; t < c.num_triangles(); ++t)
    out.rank_measure[out.rank[t]] =
        optimaltin::triangle_measure_value(points, &c.triangles[3 * t], measure);
  return out;
}
