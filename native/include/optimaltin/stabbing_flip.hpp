// Flip heuristic for a low stabbing number (Alvarez, Fekete & Schmidt, "Computing triangulations
// with minimum stabbing number", §4.2), and the stab-load bookkeeping shared with the greedy.
//
// Definitions (stabs.hpp): load(S) = number of triangulation edges crossing stab S; the stabbing
// number M is the largest load over the stabs of both axes.
//
// Algorithm: the loads of each axis live in a segment tree with lazy range add and range
// maximum; a flip lowers a stab at load M iff a part of ab's ranges outside cd's has maximum M.
// Flipping edge ab of the strictly convex quad
// a, c, b, d into cd adds -1 on the gap ranges of ab and +1 on those of cd (stabs.hpp).
//   Phase 1 move: every stab whose load increases stays <= M - 1 and at least one stab at load M
//   decreases, so (M, number of stabs at M) strictly decreases lexicographically.
//   Phase 2 move (only when phase 1 has none): no load increases (the ranges of cd lie inside
//   those of ab on both axes) and |cd| < |ab|; then back to phase 1.
// The potential (M, #stabs at M, total edge length) strictly decreases, so the loop terminates;
// it stops when no edge has a move of either phase.
// Work lists: a phase 1 move must lower a stab at load M, so a sweep walks each stab at load M
// along the line from the hull edge it crosses (hull edges never flip), O(M) triangles, trying
// the edges whose flip leaves it, and stops at the first move made (a flip lowers a stab by at
// most one, so its other edges are stale then). After every flip the quad's edges are queued
// and tried. Sweeps repeat while flips may have enabled moves elsewhere; a sweep without a flip
// has tried every possible phase 1 move. Phase 2 moves depend on the quad alone, so their
// queue (all edges, then the quads of flips) is exact; a phase 2 move needs a new sweep only if
// it lowers a stab at load M - 1 (which may unblock a phase 1 move).
// With k >= 0 both new triangles of a flip must have order <= k (order_walk.hpp over the
// Delaunay triangulation `dt`, early stop past k).
//
// Cost: O(log n) per tried edge (a few range maxima), O(M) per walked stab; in practice about
// one walk per phase 1 flip. Triangles are stored internally in Hilbert order of their
// centroids so that walks stay in cache; the result is returned in the input's slots.
// Exactness: convexity by exact orient; crossing and containment of gap ranges by comparing
// input coordinates (ranks); with containment on both axes |cd| <= |ab| holds exactly, with
// equality iff the ranges are equal on both axes (cd is then the other diagonal of ab's bounding
// box), so the length test is decided on ranks too; orders by exact incircle. Deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "optimaltin/delaunay.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"
#include "optimaltin/stabs.hpp"

namespace optimaltin {

// Integer array with range add and range maximum.
// Bottom-up segment tree without push-down: a node's pending add applies to its whole subtree,
// and its maximum includes it. O(log n) per operation; O(n) memory.
class RangeAddMax {
 public:
  static constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::min() / 2;

  explicit RangeAddMax(const std::vector<std::int32_t>& initial);

  std::size_t size() const { return n_; }
  // Adds `by` to entries [lo, hi).
  void add(std::int32_t lo, std::int32_t hi, std::int32_t by);
  // Maximum over [lo, hi), kNone if empty.
  std::int32_t max(std::int32_t lo, std::int32_t hi) const;
  std::int32_t max() const { return n_ ? node_[1].max : kNone; }
  std::int32_t value(std::int32_t i) const;
  // Calls f(i) for each entry equal to v, in increasing i. Subtrees whose maximum is below v are
  // skipped, so for v = max() this costs O((reported + 1) log n).
  template <class F>
  void for_each_equal(std::int32_t v, F&& f) const {
    if (n_) each_equal(1, 0, static_cast<std::int32_t>(leaves_), v, f);
  }

 private:
  void pull(std::size_t node);
  template <class F>
  void each_equal(std::size_t node, std::int32_t l, std::int32_t r, std::int32_t v, F& f) const {
    if (node_[node].max < v) return;
    if (r - l == 1) {
      if (node_[node].max == v) f(l);
      return;
    }
    std::int32_t mid = (l + r) / 2, below = v - node_[node].add;
    each_equal(2 * node, l, mid, below, f);
    each_equal(2 * node + 1, mid, r, below, f);
  }

  std::size_t n_ = 0, leaves_ = 1;
  // Per node: the subtree maximum (including the node's own pending add) and that add,
  // side by side so that a query touches one cache line per node.
  struct Node {
    std::int32_t max, add;
  };
  std::vector<Node> node_;
};

// Load of every stab of `axis` in triangulation t (edges counted once). O(n + m) by a difference
// array over the gap ranges.
std::vector<std::int32_t> stab_loads(const StabAxis& axis, const Triangulation& t);

// Largest load over the stabs of both axes.
std::int32_t stabbing_number(const Point* points, std::size_t n, const Triangulation& t);

// Counters of a run, and the final loads read back from the segment trees (for checks).
struct StabbingFlipStats {
  std::int32_t start_stabbing = 0, final_stabbing = 0;
  std::size_t phase1_flips = 0, phase2_flips = 0, sweeps = 0, walked_stabs = 0, evaluated = 0;
  std::vector<std::int32_t> loads[2];  // [0] vertical stabs (x gaps), [1] horizontal (y gaps)
};

// `start`: any triangulation of all n points (ccw non-degenerate triangles, consistent twins,
// -1 on the hull); k = -1 (no order restriction) or k >= 0 with `dt` the Delaunay triangulation
// of the points; otherwise std::invalid_argument. Returns a triangulation of the same points with
// the same hull and number of triangles and a stabbing number <= that of `start`; with k >= 0
// every triangle created by a flip has order <= k. Deterministic. Canceled when `progress` asks.
Triangulation stabbing_flip(const Point* points, std::size_t n, const Triangulation& start, int k,
                            const Triangulation* dt, Progress& progress,
                            StabbingFlipStats* stats = nullptr);

}  // namespace optimaltin
