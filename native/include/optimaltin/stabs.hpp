// The stabs of a point set: the axis-parallel lines the stabbing number is measured on.
//
// Definition (docs/algorithms/minstabbing.md): only lines through no input point count, one per
// gap between consecutive distinct x coordinates (vertical stabs) and likewise y (horizontal
// stabs). An edge crosses a stab when its endpoints lie strictly on opposite sides, so with
// rank(p) = index of p's coordinate among the sorted distinct values, edge ab crosses exactly the
// gaps rank(a) .. rank(b) - 1 (for rank(a) < rank(b)) of that axis. Everything is decided by
// comparing input doubles: exact.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace optimaltin {

// One axis: the distinct coordinates in increasing order and each point's rank among them.
// There are values.size() - 1 stabs; stab g lies between values[g] and values[g + 1].
struct StabAxis {
  std::vector<double> values;
  std::vector<std::int32_t> rank;

  std::size_t stabs() const { return values.empty() ? 0 : values.size() - 1; }
  // Half-open gap range [first, last) an edge between points a and b crosses (empty if equal).
  void crossed(std::int32_t a, std::int32_t b, std::int32_t& first, std::int32_t& last) const {
    first = std::min(rank[a], rank[b]);
    last = std::max(rank[a], rank[b]);
  }
};

// axis 0 = x (vertical stabs), axis 1 = y (horizontal stabs). O(n log n).
inline StabAxis stab_axis(const Point* points, std::size_t n, int axis) {
  StabAxis s;
  auto coord = [&](std::size_t i) { return axis == 0 ? points[i].x : points[i].y; };
  s.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.values[i] = coord(i);
  std::sort(s.values.begin(), s.values.end());
  s.values.erase(std::unique(s.values.begin(), s.values.end()), s.values.end());
  s.rank.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    s.rank[i] = static_cast<std::int32_t>(
        std::lower_bound(s.values.begin(), s.values.end(), coord(i)) - s.values.begin());
  return s;
}

}  // namespace optimaltin
