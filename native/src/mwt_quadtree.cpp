#include "optimaltin/mwt_quadtree.hpp"

#include <cmath>

#include "optimaltin/hilbert.hpp"

namespace optimaltin {

MwtQuadtree::MwtQuadtree(const Point* points, std::size_t n, std::size_t leaf_size)
    : points_(points), n_(n), leaf_size_(std::max<std::size_t>(1, leaf_size)) {
  if (n == 0) return;
  // The keys hilbert_order sorts by, so that a quadrant at every level is a contiguous range of
  // the sorted array.
  std::vector<std::uint32_t> keys = hilbert_keys(points, n);
  nodes_.reserve(n / leaf_size_ * 2 + 1);
  nodes_.push_back({0, 0, 0, 0, 0, static_cast<std::uint32_t>(n), 0, 0});
  build(0, 0, keys);
}

// Splits node's range by the Hilbert digit of `level` (skipping levels where all points share
// one quadrant), or into four equal counts below the finest level; then the box bottom-up.
void MwtQuadtree::build(std::uint32_t node, int level, const std::vector<std::uint32_t>& keys) {
  const std::uint32_t begin = nodes_[node].begin, end = nodes_[node].end;
  std::uint32_t split[5] = {begin, begin, begin, begin, end};
  std::uint32_t parts = 0;
  if (end - begin > leaf_size_) {
    for (; level < kHilbertLevels; ++level) {
      const int shift = 2 * (15 - level);
      // Sequential searches: the splits stay monotone even if the array is not sorted.
      for (std::uint32_t d = 1; d < 4; ++d)
        split[d] = static_cast<std::uint32_t>(
            std::partition_point(keys.begin() + split[d - 1], keys.begin() + end,
                                 [&](std::uint32_t k) { return ((k >> shift) & 3u) < d; }) -
            keys.begin());
      parts = 0;
      for (int d = 0; d < 4; ++d) parts += split[d + 1] > split[d];
      if (parts > 1) break;
    }
    if (level == kHilbertLevels) {  // one cell of the finest grid: split by count
      const std::uint32_t m = end - begin;
      for (std::uint32_t d = 1; d < 4; ++d) split[d] = begin + static_cast<std::uint32_t>(
                                                           std::uint64_t(m) * d / 4);
    } else {
      ++level;
    }
  }
  Node& self = nodes_[node];
  if (end - begin <= leaf_size_) {
    self.child = 0;
    self.num_children = 0;
    self.xmin = self.xmax = points_[begin].x;
    self.ymin = self.ymax = points_[begin].y;
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      self.xmin = std::min(self.xmin, points_[i].x);
      self.xmax = std::max(self.xmax, points_[i].x);
      self.ymin = std::min(self.ymin, points_[i].y);
      self.ymax = std::max(self.ymax, points_[i].y);
    }
    return;
  }
  const auto first = static_cast<std::uint32_t>(nodes_.size());
  std::uint32_t count = 0;
  for (int d = 0; d < 4; ++d)
    if (split[d + 1] > split[d]) {
      nodes_.push_back({0, 0, 0, 0, split[d], split[d + 1], 0, 0});
      ++count;
    }
  nodes_[node].child = first;
  nodes_[node].num_children = count;
  for (std::uint32_t c = first; c < first + count; ++c) build(c, level, keys);
  Node& b = nodes_[node];  // nodes_ may have grown
  b.xmin = b.ymin = INFINITY;
  b.xmax = b.ymax = -INFINITY;
  for (std::uint32_t c = first; c < first + count; ++c) {
    b.xmin = std::min(b.xmin, nodes_[c].xmin);
    b.xmax = std::max(b.xmax, nodes_[c].xmax);
    b.ymin = std::min(b.ymin, nodes_[c].ymin);
    b.ymax = std::max(b.ymax, nodes_[c].ymax);
  }
}

}  // namespace optimaltin
