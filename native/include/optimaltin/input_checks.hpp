// The preconditions most stages share, checked once where a stage takes the caller's points:
// distinct points that span an area (exact).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"

namespace optimaltin {

// Throws CollinearError (fewer than 3 points, or all on one line) or DuplicateError (two equal
// points), the message prefixed with `who`. O(n log n).
inline void require_distinct_spanning(const Point* points, std::size_t n, const std::string& who) {
  if (n < 3) throw CollinearError(who + ": needs at least 3 points");
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return lex_less(points[a], points[b]); });
  for (std::size_t i = 1; i < n; ++i)
    if (points[order[i - 1]] == points[order[i]])
      throw DuplicateError(who + ": points " + std::to_string(order[i - 1]) + " and " +
                           std::to_string(order[i]) + " are equal");
  // The lexicographic extremes differ: any third point off their line makes the set 2D.
  const Point &a = points[order.front()], &b = points[order.back()];
  for (std::size_t i = 0; i < n; ++i)
    if (orient(a, b, points[i]) != 0) return;
  throw CollinearError(who + ": all points are collinear");
}

}  // namespace optimaltin
