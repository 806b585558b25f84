// Order of a candidate triangle counted by a walk over a fixed Delaunay triangulation, shared by
// the flip heuristics.
//
// Definition (docs/data-model.md): the order of a triangle is the number of input points strictly
// inside its circumcircle.
// Algorithm: depth-first walk over the edges of the Delaunay triangulation `dt` of all the points,
// through the points inside or on the circle, starting from a vertex of the triangle. These points
// are connected in dt (docs/algorithms/orderktin.md, "closed disks are Delaunay-connected"), so
// the walk sees every point inside. With early stop past a limit it costs O(limit + points on
// the circle) visits times the degree, independent of n.
// Exactness: every point is classified by the exact incircle predicate.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"

namespace optimaltin {

class OrderWalk {
 public:
  // `dt` must be a Delaunay triangulation of all n points with consistent twins (not checked).
  OrderWalk(const Point* points, std::size_t n, const Triangulation& dt) : p_(points), mark_(n, 0) {
    // CSR adjacency of dt. Each interior edge has two half-edges (one per direction); a hull edge
    // has one, so add its reverse too.
    const auto& tri = dt.triangles;
    const auto& half = dt.halfedges;
    std::vector<std::int32_t> degree(n + 1, 0);
    for (std::size_t e = 0; e < tri.size(); ++e) {
      ++degree[tri[e]];
      if (half[e] < 0) ++degree[tri[next_halfedge(static_cast<std::int32_t>(e))]];
    }
    start_.assign(n + 1, 0);
    for (std::size_t v = 0; v < n; ++v) start_[v + 1] = start_[v] + degree[v];
    adj_.resize(start_[n]);
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < tri.size(); ++i) {
      auto e = static_cast<std::int32_t>(i);
      std::int32_t u = tri[e], w = tri[next_halfedge(e)];
      adj_[fill[u]++] = w;
      if (half[e] < 0) adj_[fill[w]++] = u;
    }
  }

  // Number of points strictly inside the circumcircle of ccw a, b, c, or limit + 1 as soon as it
  // exceeds `limit`. tick() is called once per visited point (progress / cancel polling).
  template <class Tick>
  int order(std::int32_t a, std::int32_t b, std::int32_t c, int limit, Tick&& tick) {
    std::uint32_t s = new_stamp();
    const Point &pa = p_[a], &pb = p_[b], &pc = p_[c];
    mark_[a] = s;
    stack_.assign(1, a);
    int count = 0;
    while (!stack_.empty()) {
      std::int32_t u = stack_.back();
      stack_.pop_back();
      tick();
      for (std::int32_t i = start_[u]; i < start_[u + 1]; ++i) {
        std::int32_t w = adj_[i];
        if (mark_[w] == s) continue;
        mark_[w] = s;
        int side = (w == b || w == c) ? 0 : incircle_filtered(pa, pb, pc, p_[w]);
        if (side < 0) continue;
        if (side > 0 && ++count > limit) return count;
        stack_.push_back(w);
      }
    }
    return count;
  }

 private:
  std::uint32_t new_stamp() {
    if (++stamp_ == 0) {  // wrapped: clear so that no old mark equals a new stamp
      std::fill(mark_.begin(), mark_.end(), 0);
      stamp_ = 1;
    }
    return stamp_;
  }

  const Point* p_;
  std::vector<std::int32_t> start_, adj_;  // dt adjacency (CSR), never changes
  std::vector<std::uint32_t> mark_;        // visit stamps
  std::uint32_t stamp_ = 0;
  std::vector<std::int32_t> stack_;
};

}  // namespace optimaltin
