// Quadtree over a point array in Hilbert order, with incremental nearest-neighbour search.
//
// The spatial index of the MWT diamond test (Haas, SoCG 2018, §4.2). The tree is built on top of
// the array the pipeline works on (points already sorted by optimaltin::hilbert_order): the
// quadrants of the Hilbert grid are contiguous ranges of that order, so every node is a range
// begin..end of the array and nothing is copied. Node boxes are the tight bounding boxes of their
// points, which is all the searches rely on: a wrongly ordered array gives a slower tree, never a
// wrong answer. Cells holding more than a leaf's worth of points at the finest grid level are
// split by count.
//
// NearestNeighborSearch is Hjaltason & Samet's incremental search: one priority queue of nodes
// and points keyed by squared distance (to the box, resp. the point), so points come out in order
// of non-decreasing computed distance. Rounding is monotone, so a box's computed distance never
// exceeds that of a point inside it, nor that of a child box: keys popped never decrease. The
// caller may prune a node when it leaves the queue (only then: the caller's pruning state grows
// as the search goes on, and most queued nodes are never popped). A leaf's points are not queued
// one by one: when the leaf is opened they are sorted by distance into a side buffer, and the
// queue holds one cursor per opened leaf, keyed by the distance of the leaf's next point.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/predicates.hpp"

namespace optimaltin {

class MwtQuadtree {
 public:
  struct Node {
    double xmin, ymin, xmax, ymax;  // tight bounding box of the node's points
    std::uint32_t begin, end;       // the node's points are array positions begin .. end - 1
    std::uint32_t child;            // index of the first child (children are consecutive)
    std::uint32_t num_children;     // 0 for a leaf
  };

  static constexpr std::size_t kLeafSize = 12;

  MwtQuadtree() = default;
  // `points` must outlive the tree.
  MwtQuadtree(const Point* points, std::size_t n, std::size_t leaf_size = kLeafSize);

  const Point* points() const { return points_; }
  std::size_t size() const { return n_; }
  // nodes()[0] is the root when size() > 0.
  const std::vector<Node>& nodes() const { return nodes_; }

  // Calls visit(i) for every point i inside the closed box, in array order per leaf, until visit
  // returns false. Returns false iff stopped early.
  template <class Visit>
  bool for_each_in_box(double xmin, double ymin, double xmax, double ymax, Visit&& visit) const {
    return for_each_in_box(0, xmin, ymin, xmax, ymax, visit);
  }
  // The same within the subtree of node `root`; subtrees whose node `skip` returns true for are
  // left out (a caller's finer test than the box).
  template <class Visit>
  bool for_each_in_box(std::uint32_t root, double xmin, double ymin, double xmax, double ymax,
                       Visit&& visit) const {
    return for_each_in_box(root, xmin, ymin, xmax, ymax, visit,
                           [](const Node&) { return false; });
  }
  template <class Visit, class Skip>
  bool for_each_in_box(std::uint32_t root, double xmin, double ymin, double xmax, double ymax,
                       Visit&& visit, Skip&& skip) const;

 private:
  void build(std::uint32_t node, int level, const std::vector<std::uint32_t>& keys);

  const Point* points_ = nullptr;
  std::size_t n_ = 0, leaf_size_ = kLeafSize;
  std::vector<Node> nodes_;
};

// Squared distance from q to the closed box of `node` (0 inside), as computed in doubles.
inline double box_distance2(const MwtQuadtree::Node& b, const Point& q) {
  double dx = std::max({b.xmin - q.x, 0.0, q.x - b.xmax});
  double dy = std::max({b.ymin - q.y, 0.0, q.y - b.ymax});
  return dx * dx + dy * dy;
}

inline double distance2(const Point& a, const Point& b) {
  double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy;
}

class NearestNeighborSearch {
 public:
  explicit NearestNeighborSearch(const MwtQuadtree& tree) : tree_(tree) {}

  // Restarts the search from q (the queue's storage is reused).
  void start(const Point& q);

  // Next point in order of non-decreasing distance: index and computed squared distance. Before
  // each pop, before_pop(key) is told the key about to be popped (all later keys are >= key);
  // prune(node, key) is asked when a node other than the root is popped (true: discard it; key
  // is the node's computed squared box distance). Returns false when the queue is empty.
  template <class Prune, class BeforePop>
  bool next(std::int32_t& index, double& d2, Prune&& prune, BeforePop&& before_pop);
  bool next(std::int32_t& index, double& d2) {
    return next(index, d2, [](const MwtQuadtree::Node&, double) { return false; }, [](double) {});
  }

  // A lower bound on the keys of all points not yet returned (+infinity when none is left).
  double peek_key() const { return heap_.empty() ? INFINITY : heap_[0].key; }

  // The points not yet returned whose keys may be at most `limit`: calls node(index) for every
  // queued node with key <= limit (its points' keys are >= its key) and point(index) for every
  // point of an opened leaf not yet returned with key <= limit, until one returns false.
  // Returns false iff stopped early.
  template <class NodeVisit, class PointVisit>
  bool for_each_queued(double limit, NodeVisit&& node, PointVisit&& point) const {
    for (const Item& it : heap_) {
      if (!(it.key <= limit)) continue;
      if (it.ref & kCursor) {
        for (std::uint32_t pos = it.ref & ~kCursor; pos < it.end && leaf_[pos].d2 <= limit; ++pos)
          if (!point(static_cast<std::int32_t>(leaf_[pos].index))) return false;
      } else if (!node(it.ref)) {
        return false;
      }
    }
    return true;
  }

 private:
  struct Item {
    double key;
    std::uint32_t ref;  // node index, or position in leaf_ | kCursor
    std::uint32_t end;  // cursors: end of the leaf's run in leaf_
  };
  struct LeafPoint {
    double d2;
    std::uint32_t index;
  };
  static constexpr std::uint32_t kCursor = 0x80000000u;

  // Binary min-heap on key.
  void push(Item it) {
    std::size_t i = heap_.size();
    heap_.push_back(it);
    while (i > 0) {
      std::size_t p = (i - 1) / 2;
      if (!(it.key < heap_[p].key)) break;
      heap_[i] = heap_[p];
      i = p;
    }
    heap_[i] = it;
  }
  // Replaces the top by `it` (or removes it when `it` is null) and restores the heap.
  void replace_top(const Item* it) {
    Item x;
    if (it) {
      x = *it;
    } else {
      x = heap_.back();
      heap_.pop_back();
      if (heap_.empty()) return;
    }
    const std::size_t n = heap_.size();
    std::size_t i = 0;
    for (;;) {
      std::size_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && heap_[c + 1].key < heap_[c].key) ++c;
      if (!(heap_[c].key < x.key)) break;
      heap_[i] = heap_[c];
      i = c;
    }
    heap_[i] = x;
  }

  const MwtQuadtree& tree_;
  Point q_{0.0, 0.0};
  std::vector<Item> heap_;
  std::vector<LeafPoint> leaf_;
};

// ---------------------------------------------------------------------------------------------

template <class Visit, class Skip>
bool MwtQuadtree::for_each_in_box(std::uint32_t root, double xmin, double ymin, double xmax,
                                  double ymax, Visit&& visit, Skip&& skip) const {
  if (n_ == 0) return true;
  std::uint32_t stack[128];  // depth <= 16 grid levels + count splits of <= 2^31 points
  int top = 0;
  stack[top++] = root;
  while (top > 0) {
    const Node& b = nodes_[stack[--top]];
    if (b.xmin > xmax || b.xmax < xmin || b.ymin > ymax || b.ymax < ymin || skip(b)) continue;
    if (b.num_children == 0) {
      for (std::uint32_t i = b.begin; i < b.end; ++i) {
        const Point& p = points_[i];
        if (p.x >= xmin && p.x <= xmax && p.y >= ymin && p.y <= ymax &&
            !visit(static_cast<std::int32_t>(i)))
          return false;
      }
    } else {
      for (std::uint32_t c = 0; c < b.num_children; ++c) stack[top++] = b.child + c;
    }
  }
  return true;
}

inline void NearestNeighborSearch::start(const Point& q) {
  q_ = q;
  heap_.clear();
  leaf_.clear();
  if (tree_.size() > 0) push({box_distance2(tree_.nodes()[0], q), 0, 0});
}

template <class Prune, class BeforePop>
bool NearestNeighborSearch::next(std::int32_t& index, double& d2, Prune&& prune,
                                 BeforePop&& before_pop) {
  const std::vector<MwtQuadtree::Node>& nodes = tree_.nodes();
  const Point* points = tree_.points();
  while (!heap_.empty()) {
    const Item it = heap_[0];
    before_pop(it.key);
    if (it.ref & kCursor) {
      const std::uint32_t pos = it.ref & ~kCursor;
      index = static_cast<std::int32_t>(leaf_[pos].index);
      d2 = it.key;
      if (pos + 1 < it.end) {
        const Item nx{leaf_[pos + 1].d2, (pos + 1) | kCursor, it.end};
        replace_top(&nx);
      } else {
        replace_top(nullptr);
      }
      return true;
    }
    const MwtQuadtree::Node& b = nodes[it.ref];
    if (it.ref != 0 && prune(b, it.key)) {
      replace_top(nullptr);
      continue;
    }
    if (b.num_children == 0) {
      // Sort the leaf's points by (distance, index) into leaf_; one cursor enters the queue.
      const auto first = static_cast<std::uint32_t>(leaf_.size());
      for (std::uint32_t i = b.begin; i < b.end; ++i) {
        LeafPoint lp{distance2(points[i], q_), i};
        std::size_t j = leaf_.size();
        leaf_.push_back(lp);
        while (j > first && (lp.d2 < leaf_[j - 1].d2)) {
          leaf_[j] = leaf_[j - 1];
          --j;
        }
        leaf_[j] = lp;
      }
      const auto last = static_cast<std::uint32_t>(leaf_.size());
      if (last > first) {
        const Item cur{leaf_[first].d2, first | kCursor, last};
        replace_top(&cur);
      } else {
        replace_top(nullptr);
      }
    } else {
      bool replaced = false;
      for (std::uint32_t c = b.child; c < b.child + b.num_children; ++c) {
        const double k = box_distance2(nodes[c], q_);
        const Item ch{k, c, 0};
        if (!replaced) {
          replace_top(&ch);
          replaced = true;
        } else {
          push(ch);
        }
      }
      if (!replaced) replace_top(nullptr);
    }
  }
  return false;
}

}  // namespace optimaltin
