#include "optimaltin/stabbing_flip.hpp"

#include <algorithm>
#include <deque>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/measures.hpp"
#include "optimaltin/order_walk.hpp"

namespace optimaltin {

// ---------------------------------------------------------------------------------------------
// RangeAddMax

RangeAddMax::RangeAddMax(const std::vector<std::int32_t>& initial) : n_(initial.size()) {
  while (leaves_ < n_) leaves_ <<= 1;
  node_.assign(2 * leaves_, Node{kNone, 0});
  for (std::size_t i = 0; i < n_; ++i) node_[leaves_ + i].max = initial[i];
  for (std::size_t node = leaves_ - 1; node >= 1; --node) pull(node);
}

void RangeAddMax::pull(std::size_t node) {
  node_[node].max = std::max(node_[2 * node].max, node_[2 * node + 1].max) + node_[node].add;
}

// Bottom-up over the O(log n) nodes covering [lo, hi), then the two boundary paths re-pulled.
void RangeAddMax::add(std::int32_t lo, std::int32_t hi, std::int32_t by) {
  if (lo >= hi) return;
  std::size_t l = leaves_ + static_cast<std::size_t>(lo), r = leaves_ + static_cast<std::size_t>(hi);
  std::size_t first = l, last = r - 1;
  for (; l < r; l >>= 1, r >>= 1) {
    if (l & 1) node_[l].max += by, node_[l++].add += by;
    if (r & 1) node_[--r].max += by, node_[r].add += by;
  }
  for (first >>= 1; first >= 1; first >>= 1) pull(first);
  for (last >>= 1; last >= 1; last >>= 1) pull(last);
}

// The two boundary leaves climb until they are siblings; what each side has taken lies in the
// subtree of its current node, so that node's pending add applies to it.
std::int32_t RangeAddMax::max(std::int32_t lo, std::int32_t hi) const {
  if (lo >= hi) return kNone;
  std::size_t l = leaves_ + static_cast<std::size_t>(lo), r = leaves_ + static_cast<std::size_t>(hi - 1);
  std::int32_t best = node_[l].max;
  if (l != r) {
    std::int32_t right = node_[r].max;
    for (; (l >> 1) != (r >> 1); l >>= 1, r >>= 1) {
      if (!(l & 1)) best = std::max(best, node_[l + 1].max);
      if (r & 1) right = std::max(right, node_[r - 1].max);
      best += node_[l >> 1].add;
      right += node_[r >> 1].add;
    }
    best = std::max(best, right);
  }
  for (l >>= 1; l >= 1; l >>= 1) best += node_[l].add;
  return best;
}

std::int32_t RangeAddMax::value(std::int32_t i) const {
  std::size_t node = leaves_ + static_cast<std::size_t>(i);
  std::int32_t v = node_[node].max;
  for (node >>= 1; node >= 1; node >>= 1) v += node_[node].add;
  return v;
}

// ---------------------------------------------------------------------------------------------
// Loads

std::vector<std::int32_t> stab_loads(const StabAxis& axis, const Triangulation& t) {
  std::vector<std::int32_t> diff(axis.stabs() + 1, 0);
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    auto e = static_cast<std::int32_t>(i);
    if (t.halfedges[e] >= 0 && t.halfedges[e] < e) continue;  // each edge once
    std::int32_t lo, hi;
    axis.crossed(t.triangles[e], t.triangles[next_halfedge(e)], lo, hi);
    ++diff[lo];
    --diff[hi];
  }
  std::vector<std::int32_t> load(axis.stabs());
  std::int32_t run = 0;
  for (std::size_t g = 0; g < load.size(); ++g) load[g] = run += diff[g];
  return load;
}

std::int32_t stabbing_number(const Point* points, std::size_t n, const Triangulation& t) {
  std::int32_t best = 0;
  for (int a = 0; a < 2; ++a)
    for (std::int32_t l : stab_loads(stab_axis(points, n, a), t)) best = std::max(best, l);
  return best;
}

// ---------------------------------------------------------------------------------------------
// The heuristic

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("stabbing_flip: " + what);
}

// Structure of a triangulation of all the points: what the stab walks and the flips rely on.
void check_triangulation(const Point* points, std::size_t n, const Triangulation& tr,
                         const std::string& name) {
  const auto& t = tr.triangles;
  const auto& h = tr.halfedges;
  std::size_t m3 = t.size();
  require(m3 > 0 && m3 % 3 == 0 && h.size() == m3, name + ": triangles/halfedges sizes do not match");
  require(m3 < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
          name + ": too many triangles");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::int32_t v : t) {
    require(v >= 0 && static_cast<std::size_t>(v) < n, name + ": vertex index out of range");
    seen[v] = 1;
  }
  require(std::find(seen.begin(), seen.end(), 0) == seen.end(),
          name + ": every point must be a vertex");
  std::size_t hull = 0;
  for (std::size_t i = 0; i < m3; ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = h[i];
    if (f < 0) {
      require(f == -1, name + ": halfedge index out of range");
      ++hull;
      continue;
    }
    require(static_cast<std::size_t>(f) < m3 && f / 3 != e / 3 && h[f] == e &&
                t[f] == t[next_halfedge(e)] && t[next_halfedge(f)] == t[e],
            name + ": inconsistent halfedges");
  }
  for (std::size_t i = 0; i < m3; i += 3)
    require(orient(points[t[i]], points[t[i + 1]], points[t[i + 2]]) > 0,
            name + ": triangles must be counter-clockwise and non-degenerate");
  // Euler: a triangulation of n points with `hull` boundary edges has 2n - hull - 2 triangles.
  require(m3 / 3 + hull + 2 == 2 * n, name + ": not a triangulation of the point set");
}

void validate(const Point* points, std::size_t n, const Triangulation& start, int k,
              const Triangulation* dt) {
  require(k >= -1, "k must be -1 (unrestricted) or >= 0");
  require(n >= 3, "needs at least 3 points");
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return lex_less(points[a], points[b]); });
  for (std::size_t i = 1; i < n; ++i)
    require(!(points[order[i - 1]] == points[order[i]]), "duplicate points");
  check_triangulation(points, n, start, "start");
  if (k < 0) return;
  require(dt != nullptr, "k >= 0 needs the Delaunay triangulation dt");
  check_triangulation(points, n, *dt, "dt");
  require(locally_delaunay(points, dt->triangles.data(), dt->halfedges.data(), dt->size()),
          "dt must be a Delaunay triangulation");
}

struct Range {
  std::int32_t lo, hi;  // gaps [lo, hi) of one axis
};

// Parts of `a` outside `b` (at most two, possibly empty).
inline void minus(Range a, Range b, Range out[2]) {
  out[0] = {a.lo, std::min(a.hi, b.lo)};
  out[1] = {std::max(a.lo, b.hi), a.hi};
}

class StabbingFlip {
 public:
  StabbingFlip(const Point* points, std::size_t n, const Triangulation& start, int k,
               const Triangulation* dt, Progress& progress)
      : p_(points), k_(k), progress_(progress), axis_{stab_axis(points, n, 0), stab_axis(points, n, 1)},
        tri_(start.triangles), half_(start.halfedges),
        tree_{RangeAddMax(stab_loads(axis_[0], start)), RangeAddMax(stab_loads(axis_[1], start))},
        queued1_(tri_.size(), 0), queued2_(tri_.size(), 0) {
    if (k >= 0) walk_ = std::make_unique<OrderWalk>(points, n, *dt);
    cluster_triangles();
    index_hull();
  }

  Triangulation run(StabbingFlipStats* stats) {
    if (stats) stats->start_stabbing = stabbing();
    for (std::size_t e = 0; e < half_.size(); ++e)
      if (half_[e] > static_cast<std::int32_t>(e)) push(q2_, queued2_, static_cast<std::int32_t>(e));
    bool sweep = true;
    for (;;) {
      phase1(sweep);
      if (!phase2(sweep)) break;
    }
    progress_.report(1.0);
    if (stats) {
      stats->final_stabbing = stabbing();
      stats->phase1_flips = flips1_;
      stats->phase2_flips = flips2_;
      stats->sweeps = sweeps_;
      stats->walked_stabs = walked_;
      stats->evaluated = evaluated_;
      for (int a = 0; a < 2; ++a) {
        stats->loads[a].resize(tree_[a].size());
        for (std::size_t g = 0; g < tree_[a].size(); ++g)
          stats->loads[a][g] = tree_[a].value(static_cast<std::int32_t>(g));
      }
    }
    return restore_order();
  }

 private:
  // The quad of interior half-edge e = a->b in triangle (v, a, b), twin b->a in (b, a, c).
  struct Quad {
    std::int32_t v, a, b, c;
  };
  Quad quad(std::int32_t e) const {
    return {tri_[prev_halfedge(e)], tri_[e], tri_[next_halfedge(e)],
            tri_[prev_halfedge(half_[e])]};
  }
  Range range(int axis, std::int32_t u, std::int32_t w) const {
    Range r;
    axis_[axis].crossed(u, w, r.lo, r.hi);
    return r;
  }
  std::int32_t stabbing() const { return std::max(std::max(tree_[0].max(), tree_[1].max()), 0); }
  // The amount of work is unknown in advance: the fraction is the work done (walk steps and
  // tried edges) against that plus what is queued, kept monotone.
  void tick() {
    fraction_ = std::max(fraction_, static_cast<double>(done_) /
                                        static_cast<double>(done_ + q1_.size() + q2_.size() + 1));
    progress_.tick(fraction_);
  }

  // Stab walks step to adjacent triangles: stored in Hilbert order of their centroids they stay
  // within few cache lines. slot_[i] = the input slot of internal triangle i.
  void cluster_triangles() {
    std::size_t m = tri_.size() / 3;
    std::vector<Point> centre(m);
    for (std::size_t t = 0; t < m; ++t) {
      const Point &a = p_[tri_[3 * t]], &b = p_[tri_[3 * t + 1]], &c = p_[tri_[3 * t + 2]];
      centre[t] = {(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3};  // an ordering key only
    }
    slot_ = hilbert_order(centre.data(), m);
    std::vector<std::int32_t> where(m);
    for (std::size_t i = 0; i < m; ++i) where[slot_[i]] = static_cast<std::int32_t>(i);
    permute(slot_, where);
  }

  // Rewrites the mesh so that internal triangle i is old triangle from[i]; to = inverse of from.
  void permute(const std::vector<std::int32_t>& from, const std::vector<std::int32_t>& to) {
    std::vector<std::int32_t> tri(tri_.size()), half(half_.size());
    for (std::size_t i = 0; i < from.size(); ++i)
      for (int j = 0; j < 3; ++j) {
        std::int32_t old = 3 * from[i] + j, twin = half_[old];
        tri[3 * i + j] = tri_[old];
        half[3 * i + j] = twin < 0 ? -1 : 3 * to[twin / 3] + twin % 3;
      }
    tri_.swap(tri);
    half_.swap(half);
  }

  // The result in the input's slots: internal triangle i goes back to slot slot_[i].
  Triangulation restore_order() {
    std::vector<std::int32_t> back(slot_.size());
    for (std::size_t i = 0; i < slot_.size(); ++i) back[slot_[i]] = static_cast<std::int32_t>(i);
    permute(back, slot_);
    return Triangulation{std::move(tri_), std::move(half_)};
  }

  // Hull edges keep their identity under flips (only their slot moves): per stab of each axis,
  // one hull edge crossing it is where the walks of that stab start.
  void index_hull() {
    hull_id_.assign(half_.size(), -1);
    for (std::size_t e = 0; e < half_.size(); ++e)
      if (half_[e] < 0) {
        hull_id_[e] = static_cast<std::int32_t>(hull_slot_.size());
        hull_slot_.push_back(static_cast<std::int32_t>(e));
      }
    for (int a = 0; a < 2; ++a) {
      first_hull_[a].assign(axis_[a].stabs(), -1);
      for (std::size_t id = 0; id < hull_slot_.size(); ++id) {
        std::int32_t e = hull_slot_[id];
        Range r = range(a, tri_[e], tri_[next_halfedge(e)]);
        for (std::int32_t g = r.lo; g < r.hi; ++g)
          if (first_hull_[a][g] < 0) first_hull_[a][g] = static_cast<std::int32_t>(id);
      }
      require(std::find(first_hull_[a].begin(), first_hull_[a].end(), -1) == first_hull_[a].end(),
              "start: boundary is not a closed hull");
    }
  }

  bool crosses(int axis, std::int32_t e, std::int32_t gap) const {
    Range r = range(axis, tri_[e], tri_[next_halfedge(e)]);
    return r.lo <= gap && gap < r.hi;
  }

  // Calls f(e) for one half-edge of every interior edge crossing stab `gap`, walking the line
  // through the triangles it crosses (two crossed edges each) from one hull edge to the other,
  // until f returns true (it may then have changed the mesh).
  template <class F>
  void walk_stab(int axis, std::int32_t gap, F&& f) {
    ++walked_;
    std::int32_t g = hull_slot_[first_hull_[axis][gap]];
    for (std::size_t steps = 0;; ++steps) {
      if (steps > tri_.size()) throw std::logic_error("stabbing_flip: stab walk did not end");
      ++done_;
      tick();
      std::int32_t h = next_halfedge(g);
      if (!crosses(axis, h, gap)) h = prev_halfedge(g);
      if (half_[h] < 0 || f(h)) return;
      g = half_[h];
    }
  }

  void push(std::deque<std::int32_t>& q, std::vector<std::uint8_t>& queued, std::int32_t e) {
    if (half_[e] >= 0 && half_[e] < e) e = half_[e];  // one slot per edge
    if (queued[e]) return;
    queued[e] = 1;
    q.push_back(e);
  }

  // One pass over the stabs at the current maximum m: each is walked until a phase 1 move that
  // lowers it is found and made (the rest of its edges are stale then: a flip lowers a stab by
  // at most one), and the queue of changed quads is drained after each. Returns whether anything
  // flipped; a pass without a flip has tried every edge that lowers a maximum stab, that is
  // every possible phase 1 move.
  bool sweep() {
    ++sweeps_;
    bool flipped = false;
    std::int32_t m = stabbing();
    for (int a = 0; a < 2; ++a) {
      if (tree_[a].max() != m) continue;
      gaps_.clear();
      tree_[a].for_each_equal(m, [&](std::int32_t gap) { gaps_.push_back(gap); });
      for (std::int32_t gap : gaps_) {
        if (stabbing() != m) return true;  // the maximum dropped: a new pass
        if (tree_[a].value(gap) != m) continue;
        walk_stab(a, gap, [&](std::int32_t e) {
          ++evaluated_;
          if (!lowers(a, e, gap, gap + 1) || !phase1_move(e, m)) return false;
          apply(e, m);
          ++flips1_;
          return flipped = true;
        });
        flipped = drain() || flipped;
      }
    }
    return flipped;
  }

  // Whether flipping interior edge e removes it from some stab of gaps [from, to) on `axis`.
  bool lowers(int axis, std::int32_t e, std::int32_t from, std::int32_t to) const {
    Quad q = quad(e);
    Range old_r = range(axis, q.a, q.b), new_r = range(axis, q.v, q.c), parts[2];
    minus(old_r, new_r, parts);
    for (const Range& r : parts)
      if (std::max(r.lo, from) < std::min(r.hi, to)) return true;
    return false;
  }

  bool orders_ok(const Quad& q) {
    if (!walk_) return true;
    auto tick = [this] { progress_.tick(fraction_); };
    return walk_->order(q.v, q.a, q.c, k_, tick) <= k_ && walk_->order(q.v, q.c, q.b, k_, tick) <= k_;
  }
  bool convex(const Quad& q) const {
    return orient(p_[q.v], p_[q.a], p_[q.c]) > 0 && orient(p_[q.v], p_[q.c], p_[q.b]) > 0;
  }

  // Phase 1: lowers a stab at load m and raises none to m or above.
  bool phase1_move(std::int32_t e, std::int32_t m) {
    Quad q = quad(e);
    Range lower[2][2], raise[2][2];
    bool lowers = false, hits = false;
    for (int a = 0; a < 2; ++a) {
      Range old_r = range(a, q.a, q.b), new_r = range(a, q.v, q.c);
      minus(old_r, new_r, lower[a]);
      minus(new_r, old_r, raise[a]);
      for (const Range& r : lower[a]) lowers = lowers || r.lo < r.hi;
    }
    if (!lowers || !convex(q)) return false;  // cheap rejections first
    for (int a = 0; a < 2 && !hits; ++a)
      for (const Range& r : lower[a]) hits = hits || tree_[a].max(r.lo, r.hi) == m;
    if (!hits) return false;
    for (int a = 0; a < 2; ++a)
      for (const Range& r : raise[a])
        if (tree_[a].max(r.lo, r.hi) > m - 2) return false;
    return orders_ok(q);
  }

  // Phase 2: raises no load and shortens the edge. With cd's ranges inside ab's on both axes,
  // |cd| <= |ab| exactly, equal iff both ranges coincide (see the header).
  bool phase2_move(std::int32_t e) {
    Quad q = quad(e);
    bool shorter = false;
    for (int a = 0; a < 2; ++a) {
      Range old_r = range(a, q.a, q.b), new_r = range(a, q.v, q.c);
      if (new_r.lo < old_r.lo || new_r.hi > old_r.hi) return false;
      shorter = shorter || new_r.lo != old_r.lo || new_r.hi != old_r.hi;
    }
    return shorter && convex(q) && orders_ok(q);
  }

  void link(std::int32_t x, std::int32_t y) {
    half_[x] = y;
    if (y >= 0) half_[y] = x;
  }

  // Flips e = a->b of (v, a, b) with twin's (b, a, c) into (v, a, c), (v, c, b), moving the loads
  // and the hull slots; queues the quad's edges. Returns true when a stab that had load m - 1
  // lost one (it may unblock moves of other edges) or the maximum dropped.
  bool apply(std::int32_t e, std::int32_t m) {
    Quad q = quad(e);
    bool unblocks = false;
    for (int a = 0; a < 2; ++a) {
      Range old_r = range(a, q.a, q.b), new_r = range(a, q.v, q.c), parts[2];
      minus(old_r, new_r, parts);
      for (const Range& r : parts) {
        unblocks = unblocks || tree_[a].max(r.lo, r.hi) >= m - 1;
        tree_[a].add(r.lo, r.hi, -1);
      }
      minus(new_r, old_r, parts);
      for (const Range& r : parts) tree_[a].add(r.lo, r.hi, +1);
    }
    flip(e);
    std::int32_t t0 = e - e % 3, t1 = half_[t0 + 2] - half_[t0 + 2] % 3;
    for (std::int32_t s : {t0, t0 + 1, t0 + 2, t1 + 1, t1 + 2}) {
      push(q1_, queued1_, s);
      push(q2_, queued2_, s);
    }
    return unblocks || stabbing() < m;
  }

  void flip(std::int32_t e) {
    std::int32_t f = half_[e];
    std::int32_t t0 = e - e % 3, t1 = f - f % 3;
    Quad q = quad(e);
    // Outer edges va, ac, cb, bv: their old slots, their slots in (v, a, c), (v, c, b).
    const std::int32_t from[4] = {prev_halfedge(e), next_halfedge(f), prev_halfedge(f),
                                  next_halfedge(e)};
    const std::int32_t to[4] = {t0, t0 + 1, t1 + 1, t1 + 2};
    std::int32_t twin[4], hull[4];
    for (int i = 0; i < 4; ++i) twin[i] = half_[from[i]], hull[i] = hull_id_[from[i]];
    tri_[t0] = q.v, tri_[t0 + 1] = q.a, tri_[t0 + 2] = q.c;
    tri_[t1] = q.v, tri_[t1 + 1] = q.c, tri_[t1 + 2] = q.b;
    for (int i = 0; i < 4; ++i) {
      link(to[i], twin[i]);
      hull_id_[to[i]] = hull[i];
      if (hull[i] >= 0) hull_slot_[hull[i]] = to[i];
    }
    link(t0 + 2, t1);
    hull_id_[t0 + 2] = hull_id_[t1] = -1;
  }

  // Phase 1 moves among the queued edges (quads changed by flips); returns whether any flipped.
  bool drain() {
    bool flipped = false;
    while (!q1_.empty()) {
      std::int32_t e = q1_.front();
      q1_.pop_front();
      queued1_[e] = 0;
      ++done_;
      tick();
      if (half_[e] < 0) continue;
      ++evaluated_;
      std::int32_t m = stabbing();
      if (!phase1_move(e, m)) continue;
      apply(e, m);
      ++flips1_;
      flipped = true;
    }
    return flipped;
  }

  // Phase 1 to exhaustion. Sweeps repeat while flips may have enabled moves of edges not queued;
  // `sweep` says whether the state on entry needs one (see phase2).
  void phase1(bool sweep_needed) {
    for (;;) {
      sweep_needed = drain() || sweep_needed;
      if (!sweep_needed) return;
      sweep_needed = sweep();
    }
  }

  // One phase 2 move, if any; false when none is left (the queue is exact: the move depends on
  // the quad alone). No stab at the maximum loses load in it (that would be a phase 1 move), so
  // other edges' phase 1 moves can only appear if a stab at m - 1 drops to m - 2: `sweep`.
  bool phase2(bool& sweep_needed) {
    while (!q2_.empty()) {
      std::int32_t e = q2_.front();
      q2_.pop_front();
      queued2_[e] = 0;
      ++done_;
      tick();
      if (half_[e] < 0 || !phase2_move(e)) continue;
      sweep_needed = apply(e, stabbing());
      ++flips2_;
      return true;
    }
    return false;
  }

  const Point* p_;
  int k_;
  Progress& progress_;
  StabAxis axis_[2];
  std::vector<std::int32_t> tri_, half_;  // the current mesh
  RangeAddMax tree_[2];                   // loads per stab
  std::vector<std::int32_t> hull_id_;     // per slot: hull edge id, or -1
  std::vector<std::int32_t> hull_slot_;   // per hull edge id: its current slot
  std::vector<std::int32_t> first_hull_[2];
  std::vector<std::int32_t> gaps_;                         // sweep scratch
  std::vector<std::int32_t> slot_;                         // per internal triangle: input slot
  std::vector<std::uint8_t> queued1_, queued2_;
  std::deque<std::int32_t> q1_, q2_;
  std::unique_ptr<OrderWalk> walk_;
  std::size_t flips1_ = 0, flips2_ = 0, sweeps_ = 0, walked_ = 0, evaluated_ = 0, done_ = 0;
  double fraction_ = 0.0;
};

}  // namespace

Triangulation stabbing_flip(const Point* points, std::size_t n, const Triangulation& start, int k,
                            const Triangulation* dt, Progress& progress,
                            StabbingFlipStats* stats) {
  validate(points, n, start, k, dt);
  return StabbingFlip(points, n, start, k, dt, progress).run(stats);
}

}  // namespace optimaltin
