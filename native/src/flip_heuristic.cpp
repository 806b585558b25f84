#include "optimaltin/flip_heuristic.hpp"

#include <algorithm>
#include <array>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimaltin/measures.hpp"
#include "optimaltin/order_walk.hpp"

namespace optimaltin {
namespace {

struct Edge {
  std::int32_t u, w;
};

// A move that removes local minimum v: flip link edge `link` (a->b in triangle v, a, b) to vc,
// then, for a two-flip, the far edge `second` of a new triangle (0: none, 1: cb, 2: ac) to vd.
struct Move {
  std::int32_t link = -1;
  int second = 0;
  int max_order = std::numeric_limits<int>::max();
  std::int32_t low_rank = std::numeric_limits<std::int32_t>::max();  // lowest new neighbour of v
  bool better_than(const Move& o) const {
    return max_order != o.max_order ? max_order < o.max_order : low_rank < o.low_rank;
  }
};

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("flip_minima_heuristic: ") + what);
}

// The input must be what the walk-based order count relies on: a Delaunay triangulation of all
// the points with consistent twins (an order computed on anything else would be wrong silently).
// With check_dt false (the caller's own Delaunay output) only what memory safety needs is
// checked: sizes and index ranges, not twins, orientations, Euler's count or the empty circles.
void validate(const Point* points, const std::int32_t* rank, std::size_t n,
              const Triangulation& dt, int k, bool check_dt) {
  require(k >= 0, "k must be >= 0");
  require(n >= 3, "needs at least 3 points");
  const auto& t = dt.triangles;
  const auto& h = dt.halfedges;
  std::size_t m3 = t.size();
  require(m3 > 0 && m3 % 3 == 0 && h.size() == m3, "triangles/halfedges sizes do not match");
  require(m3 < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
          "too many triangles");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::int32_t v : t) {
    require(v >= 0 && static_cast<std::size_t>(v) < n, "triangle vertex index out of range");
    seen[v] = 1;
  }
  require(std::find(seen.begin(), seen.end(), 0) == seen.end(),
          "every point must be a vertex of the triangulation");
  std::size_t hull = 0;
  for (std::size_t i = 0; i < m3; ++i) {
    auto e = static_cast<std::int32_t>(i);
    std::int32_t f = h[i];
    if (f < 0) {
      require(f == -1, "halfedge index out of range");
      ++hull;
      continue;
    }
    require(static_cast<std::size_t>(f) < m3, "halfedge index out of range");
    if (check_dt)
      require(f / 3 != e / 3 && h[f] == e && t[f] == t[next_halfedge(e)] &&
                  t[next_halfedge(f)] == t[e],
              "inconsistent halfedges");
  }
  if (check_dt) {
    for (std::size_t i = 0; i < m3; i += 3)
      require(orient_filtered(points[t[i]], points[t[i + 1]], points[t[i + 2]]) > 0,
              "triangles must be counter-clockwise and non-degenerate");
    // Euler: a triangulation of n points with `hull` boundary edges has 2n - hull - 2
    // triangles.
    require(m3 / 3 + hull + 2 == 2 * n, "not a triangulation of the plane point set");
    require(locally_delaunay(points, t.data(), h.data(), m3 / 3),
            "dt must be a Delaunay triangulation");
  }
  std::fill(seen.begin(), seen.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    require(rank[i] >= 0 && static_cast<std::size_t>(rank[i]) < n && !seen[rank[i]],
            "rank must be a permutation of 0..n-1");
    seen[rank[i]] = 1;
  }
}

class FlipHeuristic {
 public:
  FlipHeuristic(const Point* points, const std::int32_t* rank, std::size_t n,
                const Triangulation& dt, int k, bool hull_minima, bool two_flips,
                Progress& progress)
      : p_(points), rank_(rank), k_(k), two_flips_(two_flips), progress_(progress),
        tri_(dt.triangles), half_(dt.halfedges), out_(n, -1), lower_(n, 0), counted_(n, 1),
        mark_(n, 0), queued_(n, 0), walk_(points, n, dt) {
    // out_[v]: an outgoing half-edge of v; for a hull vertex its outgoing hull half-edge, the
    // most clockwise one, so that a counter-clockwise walk from it covers the whole fan.
    for (std::size_t i = 0; i < tri_.size(); ++i) {
      std::int32_t v = tri_[i];
      if (out_[v] < 0 || half_[i] < 0) out_[v] = static_cast<std::int32_t>(i);
      if (half_[i] < 0 && !hull_minima) counted_[v] = 0;
    }
    for (std::size_t i = 0; i < tri_.size(); ++i) {
      auto e = static_cast<std::int32_t>(i);
      if (half_[e] < 0 || e < half_[e]) ++lower_[higher(tri_[e], tri_[next_halfedge(e)])];
    }
  }

  Triangulation run(const std::vector<std::int32_t>* seeds) {
    if (seeds)
      for (std::int32_t v : *seeds) push(v);
    else
      for (std::size_t v = 0; v < out_.size(); ++v) push(static_cast<std::int32_t>(v));
    std::size_t done = 0;
    while (!queue_.empty()) {
      std::int32_t v = queue_.front();
      queue_.pop_front();
      queued_[v] = 0;
      fraction_ = std::max(fraction_, static_cast<double>(done) / (done + queue_.size() + 1));
      ++done;
      progress_.tick(fraction_);
      if (!is_counted_minimum(v)) continue;  // a flip elsewhere already gave it a lower neighbour
      Move best = best_single(v);
      if (best.link < 0 && two_flips_) best = best_double(v);
      if (best.link >= 0) apply(best);
    }
    progress_.report(1.0);
    return Triangulation{std::move(tri_), std::move(half_)};
  }

 private:
  std::int32_t higher(std::int32_t x, std::int32_t y) const { return rank_[x] > rank_[y] ? x : y; }
  bool is_counted_minimum(std::int32_t v) const { return counted_[v] && lower_[v] == 0; }
  void push(std::int32_t v) {
    if (!queued_[v] && is_counted_minimum(v)) {
      queued_[v] = 1;
      queue_.push_back(v);
    }
  }
  int orient(std::int32_t a, std::int32_t b, std::int32_t c) const {
    return orient_filtered(p_[a], p_[b], p_[c]);
  }
  std::uint32_t new_stamp() {
    if (++stamp_ == 0) {  // wrapped: clear so that no old mark equals a new stamp
      std::fill(mark_.begin(), mark_.end(), 0);
      stamp_ = 1;
    }
    return stamp_;
  }

  // Order of ccw a, b, c, or k + 1 as soon as it exceeds k (order_walk.hpp, over dt).
  int order(std::int32_t a, std::int32_t b, std::int32_t c) {
    return walk_.order(a, b, c, k_, [this] { progress_.tick(fraction_); });
  }

  // Largest order of the given ccw triangles, or k + 1 as soon as one exceeds k.
  int max_order(std::initializer_list<std::array<std::int32_t, 3>> triangles) {
    int worst = 0;
    for (const auto& t : triangles) {
      worst = std::max(worst, order(t[0], t[1], t[2]));
      if (worst > k_) break;
    }
    return worst;
  }

  // Exact change in the number of counted minima when edges `removed` are replaced by `added`
  // (only the higher endpoint of an edge changes its count of lower neighbours).
  int minima_delta(std::initializer_list<Edge> removed, std::initializer_list<Edge> added) const {
    std::int32_t vertex[4];
    int change[4], used = 0;
    auto bump = [&](const Edge& e, int by) {
      std::int32_t h = higher(e.u, e.w);
      for (int i = 0; i < used; ++i)
        if (vertex[i] == h) return void(change[i] += by);
      vertex[used] = h;
      change[used++] = by;
    };
    for (const Edge& e : removed) bump(e, -1);
    for (const Edge& e : added) bump(e, +1);
    int delta = 0;
    for (int i = 0; i < used; ++i)
      if (counted_[vertex[i]])
        delta += int(lower_[vertex[i]] + change[i] == 0) - int(lower_[vertex[i]] == 0);
    return delta;
  }

  // Calls f(e) for each outgoing half-edge e of v, counter-clockwise. f must not flip.
  template <class F>
  void for_each_out(std::int32_t v, F f) const {
    std::int32_t first = out_[v], e = first;
    do {
      f(e);
      e = half_[prev_halfedge(e)];
    } while (e >= 0 && e != first);
  }

  template <class F>
  void for_each_neighbour(std::int32_t v, F f) const {
    std::int32_t first = out_[v], e = first;
    for (;;) {
      f(tri_[next_halfedge(e)]);
      std::int32_t p = prev_halfedge(e);
      e = half_[p];
      if (e < 0) return f(tri_[p]);  // hull vertex: the incoming hull edge closes the fan
      if (e == first) return;
    }
  }

  // Single flips: link edge ab of v -> vc with c lower than v.
  Move best_single(std::int32_t v) {
    Move best;
    for_each_out(v, [&](std::int32_t e) {
      progress_.tick(fraction_);
      std::int32_t l = next_halfedge(e), f = half_[l];
      if (f < 0) return;
      std::int32_t a = tri_[l], b = tri_[next_halfedge(l)], c = tri_[prev_halfedge(f)];
      if (rank_[c] > rank_[v]) return;  // v would stay a minimum
      if (minima_delta({{a, b}}, {{v, c}}) >= 0) return;
      if (orient(v, a, c) <= 0 || orient(v, c, b) <= 0) return;  // quad v, a, c, b not convex
      Move m{l, 0, max_order({{v, a, c}, {v, c, b}}), rank_[c]};
      if (m.max_order <= k_ && m.better_than(best)) best = m;
    });
    return best;
  }

  // Two flips: ab -> vc (convex quad v, a, c, b), then far edge cb -> vd (convex quad v, c, d, b)
  // or ac -> vd (convex quad v, a, d, c). Final triangles v,a,c + v,c,d + v,d,b or
  // v,a,d + v,d,c + v,c,b; the intermediate triangle is not required to be order-k.
  Move best_double(std::int32_t v) {
    Move best;
    for_each_out(v, [&](std::int32_t e) {
      std::int32_t l = next_halfedge(e), f = half_[l];
      if (f < 0) return;
      std::int32_t a = tri_[l], b = tri_[next_halfedge(l)], c = tri_[prev_halfedge(f)];
      if (orient(v, a, c) <= 0 || orient(v, c, b) <= 0) return;
      for (int second : {1, 2}) {
        progress_.tick(fraction_);
        std::int32_t g = half_[second == 1 ? prev_halfedge(f) : next_halfedge(f)];
        if (g < 0) continue;
        std::int32_t d = tri_[prev_halfedge(g)];
        std::int32_t low = std::min(rank_[c], rank_[d]);
        if (low > rank_[v]) continue;  // v would stay a minimum
        Edge far = second == 1 ? Edge{c, b} : Edge{a, c};
        if (minima_delta({{a, b}, far}, {{v, c}, {v, d}}) >= 0) continue;
        Move m{l, second, 0, low};
        if (second == 1) {
          if (orient(v, c, d) <= 0 || orient(v, d, b) <= 0) continue;
          m.max_order = max_order({{v, a, c}, {v, c, d}, {v, d, b}});
        } else {
          if (orient(v, a, d) <= 0 || orient(v, d, c) <= 0) continue;
          m.max_order = max_order({{v, a, d}, {v, d, c}, {v, c, b}});
        }
        if (m.max_order <= k_ && m.better_than(best)) best = m;
      }
    });
    return best;
  }

  void link(std::int32_t x, std::int32_t y) {
    half_[x] = y;
    if (y >= 0) half_[y] = x;
  }

  // Flips edge e = a->b of triangle (v, a, b) with the twin's triangle (b, a, c): the two slots
  // become (v, a, c) and (v, c, b). Returns the first slot of each.
  std::pair<std::int32_t, std::int32_t> flip(std::int32_t e) {
    std::int32_t f = half_[e];
    std::int32_t t0 = e - e % 3, t1 = f - f % 3;
    std::int32_t v = tri_[prev_halfedge(e)], a = tri_[e], b = tri_[next_halfedge(e)];
    std::int32_t c = tri_[prev_halfedge(f)];
    // Twins of the four outer edges, read before any slot is rewritten.
    std::int32_t va = half_[prev_halfedge(e)], bv = half_[next_halfedge(e)];
    std::int32_t ac = half_[next_halfedge(f)], cb = half_[prev_halfedge(f)];
    tri_[t0] = v, tri_[t0 + 1] = a, tri_[t0 + 2] = c;
    tri_[t1] = v, tri_[t1 + 1] = c, tri_[t1 + 2] = b;
    link(t0, va);
    link(t0 + 1, ac);
    link(t0 + 2, t1);
    link(t1 + 1, cb);
    link(t1 + 2, bv);
    // Vertices whose out-edge slot was rewritten get a slot of the new pair again, their hull
    // half-edge if they have one there (hull edges are never flipped, only moved).
    for (std::int32_t x : {v, a, b, c}) {
      std::int32_t t = out_[x] - out_[x] % 3;
      if (t != t0 && t != t1) continue;
      std::int32_t pick = -1;
      for (std::int32_t s : {t0, t0 + 1, t0 + 2, t1, t1 + 1, t1 + 2})
        if (tri_[s] == x && (pick < 0 || half_[s] < 0)) pick = s;
      out_[x] = pick;
    }
    return {t0, t1};
  }

  void apply(const Move& m) {
    std::int32_t v = tri_[prev_halfedge(m.link)], a = tri_[m.link];
    std::int32_t b = tri_[next_halfedge(m.link)], c = tri_[prev_halfedge(half_[m.link])];
    auto [t0, t1] = flip(m.link);  // t0 = (v, a, c), t1 = (v, c, b)
    std::int32_t touched[5] = {v, a, b, c, -1};
    std::vector<Edge> removed{{a, b}}, added{{v, c}};
    if (m.second) {
      std::int32_t far = m.second == 1 ? t1 + 1 : t0 + 1;  // c->b in t1 or a->c in t0
      removed.push_back({tri_[far], tri_[next_halfedge(far)]});
      std::int32_t d = tri_[prev_halfedge(half_[far])];
      flip(far);
      added.push_back({v, d});
      touched[4] = d;
    }
    for (const Edge& e : removed) --lower_[higher(e.u, e.w)];
    for (const Edge& e : added) ++lower_[higher(e.u, e.w)];
    // Re-examine the minima whose candidate moves may have changed: those whose star or the
    // triangles across it changed, or whose link (two-flip: second ring) holds a vertex whose
    // lower-neighbour count changed. All lie within one (two) rings of the touched vertices.
    std::uint32_t s = new_stamp();
    std::vector<std::int32_t>& ring = stack_;
    ring.clear();
    for (std::int32_t x : touched)
      if (x >= 0 && mark_[x] != s) mark_[x] = s, ring.push_back(x);
    std::size_t begin = 0;
    for (int depth = 0; depth < (two_flips_ ? 2 : 1); ++depth) {
      std::size_t end = ring.size();
      for (std::size_t i = begin; i < end; ++i)
        for_each_neighbour(ring[i], [&](std::int32_t w) {
          if (mark_[w] != s) mark_[w] = s, ring.push_back(w);
        });
      begin = end;
    }
    for (std::int32_t x : ring) push(x);
  }

  const Point* p_;
  const std::int32_t* rank_;
  int k_;
  bool two_flips_;
  Progress& progress_;
  std::vector<std::int32_t> tri_, half_;           // the current mesh
  std::vector<std::int32_t> out_;                  // one outgoing half-edge per vertex
  std::vector<std::int32_t> lower_;                // number of lower neighbours per vertex
  std::vector<std::uint8_t> counted_;              // may count as a minimum (hull rule)
  std::vector<std::uint32_t> mark_;                // visit stamps (rings)
  std::uint32_t stamp_ = 0;
  std::vector<std::int32_t> stack_;
  std::vector<std::uint8_t> queued_;
  std::deque<std::int32_t> queue_;
  OrderWalk walk_;                                 // order counts over dt
  double fraction_ = 0.0;
};

}  // namespace

Triangulation flip_minima_heuristic(const Point* points, const std::int32_t* rank, std::size_t n,
                                    const Triangulation& dt, int k, bool hull_minima,
                                    Progress& progress, bool two_flips,
                                    const std::vector<std::int32_t>* seeds, bool check_dt) {
  validate(points, rank, n, dt, k, check_dt);
  if (seeds)
    for (std::int32_t v : *seeds)
      require(v >= 0 && static_cast<std::size_t>(v) < n, "seed out of range");
  return FlipHeuristic(points, rank, n, dt, k, hull_minima, two_flips, progress).run(seeds);
}

}  // namespace optimaltin
