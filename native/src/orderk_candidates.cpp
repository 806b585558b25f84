// Stage 1 of the order-k optimizer: all admissible triangles (empty, order <= k) reachable from
// the convex hull through shared edges, edge by edge.
//
// For an edge ab, the circles through a and b form a pencil with one real parameter t (the
// centre's position on the bisector, growing towards the right of a->b): a point p right of a->b
// is inside C(t) iff t > t_p, a point left of it iff t < t_p. The order of triangle (a, b, r)
// for r on the right is A_r + B_r, A_r = #{right p : t_p < t_r} and B_r = #{left p : t_p > t_r}
// (Lemma 2: only the first k + 1 right points in t order can be third points). Comparing t_p and
// t_q is one exact incircle test, so ties (cocircular points) are exact groups.
//
// The right points in t order come from a best-first search over the Delaunay graph. It is exact
// by this lemma: the input points in a closed disk are connected by Delaunay edges with both ends
// in that disk (docs/algorithms/orderktin.md). The search starts from the closed disk of a known
// admissible triangle abw (the seed), S = {points inside or on C(a, b, w)}; the next right point
// r* in t order lies in the closed disk of C(t_r*), whose other points are a, b, right points
// already taken, and left points with t >= t_r* -- all in S. So r* is a Delaunay neighbour of a
// point already visited, and popping the smallest t among those neighbours is exact, with no
// graph-distance bound (which fails on cocircular input, e.g. around holes in a grid).
//
// Emptiness of (a, b, r): only right points with t_p <= t_r can lie in it, and they are in the
// list; a point lies in the closed triangle iff its angles at a and at b are both no larger than
// r's, so the empty triangles are the minima of a staircase (the proof of Lemma 3).
//
// Completeness: every triangulation contains the convex hull edges, which are seeded; the sweep of
// an edge finds every admissible triangle on both of its sides; a triangulation's triangles are
// connected through shared edges. So every triangle of every order-k triangulation is found.
// The search does not go on from an edge that is in no order-k triangulation: by Lemma 1 (from
// Gudmundsson, Hammar & van Kreveld) one whose first group on a side makes triangles of order
// > k, or one with a side that needs a triangle and has none.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "optimaltin/edge_map.hpp"
#include "optimaltin/parallel.hpp"
#include "optimaltin/segment_index.hpp"
#include "optimaltin/orderk.hpp"

namespace optimaltin {
namespace {

struct Adjacency {
  std::vector<std::int32_t> offsets, neighbours;
  const std::int32_t* begin(std::int32_t v) const { return neighbours.data() + offsets[v]; }
  const std::int32_t* end(std::int32_t v) const { return neighbours.data() + offsets[v + 1]; }
};

// Delaunay neighbours of every vertex (each undirected edge once per end).
Adjacency delaunay_adjacency(const Triangulation& dt, std::size_t n) {
  Adjacency adj;
  adj.offsets.assign(n + 1, 0);
  const auto& tri = dt.triangles;
  const auto& he = dt.halfedges;
  auto each_edge = [&](auto&& f) {
    for (std::size_t e = 0; e < tri.size(); ++e)
      if (he[e] < 0 || static_cast<std::size_t>(he[e]) > e)
        f(tri[e], tri[next_halfedge(static_cast<std::int32_t>(e))]);
  };
  each_edge([&](std::int32_t a, std::int32_t b) { ++adj.offsets[a + 1], ++adj.offsets[b + 1]; });
  for (std::size_t v = 0; v < n; ++v) adj.offsets[v + 1] += adj.offsets[v];
  adj.neighbours.resize(adj.offsets[n]);
  std::vector<std::int32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  each_edge([&](std::int32_t a, std::int32_t b) {
    adj.neighbours[fill[a]++] = b;
    adj.neighbours[fill[b]++] = a;
  });
  return adj;
}

// What one edge's sweeps produce: admissible triangles to record and edges to enqueue (each
// with the third vertex of a triangle through it, the seed of its own sweep).
// A side of a triangle found: the edge a-b, the triangle's third vertex (the seed of the edge's
// own sweep) and the edge's id if it was already known when the sweep ran (else -1).
struct FoundSide {
  std::int32_t a, b, apex, id;
};

struct EdgeResult {
  std::vector<std::int32_t> triangles, orders;
  std::vector<std::int32_t> sides;                  // 3 per triangle: its sides' ids, -1 if new
  std::vector<FoundSide> edges;                     // two per triangle found
  std::vector<std::int32_t> dead;                   // swept edges with a side without triangle
  std::vector<FoundSide> added;                     // new edges to add, each once (see Enumerator)
  std::vector<std::size_t> slots;                   // their slots in the edge map (merge)
  void clear() {
    triangles.clear(), orders.clear(), sides.clear(), edges.clear(), dead.clear(), added.clear();
  }
};

// A set of undirected edges, cleared in time proportional to its use (one per thread).
class EdgeSet {
 public:
  void reset(std::size_t expected) {
    std::size_t size = 16;
    while (size < 2 * expected) size <<= 1;
    if (keys_.size() < size) keys_.assign(size, kEmpty);
    mask_ = size - 1;
    for (std::size_t slot : used_) keys_[slot] = kEmpty;
    used_.clear();
  }
  // Adds {a, b}; false when it was there already.
  bool insert(std::int32_t a, std::int32_t b) {
    auto low = static_cast<std::uint32_t>(std::min(a, b));
    auto high = static_cast<std::uint32_t>(std::max(a, b));
    std::uint64_t key = (static_cast<std::uint64_t>(low) << 32) | high;
    std::size_t slot = (key * 0x9E3779B97F4A7C15ull >> 20) & mask_;
    for (;; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return false;
      if (keys_[slot] == kEmpty) {
        keys_[slot] = key;
        used_.push_back(slot);
        return true;
      }
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> keys_;
  std::vector<std::size_t> used_;
  std::size_t mask_ = 0;
};

// Which side of an edge a -> b (a < b) lies outside a polygon (polygon variant only).
enum Exterior : std::uint8_t { kNoExterior = 0, kRightExterior = 1, kLeftExterior = 2 };

// The sweeps of one edge. Read-only on the points and the Delaunay graph; one Sweeper per thread.
// With a polygon boundary, triangles must also lie inside the polygon.
class Sweeper {
 public:
  Sweeper(const Point* points, const Adjacency& adj, const EdgeMap& map, std::size_t n, int k,
          const std::vector<std::int32_t>* boundary = nullptr)
      : p_(points), adj_(adj), map_(map), k_(k), seen_(n) {
    if (boundary) boundary_.emplace_back(points, *boundary);
  }

  // Appends to `out` the admissible triangles on both sides of a-b (only the inner side of a
  // polygon's boundary edge) and the edges to go on with; returns false (and appends nothing)
  // when the edge is in no order-k triangulation: by Lemma 1, or a side that needs a triangle
  // has none.
  bool process(std::int32_t id, std::int32_t a, std::int32_t b, std::int32_t seed,
               std::uint8_t exterior, EdgeResult& out) {
    edge_id_ = id, edge_a_ = a, edge_b_ = b;
    pa_ = p_[a], pb_ = p_[b], dx_ = pb_.x - pa_.x, dy_ = pb_.y - pa_.y;
    closed_disk(a, b, seed);
    // Lemma 1: the edge is in an order-k triangulation only if the triangles of the first group
    // on each side have order <= k; the second sweep stops as soon as that fails (not checked on
    // a polygon: the lemma is for point sets). The seed's side goes first: it is most often the
    // other side's first group that fails, as soon as that sweep finds it.
    const bool seed_right = side_of(seed) < 0, lemma = boundary_.empty();
    const bool useful =
        seed_right
            ? sweep(a, b, disk_right_, frontier_right_, right_, right_before_) &&
                  sweep(b, a, disk_left_, frontier_left_, left_, left_before_,
                        lemma ? &right_ : nullptr)
            : sweep(b, a, disk_left_, frontier_left_, left_, left_before_) &&
                  sweep(a, b, disk_right_, frontier_right_, right_, right_before_,
                        lemma ? &left_ : nullptr);
    if (!useful) return false;
    // An edge is in a triangulation only with a triangle on each side (a hull edge has nothing
    // outside, and finds nothing there; a polygon's boundary edge needs one inside only):
    // without one, nothing found here can be used, so the search does not go on from it. The
    // side away from the seed goes first: the seed's side has the seed triangle, so that is the
    // side that most often has none, and then the other is not emitted at all.
    std::size_t triangles = out.orders.size(), edges = out.edges.size();
    for (bool right_side : {!seed_right, seed_right}) {
      if (exterior == (right_side ? kRightExterior : kLeftExterior)) continue;
      int found = right_side ? emit(a, b, right_, right_before_, left_, out)
                             : emit(b, a, left_, left_before_, right_, out);
      bool outside_hull = boundary_.empty() && (right_side ? right_ : left_).empty();
      if (found == 0 && !outside_hull) {
        out.triangles.resize(3 * triangles);
        out.sides.resize(3 * triangles);
        out.orders.resize(triangles);
        out.edges.resize(edges);
        return false;
      }
    }
    return true;
  }

 private:
  // What the sweeps of the current edge know of a point, in one 8-byte record (one memory
  // access per point): valid when `stamp` is the edge's, else nothing is known yet.
  enum : std::uint8_t { kInside = 1, kFrontier = 2, kQueued = 4, kSideKnown = 8, kEmpty = 16 };
  struct Seen {
    std::uint32_t stamp = 0;
    std::int8_t side = 0;  // orient(edge_a_, edge_b_, p), once kSideKnown
    std::uint8_t flags = 0;
  };
  Seen& seen(std::int32_t p) {
    Seen& s = seen_[p];
    if (s.stamp != stamp_) s.stamp = stamp_, s.flags = 0;
    return s;
  }
  // A point of the current edge a -> b with its side, orient(a, b, p), and its pencil key as an
  // interval [lo, hi] that holds the exact value (lo = -inf, hi = inf when the floating-point
  // bound cannot be trusted, or p is on the line).
  struct Keyed {
    double lo, hi;
    std::int32_t v;
    std::int8_t side;
  };
  // The key of p: t = (p-a).(p-b) / (2 |det(a, b, p)|), the same for a -> b and b -> a (the
  // centre of C(a, b, p) is the midpoint plus t times the normal towards p), in floating point
  // with a rigorous bound on its error: |n/d - exact| <= 1.334 (n_err + |n/d| d_err) / d when
  // d_err < d / 4; 1.34 also covers the roundings of 1/d and of the bound itself; 2 eps |t|
  // cover t = n * (1/d) against n/d, 4 eps |t| more the rounding of t +- err. The
  // side comes from the same determinant, with orient_filtered's filter and exact fallback.
  // Records the side in `s`, p's record.
  [[gnu::always_inline]] Keyed probe(std::int32_t p, Seen& s) {
    constexpr double eps = 1.1102230246251565e-16;
    constexpr double inf = std::numeric_limits<double>::infinity();
    const Point& pp = p_[p];
    double ux = pp.x - pa_.x, uy = pp.y - pa_.y, vx = pp.x - pb_.x, vy = pp.y - pb_.y;
    double l = dx_ * uy, r = dy_ * ux;
    double det = l - r, perm = std::fabs(l) + std::fabs(r);
    // In this range the side's filter holds, and so does the key's bound (d_perm = 2 perm).
    const bool in_range = perm > 1e-250 && perm < 5e249;
    int side;
    if (in_range && std::fabs(det) > 3.3306690738754716e-16 * perm)
      side = det > 0 ? 1 : -1;
    else
      side = orient(pa_, pb_, pp);
    s.side = static_cast<std::int8_t>(side), s.flags |= kSideKnown;
    double n = ux * vx + uy * vy, n_perm = std::fabs(ux * vx) + std::fabs(uy * vy);
    double d = 2.0 * std::fabs(det), d_perm = 2.0 * perm;
    double n_err = 6 * eps * n_perm, d_err = 6 * eps * d_perm;
    // d_err < d / 4 means |det| > 24 eps perm: the filter gave the side, and it is not 0.
    bool trusted = in_range && n_perm < 1e250 && d_err < 0.25 * d;
    if (!trusted) return {-inf, inf, p, static_cast<std::int8_t>(side)};
    double inv = 1.0 / d, t = n * inv;  // one division; t carries two roundings
    double err = (n_err + std::fabs(t) * d_err) * 1.34 * inv + 8 * eps * std::fabs(t);
    return {t - err, t + err, p, static_cast<std::int8_t>(side)};
  }
  // Is p strictly inside the circle through a, b and r, for p and r on opposite sides of ab?
  // In pencil terms: t_p < -t_r. The intervals decide when they can; otherwise the in-circle
  // predicate, (b, a, r) counter-clockwise for r right of a -> b.
  bool inside_across(std::int32_t a, std::int32_t b, const Keyed& p, const Keyed& r) const {
    if (p.hi < -r.hi) return true;
    if (p.lo >= -r.lo) return false;
    return incircle_filtered(p_[b], p_[a], p_[r.v], p_[p.v]) > 0;
  }
  // Exact pencil order for the right side of a -> b: is t_p < t_q (p strictly inside C(a, b, q))?
  // The intervals decide when they are apart; otherwise the in-circle predicate.
  bool earlier(std::int32_t a, std::int32_t b, const Keyed& p, const Keyed& q) const {
    if (p.hi < q.lo) return true;
    if (q.hi < p.lo) return false;
    return incircle_filtered(p_[b], p_[a], p_[q.v], p_[p.v]) > 0;
  }
  bool same_time(std::int32_t a, std::int32_t b, const Keyed& p, const Keyed& q) const {
    if (p.hi < q.lo || q.hi < p.lo) return false;
    return incircle_filtered(p_[b], p_[a], p_[q.v], p_[p.v]) == 0;
  }
  // The side of p of the current edge (computed once: the two sweeps ask with a and b swapped).
  int side_of(std::int32_t p) {
    Seen& s = seen(p);
    if (!(s.flags & kSideKnown)) {
      s.side = static_cast<std::int8_t>(orient_filtered(p_[edge_a_], p_[edge_b_], p_[p]));
      s.flags |= kSideKnown;
    }
    return s.side;
  }
  // Is a point with this side of the current edge right of a -> b (the edge in either direction)?
  bool right_of(std::int32_t a, int side) const { return a == edge_a_ ? side < 0 : side > 0; }

  // The points inside or on the circle through a, b, w (a Delaunay walk restricted to the disk),
  // and the Delaunay neighbours of the disk outside it (where both sweeps start), each split by
  // side of a -> b (a and b themselves are in neither list).
  void closed_disk(std::int32_t a, std::int32_t b, std::int32_t w) {
    ++stamp_;
    disk_.clear();
    for (auto* list : {&disk_right_, &disk_left_, &frontier_right_, &frontier_left_}) list->clear();
    const Point *c0 = &p_[a], *c1 = &p_[b], *c2 = &p_[w];
    const Keyed kw = probe(w, seen(w));  // w is off the line ab: abw is a triangle
    if (kw.side < 0) std::swap(c1, c2);
    // A point p on w's side is in the closed disk iff t_p <= t_w, one across iff t_p <= -t_w
    // (the pencil of a -> b, see the file comment); the in-circle test when the keys overlap.
    auto in_disk = [&](const Keyed& p) {
      double lo = p.side == kw.side ? kw.lo : -kw.hi, hi = p.side == kw.side ? kw.hi : -kw.lo;
      if (p.hi < lo) return true;
      if (p.lo > hi) return false;
      return incircle_filtered(*c0, *c1, *c2, p_[p.v]) >= 0;
    };
    for (std::int32_t v : {a, b, w}) seen(v).flags |= kInside, disk_.push_back(v);
    for (std::size_t i = 0; i < disk_.size(); ++i)
      for (const std::int32_t *q = adj_.begin(disk_[i]), *q_end = adj_.end(disk_[i]); q != q_end;
           ++q) {
        Seen& s = seen(*q);
        if (s.flags & (kInside | kFrontier)) continue;
        Keyed kq = probe(*q, s);
        bool inside = in_disk(kq);  // on the line ab: keys unbounded, so the in-circle test
        s.flags |= inside ? kInside : kFrontier;
        if (inside) disk_.push_back(*q);
        if (kq.side == 0) continue;  // on the line ab: on neither side
        (inside ? (kq.side < 0 ? disk_right_ : disk_left_)
                : (kq.side < 0 ? frontier_right_ : frontier_left_)).push_back(kq);
      }
    (kw.side < 0 ? disk_right_ : disk_left_).push_back(kw);
  }

  // The right side of a -> b in pencil order, up to the first group with more than k points
  // before it. before[i] = number of listed points strictly earlier than list[i]. disk and
  // frontier: the right points of closed_disk's two lists.
  // With `other` (the sweep of b -> a, for Lemma 1): returns false, and stops, as soon as the
  // first group here makes triangles of order > k, or more than k of the points listed here lie
  // inside the circle of other's first group (they are a prefix of the list).
  bool sweep(std::int32_t a, std::int32_t b, const std::vector<Keyed>& disk,
             const std::vector<Keyed>& frontier, std::vector<Keyed>& list,
             std::vector<std::int32_t>& before, const std::vector<Keyed>* other = nullptr) {
    list.assign(disk.begin(), disk.end());
    before.clear();
    auto in_order = [&](const Keyed& p, const Keyed& q) { return earlier(a, b, p, q); };
    std::sort(list.begin(), list.end(), in_order);
    for (std::size_t i = 0; i < list.size(); ++i)
      before.push_back(i > 0 && same_time(a, b, list[i], list[i - 1]) ? before[i - 1]
                                                                       : static_cast<int>(i));
    std::size_t tested = 0, inside = 0;  // list entries tested against other's first circle
    bool first_checked = false, in_prefix = other && !other->empty();
    auto useful = [&] {
      if (!other || list.empty()) return true;
      if (!first_checked) {
        first_checked = true;
        if (first_group_order(a, b, list, *other) > k_) return false;
      }
      for (; in_prefix && tested < list.size(); ++tested) {
        in_prefix = inside_across(b, a, list[tested], (*other)[0]);
        if (in_prefix && ++inside > static_cast<std::size_t>(k_)) return false;
      }
      return true;
    };
    if (!useful()) return false;
    // Best-first over the points queued so far; few are queued and fewer taken (k + 1 groups),
    // so the earliest is found by a scan rather than kept in a heap.
    queue_.clear();
    for (const Keyed& v : frontier) seen(v.v).flags |= kQueued, queue_.push_back(v);
    while (!queue_.empty()) {
      const Keyed* queued = queue_.data();  // (locals: the comparisons may call out)
      std::size_t best = 0;
      for (std::size_t i = 1, size = queue_.size(); i < size; ++i)
        if (earlier(a, b, queued[i], queued[best])) best = i;
      const Keyed top = queued[best];
      int count = !list.empty() && same_time(a, b, top, list.back())
                      ? before.back()
                      : static_cast<int>(list.size());
      if (count > k_) break;
      queue_[best] = queue_.back();
      queue_.pop_back();
      list.push_back(top);
      before.push_back(count);
      if (!useful()) return false;
      seen(top.v).flags |= kInside;
      for (const std::int32_t *q = adj_.begin(top.v), *q_end = adj_.end(top.v); q != q_end; ++q) {
        Seen& s = seen(*q);
        if (s.flags & (kInside | kQueued) || (s.flags & kSideKnown && !right_of(a, s.side)))
          continue;
        Keyed kq = probe(*q, s);
        if (!right_of(a, kq.side)) continue;
        s.flags |= kQueued;
        queue_.push_back(kq);
      }
    }
    return true;
  }

  // Points strictly inside the circle of the first group right of a -> b (all of them left of
  // it; 0 with no right point): a prefix of the left list, capped at its length, which exceeds
  // k whenever the sweep stopped early. `other` is the sweep of b -> a.
  int first_group_order(std::int32_t a, std::int32_t b, const std::vector<Keyed>& list,
                        const std::vector<Keyed>& other) const {
    if (list.empty()) return 0;
    std::size_t inside = other.size();
    while (inside > 0 && !inside_across(a, b, other[inside - 1], list[0])) --inside;
    return static_cast<int>(inside);
  }

  // Which listed right points r make an empty triangle (a, b, r): the staircase minima in
  // (angle at a, angle at b).
  void empty_triangles(std::int32_t a, std::int32_t b, const std::vector<Keyed>& list) {
    order_.clear();
    for (const Keyed& r : list) order_.push_back(r.v);
    auto smaller_at_b = [&](std::int32_t p, std::int32_t q) {
      return orient_filtered(p_[b], p_[p], p_[q]) > 0;
    };
    std::sort(order_.begin(), order_.end(), [&](std::int32_t p, std::int32_t q) {
      int s = orient_filtered(p_[a], p_[p], p_[q]);
      return s < 0 || (s == 0 && smaller_at_b(p, q));
    });
    std::int32_t best = -1;
    for (std::int32_t r : order_)
      if (best < 0 || smaller_at_b(r, best)) {
        best = r;
        seen(r).flags |= kEmpty;
      }
  }

  // Admissible triangles on the right of a -> b; `other` is the sweep of b -> a.
  // Returns how many there are.
  int emit(std::int32_t a, std::int32_t b, const std::vector<Keyed>& list,
           const std::vector<std::int32_t>& before, const std::vector<Keyed>& other,
           EdgeResult& out) {
    int found = 0;
    empty_triangles(a, b, list);
    std::size_t inside = other.size();  // prefix of `other` strictly inside C(a, b, r)
    for (std::size_t i = 0; i < list.size(); ++i) {
      std::int32_t r = list[i].v;
      while (inside > 0 && !inside_across(a, b, other[inside - 1], list[i])) --inside;
      int order = before[i] + static_cast<int>(inside);
      if (order > k_ || !(seen(r).flags & kEmpty)) continue;
      if (!boundary_.empty() && (boundary_[0].crosses(a, r) || boundary_[0].crosses(r, b))) continue;
      ++found;
      // Its other sides go on only when one is new (with both known, the merge has nothing to
      // add). The map is only read while sweeps run (edges are added between rounds).
      std::int32_t ar = map_.find(a, r), rb = map_.find(r, b);
      if (ar < 0 || rb < 0) {
        out.edges.push_back({a, r, b, ar});
        out.edges.push_back({r, b, a, rb});
      }
      // Counter-clockwise (b, a, r); record once, from the edge of its two smaller vertices,
      // with the ids of its sides b-a, a-r, r-b as far as they are known (the rest are looked
      // up once the enumeration is done).
      if (r > a && r > b) {
        for (std::int32_t v : {b, a, r}) out.triangles.push_back(v);
        for (std::int32_t e : {edge_id_, ar, rb}) out.sides.push_back(e);
        out.orders.push_back(order);
      }
    }
    return found;
  }

  const Point* p_;
  const Adjacency& adj_;
  const EdgeMap& map_;
  int k_;
  std::vector<Seen> seen_;
  std::uint32_t stamp_ = 0;
  std::int32_t edge_id_ = -1, edge_a_ = -1, edge_b_ = -1;  // the edge being swept
  Point pa_{}, pb_{};                                      // its end points, and b - a
  double dx_ = 0, dy_ = 0;
  std::vector<std::int32_t> disk_, order_, right_before_, left_before_;
  std::vector<Keyed> disk_right_, disk_left_, frontier_right_, frontier_left_, queue_, right_, left_;
  std::vector<SegmentIndex> boundary_;  // the polygon's boundary (empty for a point set)
};

// The closure over edges, in rounds: the pending edges are swept in parallel chunks, then their
// results are merged in edge order (so the output does not depend on the thread count).
class Enumerator {
 public:
  Enumerator(const Point* points, std::size_t n, const Triangulation& dt, int k, int threads,
             const std::vector<std::int32_t>* boundary = nullptr)
      : p_(points), adj_(delaunay_adjacency(dt, n)), map_(n, static_cast<std::size_t>(3 * k + 2)) {
    out_.k = k;
    // Room for what uniform points give (at K = 3 about 9 edges and 6.6 triangles per point), so
    // that the serial resizes of the merge do not copy: the pages are touched only when filled.
    std::size_t edges = (3 * static_cast<std::size_t>(k) + 3) * n, triangles = 2 * (k + 1) * n;
    out_.edges.reserve(2 * edges);
    out_.triangles.reserve(3 * triangles);
    out_.triangle_edges.reserve(3 * triangles);
    out_.edge_halfedge.reserve(edges);
    out_.orders.reserve(triangles);
    seed_.reserve(edges);
    dead_.reserve(edges);
    exterior_.reserve(edges);
    for (int t = 0; t < std::max(1, threads); ++t)
      sweepers_.emplace_back(points, adj_, map_, n, k, boundary);
    seen_new_.resize(sweepers_.size());
  }

  // Point set: every Delaunay edge is useful, so all of them seed the closure.
  OrderKCandidates run(const Triangulation& dt, Progress& progress) {
    const auto& tri = dt.triangles;
    const auto& he = dt.halfedges;
    out_.halfedge_edge.assign(tri.size(), -1);
    // Delaunay edges seed the queue in vertex order (a Hilbert order here), so that the sweeps
    // that follow one another touch nearby memory: a counting sort by the smaller end.
    auto low_end = [&](std::size_t e) {
      return std::min(tri[e], tri[next_halfedge(static_cast<std::int32_t>(e))]);
    };
    auto seeding = [&](std::size_t e) { return he[e] < 0 || static_cast<std::size_t>(he[e]) > e; };
    std::vector<std::int32_t> start(adj_.offsets.size(), 0);
    for (std::size_t e = 0; e < tri.size(); ++e)
      if (seeding(e)) ++start[low_end(e) + 1];
    for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
    std::vector<std::int32_t> seeds(start.back());
    for (std::size_t e = 0; e < tri.size(); ++e)
      if (seeding(e)) seeds[start[low_end(e)]++] = static_cast<std::int32_t>(e);
    // Edge i is seeds[i]'s: the keys are distinct, so each claim's position is its id.
    const std::size_t m = seeds.size();
    map_.reserve(m);
    out_.edges.resize(2 * m);
    out_.edge_halfedge.resize(m);
    seed_.resize(m);
    dead_.assign(m, 0);
    exterior_.assign(m, kNoExterior);
    auto threads = static_cast<unsigned>(sweepers_.size());
    run_on_threads(threads, [&](unsigned part, const std::atomic<bool>&) {
      for (std::size_t i = part * m / threads; i < (part + 1) * m / threads; ++i) {
        std::int32_t h = seeds[i], a = tri[h], b = tri[next_halfedge(h)];
        auto id = static_cast<std::int32_t>(i);
        map_.claim(a, b, id);
        out_.edges[2 * i] = std::min(a, b);
        out_.edges[2 * i + 1] = std::max(a, b);
        out_.edge_halfedge[i] = h;
        seed_[i] = tri[prev_halfedge(h)];
        out_.halfedge_edge[h] = id;
        if (he[h] >= 0) out_.halfedge_edge[he[h]] = id;
      }
    });
    map_.add_size(m);
    return close(progress);
  }

  // Polygon: its boundary edges (a -> b, region on the left) seed the closure; a triangulation
  // of the polygon contains them all and its triangles are connected through shared edges.
  OrderKCandidates run_polygon(const Triangulation& dt, const std::vector<std::int32_t>& boundary,
                               Progress& progress) {
    out_.halfedge_edge.assign(dt.triangles.size(), -1);
    for (std::size_t i = 0; i < boundary.size(); i += 2) {
      std::int32_t a = boundary[i], b = boundary[i + 1];
      std::int32_t id = add_edge(a, b, nearby_apex(a, b));
      if (id < 0) throw std::invalid_argument("polygon boundary: an edge appears twice");
      exterior_[id] = a < b ? kRightExterior : kLeftExterior;
    }
    return close(progress);
  }

 private:
  // A third point for the first closed disk of a boundary edge: any point is correct (the
  // sweeps start from the points of the disk through a, b and it), the Delaunay neighbour of a
  // or b whose circle is nearest the diametral circle keeps the disk small.
  std::int32_t nearby_apex(std::int32_t a, std::int32_t b) const {
    const Point &pa = p_[a], &pb = p_[b];
    std::int32_t best = -1;
    double best_t = std::numeric_limits<double>::infinity();
    for (std::int32_t v : {a, b})
      for (const std::int32_t* q = adj_.begin(v); q != adj_.end(v); ++q) {
        if (*q == a || *q == b) continue;
        const Point& pp = p_[*q];
        if (orient(pa, pb, pp) == 0) continue;  // exact: the disk needs a real circle
        double det = (pb.x - pa.x) * (pp.y - pa.y) - (pb.y - pa.y) * (pp.x - pa.x);
        double t = std::fabs(((pp.x - pa.x) * (pp.x - pb.x) + (pp.y - pa.y) * (pp.y - pb.y)) / det);
        if (best < 0 || t < best_t) best_t = t, best = *q;
      }
    if (best < 0) throw std::invalid_argument("polygon boundary: collinear points only");
    return best;
  }

  // Sweeps the pending edges until no new edge appears.
  OrderKCandidates close(Progress& progress) {
    constexpr std::size_t kRound = 1 << 15;  // edges per round, whatever the thread count
    // A round is cut into blocks that the threads take in turn: they work on nearby edges (a
    // Hilbert order), so they share the points and the graph in cache. Results are kept per
    // block and merged in block order, the same for any thread count.
    constexpr std::size_t kBlock = 256;
    std::vector<EdgeResult> results(kRound / kBlock);
    auto threads = static_cast<unsigned>(sweepers_.size());
    for (std::size_t begin = 0; begin < seed_.size();) {
      std::size_t end = std::min(seed_.size(), begin + kRound);
      std::size_t blocks = (end - begin + kBlock - 1) / kBlock;
      std::atomic<std::size_t> next{0};
      run_on_threads(threads, [&](unsigned t, const std::atomic<bool>& stop) {
        for (std::size_t block; !stop && (block = next++) < blocks;) {
          EdgeResult& r = results[block];
          r.clear();
          std::size_t lo = begin + block * kBlock, hi = std::min(end, lo + kBlock);
          for (std::size_t i = lo; i < hi; ++i)
            if (!sweepers_[t].process(static_cast<std::int32_t>(i), out_.edges[2 * i],
                                      out_.edges[2 * i + 1], seed_[i], exterior_[i], r))
              r.dead.push_back(static_cast<std::int32_t>(i));
        }
      });
      for (std::size_t block = 0; block < blocks; ++block)
        for (std::int32_t e : results[block].dead) dead_[e] = 1;
      // A triangle with a dead side is in no triangulation: its other side is not enqueued
      // for it (an edge's sweep finds all of its triangles, so a dead edge stays dead). Edges
      // not yet known are added; an edge first seen in this round is not dead yet. Each block's
      // new edges are listed once, in the order first seen, on the threads; the merge then adds
      // them in block order (the ids are those of adding every occurrence in order).
      auto dead = [&](const FoundSide& e) { return e.id >= 0 && dead_[e.id]; };
      next = 0;
      run_on_threads(threads, [&](unsigned t, const std::atomic<bool>& stop) {
        for (std::size_t block; !stop && (block = next++) < blocks;) {
          EdgeResult& r = results[block];
          seen_new_[t].reset(r.edges.size());
          for (std::size_t j = 0; j < r.edges.size(); j += 2) {
            const FoundSide &e1 = r.edges[j], &e2 = r.edges[j + 1];
            if (dead(e1) || dead(e2)) continue;
            for (const FoundSide* e : {&e1, &e2})
              if (e->id < 0 && seen_new_[t].insert(e->a, e->b)) r.added.push_back(*e);
          }
        }
      });
      merge(results, blocks);
      begin = end;
      progress.report(static_cast<double>(begin) / static_cast<double>(seed_.size()));
    }
    finish(out_);
    return std::move(out_);
  }

  // Appends the blocks' triangles and new edges in block order, on the threads: each new edge's
  // id is the one adding every block's `added` list in order would give (its first occurrence
  // wins; a block lists each edge once, and none of them is in the map yet: they were looked up
  // when found, and the map does not change while a round is swept).
  void merge(std::vector<EdgeResult>& results, std::size_t blocks) {
    constexpr std::size_t kRepeat = ~std::size_t{0};  // an edge's later occurrence
    auto threads = static_cast<unsigned>(sweepers_.size());
    std::vector<std::size_t> position(blocks + 1, 0), triangles(blocks + 1, 0);
    for (std::size_t block = 0; block < blocks; ++block) {
      position[block + 1] = position[block] + results[block].added.size();
      triangles[block + 1] = triangles[block] + results[block].orders.size();
    }
    map_.reserve(map_.size() + position[blocks]);
    std::atomic<std::size_t> next{0};
    run_on_threads(threads, [&](unsigned, const std::atomic<bool>& stop) {
      for (std::size_t block; !stop && (block = next++) < blocks;) {
        EdgeResult& r = results[block];
        r.slots.resize(r.added.size());
        for (std::size_t j = 0; j < r.added.size(); ++j)
          r.slots[j] = map_.claim(r.added[j].a, r.added[j].b,
                                  static_cast<std::int32_t>(position[block] + j));
      }
    });
    std::vector<std::size_t> first_id(blocks + 1, seed_.size());
    next = 0;
    run_on_threads(threads, [&](unsigned, const std::atomic<bool>& stop) {
      for (std::size_t block; !stop && (block = next++) < blocks;) {
        EdgeResult& r = results[block];
        std::size_t firsts = 0;
        for (std::size_t j = 0; j < r.added.size(); ++j) {
          if (map_.first_position(r.slots[j]) == static_cast<std::int32_t>(position[block] + j))
            ++firsts;
          else
            r.slots[j] = kRepeat;  // the map is not read again: the next step writes ids there
        }
        first_id[block + 1] = firsts;
      }
    });
    for (std::size_t block = 0; block < blocks; ++block) first_id[block + 1] += first_id[block];
    std::size_t edges = first_id[blocks], old_triangles = out_.orders.size();
    map_.add_size(edges - seed_.size());
    out_.edges.resize(2 * edges);
    out_.edge_halfedge.resize(edges, -1);
    seed_.resize(edges);
    dead_.resize(edges, 0);
    exterior_.resize(edges, kNoExterior);
    out_.triangles.resize(3 * (old_triangles + triangles[blocks]));
    out_.triangle_edges.resize(3 * (old_triangles + triangles[blocks]));
    out_.orders.resize(old_triangles + triangles[blocks]);
    next = 0;
    run_on_threads(threads, [&](unsigned, const std::atomic<bool>& stop) {
      for (std::size_t block; !stop && (block = next++) < blocks;) {
        const EdgeResult& r = results[block];
        std::copy(r.triangles.begin(), r.triangles.end(),
                  out_.triangles.begin() + 3 * (old_triangles + triangles[block]));
        std::copy(r.sides.begin(), r.sides.end(),
                  out_.triangle_edges.begin() + 3 * (old_triangles + triangles[block]));
        std::copy(r.orders.begin(), r.orders.end(),
                  out_.orders.begin() + old_triangles + triangles[block]);
        std::size_t id = first_id[block];
        for (std::size_t j = 0; j < r.added.size(); ++j) {
          if (r.slots[j] == kRepeat) continue;
          const FoundSide& e = r.added[j];
          map_.set(r.slots[j], static_cast<std::int32_t>(id));
          out_.edges[2 * id] = std::min(e.a, e.b);
          out_.edges[2 * id + 1] = std::max(e.a, e.b);
          seed_[id] = e.apex;
          ++id;
        }
      }
    });
  }

  std::int32_t add_edge(std::int32_t a, std::int32_t b, std::int32_t apex) {
    auto id = static_cast<std::int32_t>(seed_.size());
    if (map_.insert(a, b, id) != id) return -1;
    out_.edges.push_back(std::min(a, b));
    out_.edges.push_back(std::max(a, b));
    out_.edge_halfedge.push_back(-1);
    seed_.push_back(apex);
    dead_.push_back(0);
    exterior_.push_back(kNoExterior);
    return id;
  }

  // Directed edge ids of the recorded triangles' sides: `triangle_edges` holds the undirected
  // ids known when each was found, the others are looked up (in parallel: the map is only read).
  // Triangles with a dead side, or a side never enqueued because another side was dead, are
  // dropped: no triangulation uses them.
  void finish(OrderKCandidates& c) const {
    std::size_t nt = c.num_triangles(), threads = sweepers_.size();
    std::vector<std::uint8_t> usable(nt, 1);
    run_on_threads(static_cast<unsigned>(threads), [&](unsigned part, const std::atomic<bool>&) {
      for (std::size_t t = part * nt / threads; t < (part + 1) * nt / threads; ++t)
        for (int i = 0; i < 3; ++i) {
          std::int32_t a = c.triangles[3 * t + i], b = c.triangles[3 * t + (i + 1) % 3];
          std::int32_t e = c.triangle_edges[3 * t + i];
          if (e < 0) e = map_.find(a, b);
          if (e < 0 || dead_[e]) usable[t] = 0;
          c.triangle_edges[3 * t + i] = 2 * e + (a < b ? 0 : 1);
        }
    });
    std::size_t kept = 0;
    for (std::size_t t = 0; t < nt; ++t) {
      if (!usable[t]) continue;
      for (int i = 0; i < 3; ++i) {
        c.triangles[3 * kept + i] = c.triangles[3 * t + i];
        c.triangle_edges[3 * kept + i] = c.triangle_edges[3 * t + i];
      }
      c.orders[kept++] = c.orders[t];
    }
    c.triangles.resize(3 * kept);
    c.triangle_edges.resize(3 * kept);
    c.orders.resize(kept);
  }

  const Point* p_;
  Adjacency adj_;
  EdgeMap map_;
  OrderKCandidates out_;
  std::vector<std::int32_t> seed_;
  std::vector<std::uint8_t> dead_, exterior_;
  std::vector<Sweeper> sweepers_;
  std::vector<EdgeSet> seen_new_;  // per thread: the new edges of a block
};

}  // namespace

OrderKCandidates order_k_candidates(const Point* points, std::size_t n, const Triangulation& dt,
                                    int k, Progress& progress, int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Enumerator enumerator(points, n, dt, k, threads);
  return enumerator.run(dt, progress);
}

OrderKCandidates polygon_order_k_candidates(const Point* points, std::size_t n,
                                            const Triangulation& dt,
                                            const std::vector<std::int32_t>& boundary, int k,
                                            Progress& progress, int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Enumerator enumerator(points, n, dt, k, threads, &boundary);
  return enumerator.run_polygon(dt, boundary, progress);
}

}  // namespace optimaltin
