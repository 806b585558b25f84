#include "optimaltin/mwt_crossings.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "optimaltin/parallel.hpp"

namespace optimaltin {

namespace {

// Boxes are exact min/max of input coordinates. Two segments that cross properly overlap with
// positive length on each axis: the crossing point is inside both ranges, strictly inside the
// range of a segment not parallel to that axis, and two segments parallel to one axis do not
// cross. So boxes that only touch (everywhere on a grid) are never refined.
struct Box {
  double x0, y0, x1, y1;
  bool meets(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  Box merged(const Box& o) const {
    return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
  }
};

constexpr std::size_t kLeaf = 8;

// One worker's findings: which segments it found crossed, and per tree node how many of the
// node's segments it has not. A pair of nodes whose segments are all known crossed has nothing
// left to tell: where nearly every segment crosses many others (points all around an empty
// region), the join stops early instead of visiting every pair of overlapping boxes.
struct Marks {
  std::vector<std::uint8_t>& crossed;
  std::vector<std::uint32_t> uncrossed;
};

// The hierarchy: a complete binary tree (node 1 the root, children 2v and 2v + 1) over
// `leaves` = a power of two leaves, leaf j holding segments kLeaf j .. kLeaf (j + 1) - 1.
class Join {
 public:
  Join(const Point* p, const std::vector<MwtEdge>& seg) : p_(p), seg_(seg) {
    const std::size_t ns = seg.size();
    leaves_ = 1;
    while (leaves_ * kLeaf < ns) leaves_ *= 2;
    const Box empty{INFINITY, INFINITY, -INFINITY, -INFINITY};  // meets nothing
    node_.assign(2 * leaves_, empty);
    for (std::size_t k = 0; k < ns; ++k) {
      Box& leaf = node_[leaves_ + k / kLeaf];
      leaf = leaf.merged(box_of(k));
    }
    for (std::size_t v = leaves_ - 1; v >= 1; --v) node_[v] = node_[2 * v].merged(node_[2 * v + 1]);
  }

  std::size_t leaves() const { return leaves_; }
  const Box& box(std::size_t v) const { return node_[v]; }
  // Marks with nothing found yet (crossed must be all zero).
  Marks fresh(std::vector<std::uint8_t>& crossed) const {
    Marks m{crossed, std::vector<std::uint32_t>(2 * leaves_, 0)};
    for (std::size_t k = 0; k < seg_.size(); ++k) ++m.uncrossed[leaves_ + k / kLeaf];
    for (std::size_t v = leaves_ - 1; v >= 1; --v)
      m.uncrossed[v] = m.uncrossed[2 * v] + m.uncrossed[2 * v + 1];
    return m;
  }

  // Pairs inside subtree v.
  void self(std::size_t v, Marks& m) const {
    if (m.uncrossed[v] == 0) return;
    if (v >= leaves_) return test_leaves(v, v, m);
    self(2 * v, m);
    self(2 * v + 1, m);
    join(2 * v, 2 * v + 1, m);
  }
  // Pairs with one segment in subtree a, the other in subtree b (a != b, same depth).
  void join(std::size_t a, std::size_t b, Marks& m) const {
    if (!node_[a].meets(node_[b]) || (m.uncrossed[a] == 0 && m.uncrossed[b] == 0)) return;
    if (a >= leaves_) return test_leaves(a, b, m);
    for (std::size_t x = 2 * a; x <= 2 * a + 1; ++x)
      for (std::size_t y = 2 * b; y <= 2 * b + 1; ++y) join(x, y, m);
  }

 private:
  void mark(std::size_t k, Marks& m) const {
    if (m.crossed[k]) return;
    m.crossed[k] = 1;
    for (std::size_t v = leaves_ + k / kLeaf; v >= 1; v /= 2) --m.uncrossed[v];
  }
  void test_leaves(std::size_t a, std::size_t b, Marks& m) const {
    const std::vector<std::uint8_t>& crossed = m.crossed;
    const std::size_t ns = seg_.size();
    const std::size_t a0 = (a - leaves_) * kLeaf, a1 = std::min(a0 + kLeaf, ns);
    const std::size_t b0 = (b - leaves_) * kLeaf, b1 = std::min(b0 + kLeaf, ns);
    Box boxes[kLeaf];  // of b's segments, each used by every segment of a
    for (std::size_t l = b0; l < b1; ++l) boxes[l - b0] = box_of(l);
    for (std::size_t k = a0; k < a1; ++k) {
      const MwtEdge e = seg_[k];
      const Box q = box_of(k);
      for (std::size_t l = a == b ? k + 1 : b0; l < b1; ++l) {
        if (crossed[k] && crossed[l]) continue;
        const MwtEdge f = seg_[l];
        if (f.s == e.s || f.s == e.t || f.t == e.s || f.t == e.t || !boxes[l - b0].meets(q))
          continue;
        const Point &ea = p_[e.s], &eb = p_[e.t], &fa = p_[f.s], &fb = p_[f.t];
        if (orient_filtered(ea, eb, fa) * orient_filtered(ea, eb, fb) < 0 &&
            orient_filtered(fa, fb, ea) * orient_filtered(fa, fb, eb) < 0)
          mark(k, m), mark(l, m);
      }
    }
  }

  // Computed when needed: storing them would take 32 bytes per segment.
  Box box_of(std::size_t k) const {
    const Point &a = p_[seg_[k].s], &b = p_[seg_[k].t];
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)};
  }

  const Point* p_;
  const std::vector<MwtEdge>& seg_;
  std::vector<Box> node_;  // per tree node
  std::size_t leaves_ = 1;
};

}  // namespace

std::vector<std::uint8_t> crossed_segments(const Point* points,
                                           const std::vector<MwtEdge>& segments,
                                           unsigned threads,
                                           const std::function<void(double)>& tick) {
  const std::size_t ns = segments.size();
  std::vector<std::uint8_t> crossed(ns, 0);
  if (ns < 2) return crossed;
  const Join tree(points, segments);

  // Tasks: the pairs (a, b), a <= b, of nodes at one depth (up to 256 of them) whose boxes meet;
  // a == b stands for the pairs inside a. Together they cover every pair of segments once.
  const std::size_t width = std::min<std::size_t>(tree.leaves(), 256);
  struct Task {
    std::uint32_t a, b;
  };
  std::vector<Task> tasks;
  for (std::size_t a = width; a < 2 * width; ++a)
    for (std::size_t b = a; b < 2 * width; ++b)
      if (a == b || tree.box(a).meets(tree.box(b)))
        tasks.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)});

  const unsigned nt =
      std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(tasks.size())));
  std::vector<std::vector<std::uint8_t>> marks(nt);
  std::atomic<std::size_t> next{0};
  run_on_threads(nt, [&](unsigned w, const std::atomic<bool>& stop) {
    if (w != 0) marks[w].assign(ns, 0);
    Marks mine = tree.fresh(w == 0 ? crossed : marks[w]);
    if (w == 0 && tick) tick(0.0);  // however the tasks fall, a cancel is seen
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) return;
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= tasks.size()) return;
      if (tasks[i].a == tasks[i].b)
        tree.self(tasks[i].a, mine);
      else
        tree.join(tasks[i].a, tasks[i].b, mine);
      if (w == 0 && tick) tick(static_cast<double>(i) / static_cast<double>(tasks.size()));
    }
  });
  for (unsigned w = 1; w < nt; ++w)
    for (std::size_t k = 0; k < ns; ++k) crossed[k] |= marks[w][k];
  return crossed;
}

}  // namespace optimaltin
