#include "optimaltin/mwt_lmt.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <numeric>
#include <thread>

#include "optimaltin/mwt_crossings.hpp"
#include "optimaltin/mwt_faces.hpp"
#include "optimaltin/parallel.hpp"

namespace optimaltin {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

constexpr EdgeStatus kImp = EdgeStatus::Impossible;

// Maps a sub-stage's fraction into [lo, hi] of this stage's progress.
struct Ticker {
  Progress* progress = nullptr;
  double lo = 0, hi = 1;
  void operator()(double f) const {
    if (progress) progress->tick(lo + (hi - lo) * f);
  }
};

// Sign of |ab|^2 - |cd|^2, exact. Each computed square sum has a relative error below 4 eps
// (a rounded difference, a square, a sum of non-negative terms), so a difference larger than
// 2e-15 (l + r) is decided; the rest (and anything near under- or overflow) goes to CGAL.
int compare_squared(const Point& a, const Point& b, const Point& c, const Point& d) {
  double abx = b.x - a.x, aby = b.y - a.y, cdx = d.x - c.x, cdy = d.y - c.y;
  double l = abx * abx + aby * aby, r = cdx * cdx + cdy * cdy;
  double sum = l + r, bound = 2e-15 * sum;
  if (sum > 1e-250 && sum < 1e250) {
    if (l - r > bound) return 1;
    if (r - l > bound) return -1;
  }
  return static_cast<int>(detail::Kernel().compare_distance_2_object()(
      detail::cgal(a), detail::cgal(b), detail::cgal(c), detail::cgal(d)));
}

// Diagonal a-b of the quadrilateral with apexes l (left of a->b) and r (right) is locally
// minimal: the quadrilateral is not strictly convex (a, b not strictly on opposite sides of the
// line l r, so the flip is not a triangulation) or |ab| <= |lr|.
bool locally_minimal(const Point& a, const Point& b, const Point& l, const Point& r) {
  int oa = orient_filtered(l, r, a), ob = orient_filtered(l, r, b);
  if (oa == 0 || ob == 0 || oa == ob) return true;
  return compare_squared(a, b, l, r) <= 0;
}

// Triangle enumeration (Advance, Haas Algorithm 1, written as a merge with an explicit rule).
//
// For half-edge h = s->t let L = the points strictly left of s->t. The i-list is the edges out of
// s after h in counter-clockwise order up to the first one strictly right of s->t: the targets in
// L by increasing angle at s, alpha_s (plus possibly one edge pointing away from t, on the line).
// The j-list is the edges out of t after the direction s->t up to t->s exclusive: the targets in
// L by decreasing angle at t, alpha_t (strictly: an edge contains no point, so no two targets of
// t share a ray). jstart[h] is the first j-list edge, jstart[twin h] the end of the i-list.
// Rule, at cursors (i, j) with targets a, b: if a == b report the triangle (s, t, a); else if a
// is strictly left of t->b (alpha_t(a) < alpha_t(b)) advance j, else advance i.
//
// Claim: every u with triangle s t u empty and s->u, t->u in the graph is reported.
// Proof: let I_u, J_u be its positions. Invariant: i <= I_u and j <= J_u for every such u not yet
// reported (true at the start). A step from (i, j) != (I_u, J_u) keeps it for u:
//  - i = I_u, j < J_u: b precedes u in the j-list, so alpha_t(u) < alpha_t(b): u is strictly left
//    of t->b and the rule advances j.
//  - j = J_u, i < I_u: a precedes u in the i-list, so a is in L (the edge on the line comes
//    last) with alpha_s(a) < alpha_s(u): strictly right of s->u. Were a strictly left of t->u
//    it would lie inside the counter-clockwise triangle s t u, which is empty. So it is not and
//    the rule advances i. (An i-loop "advance while not left" without the equality test
//    would step past u here whenever j reached J_u first: the test comes before every step.)
//  - otherwise either advance is fine. After reporting u the search resumes at (I_u + 1, J_u);
//    every other u' has I_u' >= I_u and I_u' != I_u, so it keeps the invariant.
// A list ends only past every I_u (resp. J_u), so nothing is missed. The argument uses only the
// positions and the emptiness of s t u, not which edges are in the lists or their statuses, so
// it holds for any candidate set, with cursors stored across status changes (resumed search).
// Reported triangles may be non-empty when the graph lacks edges; with every point-free segment
// in the graph they are exactly the empty ones (a point inside s t u yields an empty triangle
// s t p reported first with j = J_p > J_u, and j never decreases).
class Scanner {
 public:
  Scanner(const MwtGraph& g, const Point* p, const Ticker& tick = {}, unsigned threads = 1)
      : g_(g), p_(p), jstart_(g.num_halfedges()) {
    // Two pointers per vertex v: for its k-th edge v->a, the first later edge (cyclically) that
    // is strictly right of v->a; it only moves forward with k (the edges between keep being in
    // the half-turn after the next v->a). That edge starts the j-list of a->v. Vertex ranges
    // run on `threads` threads: each vertex writes the slots of its own edges' twins only.
    const std::size_t n = g.num_points;
    const unsigned nt =
        std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(n / 1024 + 1)));
    run_on_threads(nt, [&](unsigned w, const std::atomic<bool>& stop) {
      const std::size_t lo = n * w / nt, hi = n * (w + 1) / nt;
      for (std::size_t v = lo; v < hi; ++v) {
        if ((v & 1023) == 0 && stop.load(std::memory_order_relaxed)) return;
        std::uint32_t b = g.first[v], d = g.first[v + 1] - b;
        std::uint32_t q = 1;
        auto wrap = [d](std::uint32_t x) { return x < d ? x : x - d; };  // x % d for x < 2 d
        for (std::uint32_t k = 0; k < d; ++k) {
          q = std::max(q, k + 1);
          const Point& o = p_[v];
          const Point& a = p_[g.target[b + k]];
          while (q < k + d && orient_filtered(o, a, p_[g.target[b + wrap(q)]]) >= 0) ++q;
          jstart_[g.twin[b + k]] = b + wrap(q);  // q == k + d: none, the j-list of a->v is empty
        }
        if (w == 0) tick(static_cast<double>(v - lo) / static_cast<double>(hi - lo));
      }
    });
  }

  std::uint32_t next(std::uint32_t x, std::int32_t v) const {
    return x + 1 == g_.first[v + 1] ? g_.first[v] : x + 1;
  }
  std::int32_t source(std::uint32_t h) const { return g_.target[g_.twin[h]]; }
  const std::vector<std::uint32_t>& jstarts() const { return jstart_; }
  // Cursors at the start of h's enumeration.
  void start(std::uint32_t h, std::uint32_t& i, std::uint32_t& j) const {
    i = next(h, source(h));
    j = jstart_[h];
  }
  // Moves (i, j) to the next reported triangle (staying if already at one); false at the end.
  // Bounds and the current points are kept in locals (the cursors may alias the graph arrays).
  bool seek(std::uint32_t h, std::int32_t s, std::int32_t t, std::uint32_t& ci,
            std::uint32_t& cj) const {
    const std::uint32_t iend = jstart_[g_.twin[h]], jend = g_.twin[h];
    const std::uint32_t sb = g_.first[s], se = g_.first[s + 1];
    const std::uint32_t tb = g_.first[t], te = g_.first[t + 1];
    const std::int32_t* target = g_.target.data();
    std::uint32_t i = ci, j = cj;
    bool found = false;
    if (i != iend && j != jend) {
      const Point pt = p_[t];
      std::int32_t a = target[i], b = target[j];
      Point pa = p_[a], pb = p_[b];
      for (;;) {
        if (a == b) {
          found = true;
          break;
        }
        if (orient_filtered(pt, pb, pa) > 0) {
          if (++j == te) j = tb;
          if (j == jend) break;
          b = target[j];
          pb = p_[b];
        } else {
          if (++i == se) i = sb;
          if (i == iend) break;
          a = target[i];
          pa = p_[a];
        }
      }
    }
    ci = i;
    cj = j;
    return found;
  }

 private:
  const MwtGraph& g_;
  const Point* p_;
  std::vector<std::uint32_t> jstart_;
};

// Where each (side edge, apex) search of LMT+ stopped: open addressing, linear probing.
class SupportCache {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;  // the search failed
  struct Entry {
    std::uint64_t key;
    std::uint32_t i, j;
  };
  // The entry of `key`; a new one (fresh = true) is empty until the caller fills it.
  Entry& at(std::uint64_t key, bool* fresh) {
    if (2 * (size_ + 1) > table_.size()) grow();
    std::size_t mask = table_.size() - 1, slot = hash(key) & mask;
    while (table_[slot].key != kEmpty && table_[slot].key != key) slot = (slot + 1) & mask;
    if (table_[slot].key == kEmpty) {
      table_[slot] = {key, kNone, kNone};
      ++size_;
      *fresh = true;
    }
    return table_[slot];
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static std::size_t hash(std::uint64_t key) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20);
  }
  void grow() {
    std::vector<Entry> old(std::max<std::size_t>(1024, 2 * table_.size()), {kEmpty, 0, 0});
    old.swap(table_);
    std::size_t mask = table_.size() - 1;
    for (const Entry& e : old)
      if (e.key != kEmpty) {
        std::size_t slot = hash(e.key) & mask;
        while (table_[slot].key != kEmpty) slot = (slot + 1) & mask;
        table_[slot] = e;
      }
  }
  std::vector<Entry> table_;
  std::size_t size_ = 0;
};

class Lmt {
 public:
  Lmt(MwtGraph& g, const Point* p, const Ticker& tick, unsigned threads = 1)
      : g_(g), p_(p), scan_(g, p, tick, threads), ci_(g.num_halfedges()),
        cj_(scan_.jstarts()), state_(g.num_halfedges(), kUnvisited) {
    // Each search starts where scan_.start() does: i at the next edge out of the source
    // (cyclically), j at the j-list's start.
    std::iota(ci_.begin(), ci_.end(), 1u);
    for (std::size_t v = 0; v < g.num_points; ++v)
      if (g.first[v + 1] > g.first[v]) ci_[g.first[v + 1] - 1] = g.first[v];
  }

  // LMT+ remembers side-edge searches over lists of this many edges or more: short ones cost
  // less than the table (on fl3795, from 128 on, LMT+ takes half the time; on pla85900 the
  // table takes 38 MB).
  void remember_from(std::uint32_t list_length) { remembered_list_length_ = list_length; }

  void loop(bool plus, const Ticker& tick) {
    start_loop(plus);
    const std::uint32_t m = static_cast<std::uint32_t>(g_.num_halfedges());
    const auto n = static_cast<std::int32_t>(g_.num_points);
    for (std::int32_t v = 0; v < n; v += kBlock) {
      const std::int32_t end = std::min(n, v + kBlock);
      for (const auto& [length, h] : longest_first(v, end, 0, n, scratch_)) run(h, scratch_);
      tick(static_cast<double>(g_.first[end]) / m);
    }
  }

  // The same on `leaves` >= 2 workers, Haas §4.4 (see below). Returns the number of edges that
  // bubbled up to the root. Precondition for the plain loop: no edge visited yet.
  std::size_t loop_parallel(bool plus, unsigned leaves, const Ticker& tick) {
    start_loop(plus);
    if (plus) two_edge_reach();
    Shared sh{tick, {}, {}, static_cast<double>(g_.num_halfedges())};
    std::size_t root = 0;
    node(0, static_cast<std::int32_t>(g_.num_points), leaves, true, sh, &root);
    return root;
  }

 private:
  enum : std::uint8_t { kUnvisited, kCertified, kStacked, kDead };

  bool is_hull(std::uint32_t h) const { return g_.hull[h] || g_.hull[g_.twin[h]]; }

  // LMT+ checks again the edges its plain run certified (a certificate of LMT is not one of
  // LMT+).
  void start_loop(bool plus) {
    plus_ = plus;
    if (plus)
      for (std::uint8_t& st : state_)
        if (st == kCertified) st = kUnvisited;
  }

  // May the worker owning vertices [lo, hi) process edge h (see the parallel loop below)?
  bool owns(std::uint32_t h, std::int32_t lo, std::int32_t hi) const {
    if (lo == 0 && static_cast<std::size_t>(hi) == g_.num_points) return true;  // the root
    const std::int32_t s = scan_.source(h), t = g_.target[h];
    if (!plus_) return lo <= std::min(s, t) && std::max(s, t) < hi;
    return lo <= std::min(reach_lo_[s], reach_lo_[t]) && std::max(reach_hi_[s], reach_hi_[t]) < hi;
  }

  // reach_lo_/reach_hi_: one hop from each vertex, then one more over the one-hop bounds.
  void two_edge_reach() {
    const std::size_t n = g_.num_points;
    auto hop = [&](auto&& lo_of, auto&& hi_of, std::vector<std::int32_t>& lo_out,
                   std::vector<std::int32_t>& hi_out) {
      lo_out.resize(n), hi_out.resize(n);
      for (std::size_t v = 0; v < n; ++v) {
        std::int32_t lo = lo_of(v), hi = hi_of(v);
        for (std::uint32_t x = g_.first[v]; x < g_.first[v + 1]; ++x)
          if (g_.status[x] != kImp)
            lo = std::min(lo, lo_of(g_.target[x])), hi = std::max(hi, hi_of(g_.target[x]));
        lo_out[v] = lo, hi_out[v] = hi;
      }
    };
    auto self = [](std::size_t v) { return static_cast<std::int32_t>(v); };
    std::vector<std::int32_t> lo1, hi1;
    hop(self, self, lo1, hi1);
    hop([&](std::size_t v) { return lo1[v]; }, [&](std::size_t v) { return hi1[v]; }, reach_lo_,
        reach_hi_);
  }

  // Per worker: the certificate search's scratch and the stack of edges to re-check.
  struct Cursor {
    std::uint32_t i, j;
    std::int8_t supported;  // LMT+: its side edges' test, -1 until made (statuses are fixed
                            // during one certificate search)
  };
  struct Scratch {
    std::vector<Cursor> inner;
    std::vector<std::uint32_t> stack;
    std::vector<std::pair<double, std::uint32_t>> block;  // (-squared length, half-edge)
    // LMT+ only: where side-edge searches stopped, and per-vertex marks.
    SupportCache support;
    std::vector<std::uint32_t> mark;
    std::uint32_t stamp = 0;
  };

  // The order in which the loops first process the edges. Any order gives the same statuses
  // (the fixed-point argument below), but not the same work: an edge certified before an edge
  // of its certificate dies is checked again. Long edges are the ones that die, so each block
  // of kBlock consecutive sources (a compact region in Hilbert order, which keeps the locality
  // Haas found a global sort by length to destroy) is taken longest first. At 2e5 uniform
  // points this cuts the certificate searches from 4.50 M to 2.59 M.
  static constexpr std::int32_t kBlock = 256;

  // The unvisited Possible primary edges out of sources [lo, hi) that the worker owning
  // vertices [own_lo, own_hi) may process, longest first (ties by half-edge), as
  // (-squared length, half-edge); the others are appended to `cut`.
  const std::vector<std::pair<double, std::uint32_t>>& longest_first(
      std::int32_t lo, std::int32_t hi, std::int32_t own_lo, std::int32_t own_hi, Scratch& w,
      std::vector<std::uint32_t>* cut = nullptr) {
    auto& lengths = w.block;
    lengths.clear();
    for (std::int32_t v = lo; v < hi; ++v)
      for (std::uint32_t h = g_.first[v]; h < g_.first[v + 1]; ++h) {
        if (h > g_.twin[h] || g_.status[h] != EdgeStatus::Possible || state_[h] != kUnvisited)
          continue;
        if (!owns(h, own_lo, own_hi)) {
          cut->push_back(h);
          continue;
        }
        const std::int32_t t = g_.target[h];
        const double dx = p_[t].x - p_[v].x, dy = p_[t].y - p_[v].y;
        lengths.push_back({-(dx * dx + dy * dy), h});
      }
    std::sort(lengths.begin(), lengths.end());
    return lengths;
  }

  // Processes h, then everything its processing stacks.
  void run(std::uint32_t h, Scratch& w) {
    process(h, w);
    while (!w.stack.empty()) {
      std::uint32_t q = w.stack.back();
      w.stack.pop_back();
      process(q, w);
    }
  }

  // ---- Parallel loops (Haas §4.4) -------------------------------------------------------------
  //
  // The vertices are in Hilbert order, so a contiguous index range is a compact region. The range
  // is split recursively in two (balanced by half-edge count) down to `leaves` leaves; the two
  // halves of a node run concurrently (the right one on a new std::thread), then the node itself
  // processes, with its own scratch and stack, the edges its children passed up that it owns
  // (owns()), and passes the others up. A leaf scans its sources and processes the edges it
  // owns, passing the rest (cut edges) up. So an edge is processed (first, and on every restack)
  // by a node that owns it at that time, and concurrent workers own disjoint vertex ranges.
  //
  // Plain loop: a node owns the edges with both ends in its range. No locks: processing
  // e = s t reads the statuses, targets and cursors of edges incident to s or t, and writes only
  //  - ci_/cj_ of e and its twin, state_[e], status of e and its twin: e is the worker's own;
  //  - restack(): state_[r] (and the worker's own stack) for a certified r incident to s or t. An
  //    edge is kCertified only after it was processed, and an edge incident to an owned vertex
  //    that has been processed has both ends in the worker's range (it was processed by this
  //    node or a finished descendant; a cut edge of this node is still kUnvisited, is not pushed,
  //    and is processed in full later by an ancestor). So r is the worker's own too, and a
  //    restacked edge of a finished child is processed here, on this node's stack.
  // Every edge read is incident to an owned vertex, so no other worker writes it concurrently
  // (it would have to own that vertex); a certificate test thus sees a consistent snapshot.
  //
  // LMT+: a node owns the edges whose ends' two-edge neighbourhoods (over the edges not
  // Impossible when LMT+ starts: the others never change) lie in its range; call these
  // vertices N2(e). Processing e = s t reads, beyond the plain loop's, the side edges' searches
  // (edges incident to an apex u, a neighbour of s and t), and restack_plus() reads and writes
  // state_ and reads the cursors of edges incident to s, t and their common neighbours. All of
  // these edges that can change have both ends in N2(e), so in the worker's range. A certified r
  // incident to such a u was processed by this node or a finished descendant (a concurrent
  // worker owning r would own u), so r, pushed here, is the worker's own as above. The memo of
  // side-edge searches and the vertex marks are per worker (Scratch). Children's writes are
  // visible to the parent through std::thread::join.
  //
  // Same result as the sequential loop, whatever the split: the certificate test of an edge
  // (over the triangles the enumeration reports, which depend on the graph only, not on the
  // statuses) is monotone in the set S of non-Impossible edges, so the operator F(S) = {hull
  // edges} + {e in S with a certificate within S} is monotone and has a greatest fixed point G
  // below the initial set. Any order that removes only edges with no certificate within the
  // current S, and stops when every edge of S has one, ends at G: an edge of G always has its
  // certificate within G, a subset of S by induction, so it is never removed; and the end set
  // is a fixed point, hence a subset of G. Both loops do exactly that (resumed searches skip only
  // pairs that were invalid and stay invalid; a certified edge is re-checked whenever an edge of
  // its certificate dies; every edge is processed at least once), so the statuses are equal.
  // Only the resting cursors may differ; LMT+ resumes from them, which is equally valid (a pair
  // invalid for LMT is invalid for LMT+, which is monotone too), so its result is equal as well.

  struct Shared {
    const Ticker& tick;
    std::atomic<bool> cancel;        // set when a worker threw: the others stop early
    std::atomic<std::size_t> done;   // half-edges scanned by the leaves (progress)
    double total;
  };

  // Runs the subtree over vertices [lo, hi) with k leaves; returns the edges it passes up
  // (primary half-edges, source in range, target >= hi). `main`: on the calling thread, which
  // alone ticks the progress (Progress is not thread-safe; a cancel throws from there).
  std::vector<std::uint32_t> node(std::int32_t lo, std::int32_t hi, unsigned k, bool main,
                                  Shared& sh, std::size_t* root) {
    Scratch w;
    std::vector<std::uint32_t> up;
    if (k <= 1) {
      for (std::int32_t v = lo; v < hi; v += kBlock) {
        if (sh.cancel.load(std::memory_order_relaxed)) return {};
        const std::int32_t end = std::min(hi, v + kBlock);
        // The edges it does not own (cut edges) are passed up.
        for (const auto& [length, h] : longest_first(v, end, lo, hi, w, &up)) run(h, w);
        std::size_t d = sh.done.fetch_add(g_.first[end] - g_.first[v],
                                          std::memory_order_relaxed);
        if (main) sh.tick(static_cast<double>(d) / sh.total);
      }
      return up;
    }
    // Split where the half-edges divide in proportion to the leaves, each side keeping at
    // least one vertex per leaf.
    const unsigned kl = (k + 1) / 2, kr = k - kl;
    const std::uint64_t want =
        g_.first[lo] + static_cast<std::uint64_t>(g_.first[hi] - g_.first[lo]) * kl / k;
    std::int32_t mid = static_cast<std::int32_t>(
        std::lower_bound(g_.first.begin() + lo, g_.first.begin() + hi, want) - g_.first.begin());
    mid = std::max(lo + static_cast<std::int32_t>(kl),
                   std::min(mid, hi - static_cast<std::int32_t>(kr)));
    std::vector<std::uint32_t> right;
    std::exception_ptr error;
    std::thread th([&] {
      try {
        right = node(mid, hi, kr, false, sh, nullptr);
      } catch (...) {
        error = std::current_exception();
        sh.cancel = true;
      }
    });
    try {
      up = node(lo, mid, kl, main, sh, nullptr);
    } catch (...) {
      sh.cancel = true;
      th.join();
      throw;
    }
    th.join();
    if (error) std::rethrow_exception(error);
    if (sh.cancel) return {};  // the thread that threw rethrows on its way up
    up.insert(up.end(), right.begin(), right.end());
    if (root) *root = up.size();
    std::size_t keep = 0;
    for (std::size_t k2 = 0; k2 < up.size(); ++k2) {
      const std::uint32_t h = up[k2];
      if (!owns(h, lo, hi)) {
        up[keep++] = h;  // still a cut edge: pass it up
        continue;
      }
      if (sh.cancel.load(std::memory_order_relaxed)) return {};
      if (g_.status[h] == EdgeStatus::Possible && state_[h] == kUnvisited) run(h, w);
      if (main) sh.tick(static_cast<double>(sh.done.load(std::memory_order_relaxed)) / sh.total);
    }
    up.resize(keep);
    return up;
  }

  void process(std::uint32_t e, Scratch& w) {
    if (certificate(e, w)) {
      state_[e] = kCertified;
      return;
    }
    state_[e] = kDead;
    g_.status[e] = g_.status[g_.twin[e]] = kImp;
    if (plus_)
      restack_plus(e, w);
    else
      restack(e, w);
  }

  void push(std::uint32_t x, Scratch& w) {
    std::uint32_t r = std::min(x, g_.twin[x]);
    if (state_[r] != kCertified || g_.status[r] != EdgeStatus::Possible) return;
    state_[r] = kStacked;
    w.stack.push_back(r);
  }

  // e = s->t died: the certified edges whose certificate contains it are incident to s (resp. t)
  // with apex t (resp. s); their cursors sit at the certificate.
  void restack(std::uint32_t e, Scratch& w) {
    std::int32_t s = scan_.source(e), t = g_.target[e];
    for (int side = 0; side < 2; ++side, std::swap(s, t))
      for (std::uint32_t x = g_.first[s]; x < g_.first[s + 1]; ++x) {
        std::uint32_t r = std::min(x, g_.twin[x]);
        if (state_[r] == kCertified &&
            (g_.target[ci_[r]] == t || g_.target[ci_[g_.twin[r]]] == t))
          push(r, w);
      }
  }

  // LMT+: a certificate of e' = (a, b) also involves, per side edge (a or b, c), a triangle
  // (a or b, c, y); a dead edge s t can be one of its edges only if it is incident to a or b, or
  // if it is c y, and then a (or b) is a common neighbour of s and t. So the certified edges to
  // re-check are among those out of s, t and their common neighbours (over non-Impossible
  // edges; an edge whose certificate used an edge that died earlier was pushed then), and of
  // these only the ones whose current certificate may contain s t (uses_edge).
  void restack_plus(std::uint32_t e, Scratch& w) {
    std::int32_t s = scan_.source(e), t = g_.target[e];
    ++w.stamp;
    if (w.mark.empty()) w.mark.assign(g_.num_points, 0);
    auto push_all = [&](std::int32_t v) {
      for (std::uint32_t x = g_.first[v]; x < g_.first[v + 1]; ++x) {
        const std::uint32_t r = std::min(x, g_.twin[x]);
        if (state_[r] == kCertified && g_.status[r] == EdgeStatus::Possible &&
            uses_edge(r, s, t))
          push(r, w);
      }
    };
    push_all(s);
    push_all(t);
    for (std::uint32_t x = g_.first[s]; x < g_.first[s + 1]; ++x)
      if (g_.status[x] != kImp) w.mark[g_.target[x]] = w.stamp;
    for (std::uint32_t x = g_.first[t]; x < g_.first[t + 1]; ++x)
      if (g_.status[x] != kImp && w.mark[g_.target[x]] == w.stamp) push_all(g_.target[x]);
  }

  // False only when the LMT+ certificate of the certified primary edge r = a->b, at its cursors
  // (left triangle a b l, right triangle b a q, both counter-clockwise), certainly does not
  // contain the edge s t. Its edges are the four sides and, per side u->v (interior on its
  // left), the two edges u y, v y of a supporting triangle left of v->u, i.e. with y strictly
  // right of u->v. So s t is one of them only if it is a side, or it joins an end of a side to
  // a point not strictly left of that side (the test errs only towards true).
  bool uses_edge(std::uint32_t r, std::int32_t s, std::int32_t t) const {
    const std::int32_t a = g_.target[g_.twin[r]], b = g_.target[r];
    const std::int32_t l = g_.target[ci_[r]], q = g_.target[ci_[g_.twin[r]]];
    const std::int32_t sides[4][2] = {{b, l}, {l, a}, {a, q}, {q, b}};
    for (const auto& side : sides) {
      const std::int32_t u = side[0], v = side[1];
      const bool has_s = s == u || s == v, has_t = t == u || t == v;
      if (has_s && has_t) return true;
      if ((has_s || has_t) && orient_filtered(p_[u], p_[v], p_[has_s ? t : s]) <= 0) return true;
    }
    return false;
  }

  // Resumes the nested search of e's certificate: outer = triangles left of e (cursor of e),
  // inner = triangles left of its twin (cursor of the twin). Pairs passed over stay invalid:
  // statuses only go to Impossible, and the test is monotone in them. The inner triangles with
  // non-Impossible edges are collected once per call (from the inner cursor on, then once from
  // the start when the outer cursor moves), so a call costs at most three merges plus the
  // quadrilateral tests, instead of one inner merge per outer triangle.
  bool certificate(std::uint32_t e, Scratch& w) {
    const std::uint32_t g = g_.twin[e];
    const std::int32_t s = g_.target[g], t = g_.target[e];
    std::uint32_t &oi = ci_[e], &oj = cj_[e], &ii = ci_[g], &ij = cj_[g];
    std::uint32_t si, sj;
    scan_.start(g, si, sj);
    bool collected = false, from_start = ii == si && ij == sj;
    while (scan_.seek(e, s, t, oi, oj)) {
      if (g_.status[oi] != kImp && g_.status[oj] != kImp) {
        if (!collected) {
          w.inner.clear();
          std::uint32_t i = ii, j = ij;
          for (; scan_.seek(g, t, s, i, j); i = scan_.next(i, t))
            if (g_.status[i] != kImp && g_.status[j] != kImp) w.inner.push_back({i, j, -1});
          collected = true;
        }
        const std::int32_t u = g_.target[oi];
        int outer_supported = -1;  // LMT+: the left triangle's side edges, tested once
        for (Cursor& c : w.inner) {
          if (!locally_minimal(p_[s], p_[t], p_[u], p_[g_.target[c.i]])) continue;
          if (plus_) {
            if (outer_supported < 0)
              outer_supported = supported(oi, t, w) && supported(g_.twin[oj], s, w);
            if (!outer_supported) break;
            if (c.supported < 0)
              c.supported = supported(g_.twin[c.j], t, w) && supported(c.i, s, w);
            if (!c.supported) continue;
          }
          ii = c.i, ij = c.j;
          return true;
        }
      }
      oi = scan_.next(oi, s);
      ii = si, ij = sj;
      if (!from_start) collected = false, from_start = true;
    }
    return false;
  }

  // Side edge x = a->b of a certificate triangle with apex c on its right: it is on the hull or
  // some triangle left of x with non-Impossible edges makes a-b locally minimal against c.
  // Not resumable per edge (Haas §4.3: the apex varies), but per (x, c): the search resumes
  // where the last one for the pair stopped. That is exact: the triangles passed over were
  // invalid and stay so (statuses only go to Impossible; local minimality against c is fixed),
  // and a search that failed fails for good.
  bool supported(std::uint32_t x, std::int32_t c, Scratch& w) {
    if (is_hull(x)) return true;
    const std::int32_t a = scan_.source(x), b = g_.target[x];
    bool fresh = false;
    SupportCache::Entry scratch{0, SupportCache::kNone, SupportCache::kNone};
    bool remember = g_.first[a + 1] - g_.first[a] + g_.first[b + 1] - g_.first[b] >=
                    remembered_list_length_;
    SupportCache::Entry& at =
        remember ? w.support.at((std::uint64_t{x} << 32) | static_cast<std::uint32_t>(c), &fresh)
                 : (fresh = true, scratch);
    if (!fresh && at.i == SupportCache::kNone) return false;
    std::uint32_t i = at.i, j = at.j;
    if (fresh) scan_.start(x, i, j);
    while (scan_.seek(x, a, b, i, j)) {
      if (g_.status[i] != kImp && g_.status[j] != kImp &&
          locally_minimal(p_[a], p_[b], p_[g_.target[i]], p_[c])) {
        at.i = i, at.j = j;
        return true;
      }
      i = scan_.next(i, a);
    }
    at.i = SupportCache::kNone;
    return false;
  }

  MwtGraph& g_;
  const Point* p_;
  Scanner scan_;
  std::vector<std::uint32_t> ci_, cj_;  // per half-edge: cursor of its left-triangle search
  std::vector<std::uint8_t> state_;     // per primary half-edge (the one with source < target)
  Scratch scratch_;  // of the sequential loops
  // LMT+ on the threads: per vertex v, the least and greatest vertex within two non-Impossible
  // edges of v (v included).
  std::vector<std::int32_t> reach_lo_, reach_hi_;
  std::uint32_t remembered_list_length_ = 128;
  bool plus_ = false;
};

// Tests the Possible edges for crossings with the other non-Impossible ones and sets the
// uncrossed ones Certain (twins too); counts (possible, certain) over the non-Impossible edges.
// Certain edges (the hull, and those a previous pass found uncrossed) are not tested again: the
// non-Impossible edges only ever lose members, so an edge uncrossed once stays uncrossed, and an
// edge crossed later is crossed by one that was crossed (Possible) before.
void certain_pass(MwtGraph& g, const Point* p, unsigned threads, std::size_t& possible,
                  std::size_t& certain, const Ticker& tick) {
  std::vector<std::uint32_t> half;  // primary half-edges tested
  std::vector<MwtEdge> seg;
  certain = 0;
  for (std::uint32_t h = 0; h < g.num_halfedges(); ++h) {
    if (h > g.twin[h] || g.status[h] == kImp) continue;
    if (g.status[h] == EdgeStatus::Certain) {
      ++certain;
      continue;
    }
    half.push_back(h);
    seg.push_back({g.target[g.twin[h]], g.target[h]});
  }
  std::vector<std::uint8_t> crossed =
      crossed_segments(p, seg, threads, [&tick](double f) { tick(f); });
  possible = 0;
  for (std::size_t k = 0; k < seg.size(); ++k) {
    if (crossed[k]) {
      ++possible;
    } else {
      ++certain;
      g.status[half[k]] = g.status[g.twin[half[k]]] = EdgeStatus::Certain;
    }
  }
}

}  // namespace

LmtStats lmt_skeleton(MwtGraph& graph, const Point* points, LmtPlus lmt_plus, Progress* progress,
                      unsigned threads, std::uint32_t remembered_list_length) {
  LmtStats st;
  for (std::uint32_t h = 0; h < graph.num_halfedges(); ++h)
    if (h < graph.twin[h]) {
      ++st.edges;
      if (graph.hull[h] || graph.hull[graph.twin[h]]) ++st.hull_edges;
    }
  // Shares of the stage: init, loop, crossings [, LMT+, crossings].
  const bool may_plus = lmt_plus != LmtPlus::kNever;
  const double b1 = 0.05, b2 = may_plus ? 0.45 : 0.8, b3 = may_plus ? 0.55 : 1.0, b4 = 0.9;
  if (progress) progress->report(0.0);
  auto t0 = Clock::now();
  Lmt lmt(graph, points, Ticker{progress, 0.0, b1}, threads);
  st.seconds_init = since(t0);
  // Parallel only with enough vertices per leaf for the split to pay.
  constexpr std::size_t kMinLeafPoints = 64;
  const unsigned leaves = static_cast<unsigned>(
      std::min<std::size_t>(std::max(threads, 1u), graph.num_points / kMinLeafPoints));
  t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  if (leaves >= 2)
    st.loop_root_edges = lmt.loop_parallel(false, leaves, Ticker{progress, b1, b2});
  else
    lmt.loop(false, Ticker{progress, b1, b2});
  st.cpu_seconds_loop = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  st.seconds_loop = since(t0);
  t0 = Clock::now();
  // The uncrossed edges become Certain before LMT+, which then neither tests nor restacks them:
  // they are in every MWT M (a triangulation is maximal, and the non-Impossible edges include
  // M), and M's edges have LMT+ certificates within M (its own triangles, and for each side edge
  // the M triangle beyond it), so M lies in LMT+'s greatest fixed point; the loop's end set,
  // with them counted as certified, is still that fixed point.
  certain_pass(graph, points, threads, st.possible_lmt, st.certain_lmt, Ticker{progress, b2, b3});
  st.seconds_certain = since(t0);
  st.possible_plus = st.possible_lmt;
  st.certain_plus = st.certain_lmt;
  st.ran_plus = lmt_plus == LmtPlus::kAlways ||
                (lmt_plus == LmtPlus::kIfNonsimpleFaces && !every_face_simple(graph));
  if (st.ran_plus) {
    t0 = Clock::now();
    lmt.remember_from(remembered_list_length);
    if (leaves >= 2)
      st.plus_root_edges = lmt.loop_parallel(true, leaves, Ticker{progress, b3, b4});
    else
      lmt.loop(true, Ticker{progress, b3, b4});
    st.seconds_plus = since(t0);
    t0 = Clock::now();
    certain_pass(graph, points, threads, st.possible_plus, st.certain_plus,
                 Ticker{progress, b4, 1.0});
    st.seconds_certain += since(t0);
  }
  if (progress) progress->report(1.0);
  return st;
}

std::vector<std::vector<std::int32_t>> lmt_left_apexes(const MwtGraph& graph,
                                                       const Point* points) {
  Scanner scan(graph, points);
  std::vector<std::vector<std::int32_t>> out(graph.num_halfedges());
  for (std::uint32_t h = 0; h < graph.num_halfedges(); ++h) {
    std::int32_t s = scan.source(h), t = graph.target[h];
    std::uint32_t i, j;
    for (scan.start(h, i, j); scan.seek(h, s, t, i, j); i = scan.next(i, s))
      out[h].push_back(graph.target[i]);
  }
  return out;
}

}  // namespace optimaltin
