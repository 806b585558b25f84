// Does a segment properly cross one of a set of segments between input points: a bucket grid
// over the set, decided by exact orientation tests.
//
// Uses: (1) the polygon variant of the order-k candidates: a triangle on the inner side of an
// edge of the region lies inside the polygon iff it is empty and its two other sides cross no
// boundary edge (a boundary edge entering the triangle would have to cross a side or end inside
// it); (2) the fixed edges of a polygon: the surviving edges crossed by no surviving edge.
// Only proper crossings are reported: the segments asked about are sides of empty triangles, so
// no input point lies inside them and touching means sharing an end.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace optimaltin {

class SegmentIndex {
 public:
  // edges: 2 vertex ids per segment.
  SegmentIndex(const Point* points, const std::vector<std::int32_t>& edges)
      : p_(points), edges_(edges) {
    std::size_t m = edges.size() / 2;
    if (m == 0) return;
    lo_x_ = hi_x_ = points[edges[0]].x, lo_y_ = hi_y_ = points[edges[0]].y;
    for (std::int32_t v : edges) {
      lo_x_ = std::min(lo_x_, points[v].x), hi_x_ = std::max(hi_x_, points[v].x);
      lo_y_ = std::min(lo_y_, points[v].y), hi_y_ = std::max(hi_y_, points[v].y);
    }
    // Cells a few segments long: a boundary is a curve, so cells of the area per segment would
    // each hold a long piece of it (sqrt(m) segments); at most 2048 cells a side.
    double w = std::max(hi_x_ - lo_x_, 1e-300), h = std::max(hi_y_ - lo_y_, 1e-300);
    double length = 0;
    for (std::size_t e = 0; e < m; ++e) {
      const Point &a = points[edges[2 * e]], &b = points[edges[2 * e + 1]];
      length += std::fabs(b.x - a.x) + std::fabs(b.y - a.y);
    }
    double cell = std::max(std::sqrt(w * h / static_cast<double>(m)) / 4, 2 * length / static_cast<double>(m));
    cell = std::max({cell, w / 2048.0, h / 2048.0});
    nx_ = std::max(1, std::min(2048, static_cast<int>(w / cell) + 1));
    ny_ = std::max(1, std::min(2048, static_cast<int>(h / cell) + 1));
    sx_ = nx_ / w, sy_ = ny_ / h;
    std::vector<std::int32_t> count(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    auto each_cell = [&](std::size_t e, auto&& f) {
      int x0, x1, y0, y1;
      span(points[edges[2 * e]], points[edges[2 * e + 1]], x0, x1, y0, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * nx_ + x);
    };
    for (std::size_t e = 0; e < m; ++e) each_cell(e, [&](std::size_t c) { ++count[c + 1]; });
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    start_ = count;
    items_.resize(count.back());
    for (std::size_t e = 0; e < m; ++e)
      each_cell(e, [&](std::size_t c) { items_[count[c]++] = static_cast<std::int32_t>(e); });
    seen_.assign(m, 0);
    box_.resize(4 * m);
    for (std::size_t e = 0; e < m; ++e) {
      const Point &a = points[edges[2 * e]], &b = points[edges[2 * e + 1]];
      box_[4 * e] = std::min(a.x, b.x), box_[4 * e + 1] = std::max(a.x, b.x);
      box_[4 * e + 2] = std::min(a.y, b.y), box_[4 * e + 3] = std::max(a.y, b.y);
    }
  }

  // Does segment u-v cross a segment of the set in the interior of both (segments sharing an
  // end never do)? Not thread-safe: one copy per thread.
  bool crosses(std::int32_t u, std::int32_t v) {
    if (edges_.empty()) return false;
    const Point &a = p_[u], &b = p_[v];
    if (std::max(a.x, b.x) < lo_x_ || std::min(a.x, b.x) > hi_x_ ||
        std::max(a.y, b.y) < lo_y_ || std::min(a.y, b.y) > hi_y_)
      return false;
    if (++stamp_ == 0) std::fill(seen_.begin(), seen_.end(), 0), stamp_ = 1;
    int x0, x1, y0, y1;
    span(a, b, x0, x1, y0, y1);
    double lx = std::min(a.x, b.x), hx = std::max(a.x, b.x), ly = std::min(a.y, b.y),
           hy = std::max(a.y, b.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        std::size_t c = static_cast<std::size_t>(y) * nx_ + x;
        for (std::int32_t i = start_[c]; i < start_[c + 1]; ++i) {
          std::int32_t e = items_[i];
          if (seen_[e] == stamp_) continue;
          seen_[e] = stamp_;
          // Disjoint bounding boxes cannot cross (a cheap test first: a dense boundary puts many
          // segments in a cell).
          const double* box = &box_[4 * e];
          if (box[1] < lx || box[0] > hx || box[3] < ly || box[2] > hy) continue;
          std::int32_t p = edges_[2 * e], q = edges_[2 * e + 1];
          if (p == u || p == v || q == u || q == v) continue;
          if (orient(a, b, p_[p]) * orient(a, b, p_[q]) < 0 &&
              orient(p_[p], p_[q], a) * orient(p_[p], p_[q], b) < 0)
            return true;
        }
      }
    return false;
  }

 private:
  // Grid cells covered by the bounding box of a-b, clamped to the grid. The cell of a coordinate
  // is monotone in it (rounded subtraction and product are), so two segments that meet have
  // bounding-box cell ranges that share a cell: no margin is needed.
  void span(const Point& a, const Point& b, int& x0, int& x1, int& y0, int& y1) const {
    auto cx = [&](double x) {
      return std::clamp(static_cast<int>(std::floor((x - lo_x_) * sx_)), 0, nx_ - 1);
    };
    auto cy = [&](double y) {
      return std::clamp(static_cast<int>(std::floor((y - lo_y_) * sy_)), 0, ny_ - 1);
    };
    x0 = cx(std::min(a.x, b.x)), x1 = cx(std::max(a.x, b.x));
    y0 = cy(std::min(a.y, b.y)), y1 = cy(std::max(a.y, b.y));
  }

  const Point* p_;
  std::vector<std::int32_t> edges_;
  double lo_x_ = 0, hi_x_ = 0, lo_y_ = 0, hi_y_ = 0, sx_ = 1, sy_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::int32_t> start_, items_;
  std::vector<double> box_;  // per segment: min x, max x, min y, max y
  std::vector<std::uint32_t> seen_;
  std::uint32_t stamp_ = 0;
};

}  // namespace optimaltin
