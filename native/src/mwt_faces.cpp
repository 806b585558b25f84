#include "optimaltin/mwt_faces.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "optimaltin/parallel.hpp"
#include "optimaltin/radical_sum.hpp"
#include "optimaltin/union_find.hpp"

namespace optimaltin {

namespace {

constexpr std::uint32_t kNone = UINT32_MAX;
constexpr double kU = 0x1p-53;  // unit roundoff

// A corner of a face: vertex v and its wedge, the open angle from half-edge lo counter-clockwise
// to half-edge hi (both out of v). lo == hi: the whole turn but that direction (a dangling end);
// lo == kNone: the whole turn (a point without certain edges).
struct Corner {
  std::int32_t v;
  std::uint32_t lo, hi;
};

// A double with a rigorous absolute error bound on the exact value it stands for.
struct Value {
  double v, err;
};

// sqrt(dx^2 + dy^2) in doubles is within 4u (relative) of the length while nothing underflows;
// the absolute term covers underflow (sqrt of 2^-1070 is below 2^-530). Overflow gives inf, and
// every comparison involving it then goes to the exact test.
inline Value length(const Point& a, const Point& b) {
  double dx = b.x - a.x, dy = b.y - a.y;
  double len = std::sqrt(dx * dx + dy * dy);
  return {len, 5 * kU * len + 0x1p-530};
}

inline Value add(Value a, Value b) {
  double s = a.v + b.v;
  return {s, (a.err + b.err + 2 * kU * std::fabs(s)) * (1 + 0x1p-40)};
}

// -1 / +1 when a is certainly smaller / larger than b, 0 when the bounds do not separate them
// (also for inf or NaN). The margin covers the rounding of this test itself.
inline int separated(Value a, Value b) {
  double d = b.v - a.v, e = (a.err + b.err) * (1 + 0x1p-30);
  if (d > e) return -1;
  if (-d > e) return 1;
  return 0;
}

inline MwtEdge edge_of(std::int32_t a, std::int32_t b) {
  return a < b ? MwtEdge{a, b} : MwtEdge{b, a};
}

// Calls f(h) for every half-edge strictly inside the wedge of corner c, counter-clockwise.
template <class F>
inline void for_wedge(const MwtGraph& g, const Corner& c, F&& f) {
  std::uint32_t b = g.first[c.v], e = g.first[c.v + 1];
  if (c.lo == kNone) {
    for (std::uint32_t h = b; h < e; ++h) f(h);
    return;
  }
  for (std::uint32_t h = c.lo;;) {
    h = h + 1 == e ? b : h + 1;
    if (h == c.hi) break;
    f(h);
  }
}

// The Gilbert/Klincsek dynamic program over one weakly simple polygon; buffers are reused across
// faces. Edge (i, j), i < j, is a boundary side (j = i + 1, or the closing side (0, m - 1)) or a
// diagonal; W(i, j) is the least total length of the diagonals triangulating corners i..j.
class PolygonDp {
 public:
  // `progress` is polled inside the dynamic program (one face can take long: a circle of many
  // points is one face with nearly every chord possible); `fraction` is the stage's share done.
  PolygonDp(const MwtGraph& g, const Point* p, MwtFaceResult& r, Progress* progress,
            const double* fraction)
      : g_(g), p_(p), r_(r), progress_(progress), fraction_(fraction) {}

  // False when the possible edges admit no triangulation of the polygon c[0..m-1] (m >= 3).
  // `excluded` (sorted half-edge ids, both halves) are left out: possible edges that cross a cut.
  bool run(const Corner* c, std::size_t m, const std::vector<std::uint32_t>* excluded = nullptr) {
    c_ = c;
    m_ = static_cast<std::int32_t>(m);
    // Diagonals: the possible half-edges in the wedges, paired with their twins.
    poss_.clear();
    for (std::int32_t i = 0; i < m_; ++i)
      for_wedge(g_, c[i], [&](std::uint32_t h) {
        if (g_.status[h] == EdgeStatus::Possible &&
            !(excluded && std::binary_search(excluded->begin(), excluded->end(), h)))
          poss_.push_back({h, i});
      });
    std::sort(poss_.begin(), poss_.end());
    edges_.clear();
    for (std::int32_t i = 0; i + 1 < m_; ++i) edges_.push_back(boundary(i, i + 1));
    edges_.push_back(boundary(0, m_ - 1));  // the root, index m - 1
    std::size_t matched = 0;
    for (const auto& [h, i] : poss_) {
      std::uint32_t t = g_.twin[h];
      if (t < h) continue;
      auto it = std::lower_bound(poss_.begin(), poss_.end(), std::make_pair(t, INT32_MIN));
      if (it == poss_.end() || it->first != t) continue;
      ++matched;
      std::int32_t j = it->second, a = std::min(i, j), b = std::max(i, j);
      Edge e;
      e.i = a, e.j = b, e.diag = true;
      e.cost = length(p_[c[a].v], p_[c[b].v]);
      edges_.push_back(e);
    }
    if (2 * matched != poss_.size())
      throw std::logic_error("mwt_faces: a possible edge leaves its face (crosses a certain edge)");
    // Sorted adjacency lists of the corners.
    auto ne = static_cast<std::int32_t>(edges_.size());
    adj_first_.assign(m_ + 1, 0);
    for (const Edge& e : edges_) ++adj_first_[e.i + 1], ++adj_first_[e.j + 1];
    for (std::int32_t i = 0; i < m_; ++i) adj_first_[i + 1] += adj_first_[i];
    adj_.resize(2 * ne);
    fill_.assign(adj_first_.begin(), adj_first_.end() - 1);
    for (std::int32_t x = 0; x < ne; ++x) {
      adj_[fill_[edges_[x].i]++] = {edges_[x].j, x};
      adj_[fill_[edges_[x].j]++] = {edges_[x].i, x};
    }
    for (std::int32_t i = 0; i < m_; ++i)
      std::sort(adj_.begin() + adj_first_[i], adj_.begin() + adj_first_[i + 1]);
    // Edges by span (counting sort): sub-polygons before the polygons containing them.
    span_first_.assign(m_ + 1, 0);
    for (const Edge& e : edges_) ++span_first_[e.j - e.i];
    for (std::int32_t s = 0, sum = 0; s <= m_; ++s) {
      std::int32_t c0 = span_first_[s];
      span_first_[s] = sum;
      sum += c0;
    }
    order_.resize(ne);
    for (std::int32_t x = 0; x < ne; ++x) order_[span_first_[edges_[x].j - edges_[x].i]++] = x;
    for (std::int32_t x : order_) {
      solve_edge(edges_[x]);
      if (progress_) progress_->tick(*fraction_);
    }
    return edges_[m_ - 1].feasible;
  }

  // After a successful run: the total length of the chosen diagonals, the diagonals, and the
  // triangles (counter-clockwise point triples).
  Value value() const { return edges_[m_ - 1].w; }
  void diagonals(std::vector<MwtEdge>& out) { collect(m_ - 1, out); }
  void triangles(std::vector<std::int32_t>& out) {
    stack_.assign(1, m_ - 1);
    while (!stack_.empty()) {
      const Edge& e = edges_[stack_.back()];
      stack_.pop_back();
      if (e.left < 0) continue;
      std::int32_t k = edges_[e.left].j;
      out.insert(out.end(), {c_[e.i].v, c_[k].v, c_[e.j].v});
      stack_.push_back(e.left);
      stack_.push_back(e.right);
    }
  }

 private:
  struct Edge {
    std::int32_t i = 0, j = 0;
    bool diag = false, feasible = false;
    Value cost{0, 0};  // its length if a diagonal
    Value w{0, 0};     // W(i, j)
    Value f{0, 0};     // W(i, j) + cost
    std::int32_t left = -1, right = -1;  // chosen edges (i, k), (k, j)
  };

  static Edge boundary(std::int32_t i, std::int32_t j) {
    Edge e;
    e.i = i, e.j = j;
    return e;
  }

  void solve_edge(Edge& e) {
    if (e.j - e.i == 1) {
      e.feasible = true;
      e.f = e.cost;
      return;
    }
    // k over the common neighbours of i and j strictly between them.
    auto less_nbr = [](const std::pair<std::int32_t, std::int32_t>& x, std::int32_t v) {
      return x.first < v;
    };
    auto a = std::lower_bound(adj_.begin() + adj_first_[e.i], adj_.begin() + adj_first_[e.i + 1],
                              e.i + 1, less_nbr);
    auto ae = adj_.begin() + adj_first_[e.i + 1];
    auto b = std::lower_bound(adj_.begin() + adj_first_[e.j], adj_.begin() + adj_first_[e.j + 1],
                              e.i + 1, less_nbr);
    auto be = adj_.begin() + adj_first_[e.j + 1];
    bool have = false;
    Value best{0, 0};
    std::int32_t bl = -1, br = -1;
    while (a != ae && b != be && a->first < e.j && b->first < e.j) {
      if (a->first < b->first) {
        ++a;
      } else if (b->first < a->first) {
        ++b;
      } else {
        std::int32_t l = a->second, r = b->second;
        ++a, ++b;
        if (!edges_[l].feasible || !edges_[r].feasible) continue;
        Value cand = add(edges_[l].f, edges_[r].f);
        int s = have ? separated(cand, best) : -1;
        if (s == 0) s = exact_compare(l, r, bl, br);
        if (s < 0) best = cand, bl = l, br = r, have = true;
      }
    }
    e.feasible = have;
    e.w = best;
    e.left = bl, e.right = br;
    e.f = e.diag ? add(best, e.cost) : best;
  }

  // Exact sign of (candidate l + r) - (candidate bl + br).
  int exact_compare(std::int32_t l, std::int32_t r, std::int32_t bl, std::int32_t br) {
    ea_.clear(), eb_.clear();
    collect(l, ea_), collect(r, ea_);
    collect(bl, eb_), collect(br, eb_);
    ++r_.exact_decisions;
    return compare_total_length(p_, ea_, eb_);
  }

  // Appends the diagonals of the sub-solution of edge x, x itself included.
  void collect(std::int32_t x, std::vector<MwtEdge>& out) {
    stack_.assign(1, x);
    while (!stack_.empty()) {
      const Edge& e = edges_[stack_.back()];
      stack_.pop_back();
      if (e.diag) out.push_back(edge_of(c_[e.i].v, c_[e.j].v));
      if (e.left >= 0) stack_.push_back(e.left), stack_.push_back(e.right);
    }
  }

  const MwtGraph& g_;
  const Point* p_;
  MwtFaceResult& r_;
  Progress* progress_;
  const double* fraction_;
  const Corner* c_ = nullptr;
  std::int32_t m_ = 0;
  std::vector<std::pair<std::uint32_t, std::int32_t>> poss_;  // (half-edge, corner)
  std::vector<Edge> edges_;
  std::vector<std::int32_t> adj_first_, fill_, span_first_, order_, stack_;
  std::vector<std::pair<std::int32_t, std::int32_t>> adj_;  // (neighbour corner, edge)
  std::vector<MwtEdge> ea_, eb_;
};

using Cycle = std::vector<Corner>;

// A face with inner components: branch on the possible edge that joins one inner component to
// the rest of the boundary, cut the face along it, recurse until the face is simple.
class Branching {
 public:
  Branching(const MwtGraph& g, const Point* p, MwtFaceResult& r, PolygonDp& dp, std::size_t cap)
      : g_(g), p_(p), r_(r), dp_(dp), cap_(cap) {}

  // True when solved (triangles appended to `out`); false when over the cap.
  bool solve(const Cycle& outer, const std::vector<Cycle>& holes, std::vector<std::int32_t>& out) {
    have_best_ = aborted_ = false;
    runs_ = 0;
    cuts_.clear();
    recurse(outer, holes, Value{0, 0}, {});
    if (aborted_) return false;
    if (!have_best_)
      throw std::logic_error("mwt_faces: the possible edges admit no triangulation of a face");
    out.insert(out.end(), best_tris_.begin(), best_tris_.end());
    return true;
  }

 private:
  struct Entry {
    std::uint32_t h;
    std::int32_t boundary, corner;
    bool operator<(const Entry& o) const { return h < o.h; }
  };
  struct Cut {
    std::uint32_t h;  // out of the inner component, corner x
    std::int32_t x, other, y;
    double len;
  };

  // `excluded` (sorted): possible half-edges crossing a cut so far, and earlier siblings' cuts.
  void recurse(const Cycle& outer, const std::vector<Cycle>& holes, Value cut,
               const std::vector<std::uint32_t>& excluded) {
    if (aborted_) return;
    if (have_best_ && separated(cut, best_) > 0) return;  // diagonals only add length
    if (holes.empty()) {
      if (++runs_ > cap_) {
        aborted_ = true;
        return;
      }
      ++r_.dp_runs;
      if (!dp_.run(outer.data(), outer.size(), &excluded)) return;
      Value total = add(dp_.value(), cut);
      int s = have_best_ ? separated(total, best_) : -1;
      if (s == 0) {
        cur_edges_ = cuts_;
        dp_.diagonals(cur_edges_);
        ++r_.exact_decisions;
        s = compare_total_length(p_, cur_edges_, best_edges_);
      }
      if (s < 0) {
        have_best_ = true;
        best_ = total;
        best_edges_ = cuts_;
        dp_.diagonals(best_edges_);
        best_tris_.clear();
        dp_.triangles(best_tris_);
      }
      return;
    }
    // Possible half-edges in all wedges, paired with their twins.
    std::vector<Entry> ent;
    auto scan = [&](const Cycle& cyc, std::int32_t id) {
      for (std::size_t i = 0; i < cyc.size(); ++i)
        for_wedge(g_, cyc[i], [&](std::uint32_t h) {
          if (g_.status[h] == EdgeStatus::Possible &&
              !std::binary_search(excluded.begin(), excluded.end(), h))
            ent.push_back({h, id, static_cast<std::int32_t>(i)});
        });
    };
    scan(outer, 0);
    for (std::size_t k = 0; k < holes.size(); ++k) scan(holes[k], static_cast<std::int32_t>(k + 1));
    std::sort(ent.begin(), ent.end());
    std::vector<std::vector<Cut>> cand(holes.size());
    for (const Entry& e : ent) {
      if (e.boundary == 0) continue;
      auto it = std::lower_bound(ent.begin(), ent.end(), Entry{g_.twin[e.h], 0, 0});
      if (it == ent.end() || it->h != g_.twin[e.h])
        throw std::logic_error("mwt_faces: a possible edge leaves its face");
      if (it->boundary == e.boundary) continue;
      const Point& a = p_[holes[e.boundary - 1][e.corner].v];
      const Point& b = p_[g_.target[e.h]];
      cand[e.boundary - 1].push_back(
          {e.h, e.corner, it->boundary, it->corner, std::hypot(b.x - a.x, b.y - a.y)});
    }
    // Branch on the inner component with the fewest joining edges, shortest first.
    std::size_t pick = 0;
    for (std::size_t k = 1; k < holes.size(); ++k)
      if (cand[k].size() < cand[pick].size()) pick = k;
    std::vector<Cut>& cuts = cand[pick];
    std::sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.len < y.len; });
    // Branch i takes cut i and none of cuts 0..i-1: the branches are disjoint.
    std::vector<std::uint32_t> siblings;
    for (const Cut& c : cuts) {
      const Cycle& hole = holes[pick];
      const Cycle& into = c.other == 0 ? outer : holes[c.other - 1];
      Cycle joined = splice(into, c.y, hole, c.x, c.h);
      std::vector<Cycle> rest;
      for (std::size_t k = 0; k < holes.size(); ++k) {
        if (k == pick) continue;
        rest.push_back(static_cast<std::int32_t>(k + 1) == c.other ? joined : holes[k]);
      }
      std::int32_t p = hole[c.x].v, q = g_.target[c.h];
      // The cut becomes boundary: the possible edges crossing it are out.
      std::vector<std::uint32_t> ex = excluded;
      ex.insert(ex.end(), siblings.begin(), siblings.end());
      for (const Entry& e : ent) {
        std::uint32_t t = g_.twin[e.h];
        std::int32_t a = g_.target[t], b = g_.target[e.h];
        if (t < e.h || a == p || a == q || b == p || b == q) continue;
        if (orient(p_[p], p_[q], p_[a]) * orient(p_[p], p_[q], p_[b]) < 0 &&
            orient(p_[a], p_[b], p_[p]) * orient(p_[a], p_[b], p_[q]) < 0)
          ex.push_back(e.h), ex.push_back(t);
      }
      std::sort(ex.begin(), ex.end());
      cuts_.push_back(edge_of(p, q));
      recurse(c.other == 0 ? joined : outer, rest, add(cut, length(p_[p], p_[q])), ex);
      cuts_.pop_back();
      if (aborted_) return;
      siblings.push_back(c.h), siblings.push_back(g_.twin[c.h]);
    }
  }

  // The boundary walk of `into` with `hole` joined to it by half-edge h (hole corner x ->
  // into corner y), going along both sides of h: corner y splits at h's twin, corner x at h.
  Cycle splice(const Cycle& into, std::int32_t y, const Cycle& hole, std::int32_t x,
               std::uint32_t h) const {
    std::uint32_t t = g_.twin[h];
    const Corner cy = into[y], cx = hole[x];
    Cycle out;
    out.reserve(into.size() + hole.size() + 2);
    out.push_back({cy.v, t, cy.lo == kNone ? t : cy.hi});
    if (cx.lo == kNone) {
      out.push_back({cx.v, h, h});
    } else {
      out.push_back({cx.v, cx.lo, h});
      for (std::size_t k = 1; k < hole.size(); ++k) out.push_back(hole[(x + k) % hole.size()]);
      out.push_back({cx.v, h, cx.hi});
    }
    if (cy.lo != kNone) {
      out.push_back({cy.v, cy.lo, t});
      for (std::size_t k = 1; k < into.size(); ++k) out.push_back(into[(y + k) % into.size()]);
    }
    return out;
  }

  const MwtGraph& g_;
  const Point* p_;
  MwtFaceResult& r_;
  PolygonDp& dp_;
  std::size_t cap_, runs_ = 0;
  bool have_best_ = false, aborted_ = false;
  Value best_{0, 0};
  std::vector<MwtEdge> cuts_, cur_edges_, best_edges_;
  std::vector<std::int32_t> best_tris_;
};

bool has_edge(const MwtGraph& g, std::int32_t a, std::int32_t b) {
  for (std::uint32_t h = g.first[a]; h < g.first[a + 1]; ++h)
    if (g.target[h] == b) return g.status[h] != EdgeStatus::Impossible;
  return false;
}

// What an integer program needs for a face: its boundary and its candidate triangles.
MwtUnsolvedFace describe_face(const MwtGraph& g, const Point* p, const Cycle& outer,
                              const std::vector<Cycle>& holes) {
  MwtUnsolvedFace u;
  std::vector<std::int32_t> verts;
  std::vector<const Cycle*> all{&outer};
  for (const Cycle& h : holes) all.push_back(&h);
  for (const Cycle* cyc : all) {
    if ((*cyc)[0].lo == kNone) {
      u.inner_vertices.push_back((*cyc)[0].v);
    } else {
      u.cycle_begin.push_back(static_cast<std::uint32_t>(u.boundary.size()));
      for (const Corner& c : *cyc) u.boundary.push_back(c.lo);
    }
    for (const Corner& c : *cyc) verts.push_back(c.v);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::vector<std::int32_t> seq;
  for (const Cycle* cyc : all)
    for (const Corner& c : *cyc) {
      // Targets of the non-impossible half-edges of the closed wedge, counter-clockwise.
      seq.clear();
      if (c.lo != kNone) seq.push_back(g.target[c.lo]);
      for_wedge(g, c, [&](std::uint32_t h) {
        if (g.status[h] != EdgeStatus::Impossible) seq.push_back(g.target[h]);
      });
      if (c.lo != kNone) seq.push_back(g.target[c.hi]);
      bool whole = c.lo == kNone;
      const Point& o = p[c.v];
      for (std::size_t i = 0; i < seq.size(); ++i)
        for (std::size_t j = whole ? 0 : i + 1; j < seq.size(); ++j) {
          std::int32_t a = seq[i], b = seq[j];
          if (a <= c.v || b <= c.v || a == b) continue;  // reported from its smallest vertex
          if (orient(o, p[a], p[b]) <= 0 || !has_edge(g, a, b)) continue;
          bool empty = true;
          for (std::int32_t w : verts)
            if (w != c.v && w != a && w != b && orient(o, p[a], p[w]) > 0 &&
                orient(p[a], p[b], p[w]) > 0 && orient(p[b], o, p[w]) > 0) {
              empty = false;
              break;
            }
          if (empty) u.triangles.insert(u.triangles.end(), {c.v, a, b});
        }
    }
  return u;
}

// The classes of points joined by certain edges.
UnionFind certain_components(const MwtGraph& g) {
  UnionFind uf(g.num_points);
  for (std::uint32_t h = 0; h < g.num_halfedges(); ++h)
    if (g.status[h] == EdgeStatus::Certain && h < g.twin[h])
      uf.unite(g.target[g.twin[h]], g.target[h]);
  return uf;
}

// every_face_simple, with the certain components already found: one class (a point without
// certain edges is a class of its own).
bool every_face_simple(const MwtGraph& g, UnionFind& components) {
  for (std::size_t v = 0; v < g.num_points; ++v)
    if (components.find(static_cast<std::int32_t>(v)) != 0) return false;
  return true;
}

}  // namespace

bool every_face_simple(const MwtGraph& graph) {
  UnionFind components = certain_components(graph);
  return every_face_simple(graph, components);
}

MwtFaceResult triangulate_faces(const MwtGraph& g, const Point* points, Progress* progress,
                                std::size_t max_dp_runs, unsigned threads) {
  MwtFaceResult r;
  const std::size_t n = g.num_points, nh = g.num_halfedges();
  if (n < 3) return r;
  for (std::size_t h = 0; h < nh; ++h)
    if (g.hull[h] && g.hull[g.twin[h]]) return r;  // all points collinear: no triangle
  // The certain half-edges of each vertex, counter-clockwise (their ids increase).
  std::vector<std::uint32_t> cfirst(n + 1, 0), cert;
  for (std::size_t v = 0; v < n; ++v) {
    for (std::uint32_t h = g.first[v]; h < g.first[v + 1]; ++h)
      if (g.status[h] == EdgeStatus::Certain) cert.push_back(h);
    cfirst[v + 1] = static_cast<std::uint32_t>(cert.size());
  }
  const std::size_t nc = cert.size();
  // Successor in the face walk of certain half-edge cert[c] (u -> v): the certain half-edge out
  // of v just clockwise of v -> u (vertex ranges on the threads).
  std::vector<std::uint32_t> succ(nc);
  const unsigned parts =
      std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(n / 1024 + 1)));
  run_on_threads(parts, [&](unsigned w, const std::atomic<bool>&) {
    for (std::size_t v = n * w / parts; v < n * (w + 1) / parts; ++v)
      for (std::uint32_t c = cfirst[v]; c < cfirst[v + 1]; ++c) {
        std::uint32_t h = cert[c];
        std::int32_t t = g.target[h];
        auto lo = cert.begin() + cfirst[t], hi = cert.begin() + cfirst[t + 1];
        auto it = std::lower_bound(lo, hi, g.twin[h]);
        if (it == hi || *it != g.twin[h]) throw std::logic_error("mwt_faces: twin not certain");
        succ[c] = static_cast<std::uint32_t>((it == lo ? hi : it) - cert.begin()) - 1;
      }
  });
  UnionFind uf = certain_components(g);
  bool connected = every_face_simple(g, uf);

  double done = 0.0;  // the stage's share done, for the ticks inside the dynamic program
  PolygonDp dp(g, points, r, progress, &done);
  Branching branching(g, points, r, dp, max_dp_runs);
  std::vector<std::uint8_t> seen(nc, 0);
  Cycle cyc;
  // Walks the cycle of cert[c] (out of v) into `out`, corners with their wedges; with `mark`,
  // marks its half-edges seen and checks that none was.
  auto walk_into = [&](std::uint32_t c, std::int32_t v, Cycle& out, bool mark) {
    out.clear();
    std::uint32_t x = c;
    do {
      if (mark && (seen[x] || out.size() >= nc))
        throw std::logic_error("mwt_faces: broken face walk");
      if (mark) seen[x] = 1;
      out.push_back({v, cert[x], kNone});
      v = g.target[cert[x]];
      x = succ[x];
    } while (x != c);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i].hi = g.twin[out[(i + out.size() - 1) % out.size()].lo];
  };
  auto walk = [&](std::uint32_t c, std::int32_t v) { walk_into(c, v, cyc, true); };
  // A face with nothing inside, its triangles appended to `out`, its counts to `counts`.
  auto simple_face_with = [&](const Cycle& f, PolygonDp& dp_, MwtFaceResult& counts,
                              std::vector<std::int32_t>& out) {
    ++counts.faces, ++counts.simple_faces;
    counts.largest_face = std::max(counts.largest_face, f.size());
    if (f.size() == 3) {
      out.insert(out.end(), {f[0].v, f[1].v, f[2].v});
      return;
    }
    ++counts.dp_runs, ++counts.simple_polygons;
    if (!dp_.run(f.data(), f.size()))
      throw std::logic_error("mwt_faces: the possible edges admit no triangulation of a face");
    dp_.triangles(out);
  };
  auto simple_face = [&](const Cycle& f) { simple_face_with(f, dp, r, r.triangles); };

  if (connected) {
    // Every cycle but the one outside the hull is a face with nothing inside. They are listed by
    // one walk each (in the order of their first half-edge), then solved on the threads in
    // blocks, each thread with its own dynamic program; the blocks' triangles are joined in
    // order, so the result does not depend on the thread count.
    std::vector<std::pair<std::uint32_t, std::int32_t>> starts;  // half-edge, its source
    for (std::size_t v = 0; v < n; ++v)
      for (std::uint32_t c = cfirst[v]; c < cfirst[v + 1]; ++c) {
        if (seen[c]) continue;
        std::size_t length = 0;
        std::uint32_t x = c;
        do {
          if (seen[x] || ++length > nc) throw std::logic_error("mwt_faces: broken face walk");
          seen[x] = 1;
          x = succ[x];
        } while (x != c);
        if (!g.hull[g.twin[cert[c]]]) starts.push_back({c, static_cast<std::int32_t>(v)});
      }
    constexpr std::size_t kBlock = 1024;
    const std::size_t blocks = (starts.size() + kBlock - 1) / kBlock;
    const auto nt =
        static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, blocks)));
    std::vector<std::vector<std::int32_t>> block_triangles(blocks);
    std::vector<MwtFaceResult> counts(nt);
    std::atomic<std::size_t> next_block{0};
    run_on_threads(nt, [&](unsigned w, const std::atomic<bool>& stop) {
      // Only the calling thread reports progress; the others poll `stop` the same way (a cancel
      // then also ends a long face on another thread).
      Progress stopper([&stop](double) { return !stop.load(std::memory_order_relaxed); });
      double unused = 0.0;
      PolygonDp own(g, points, counts[w], w == 0 ? progress : &stopper, w == 0 ? &done : &unused);
      Cycle face;
      for (std::size_t b; !stop.load(std::memory_order_relaxed) && (b = next_block++) < blocks;) {
        for (std::size_t i = b * kBlock; i < std::min(starts.size(), (b + 1) * kBlock); ++i) {
          walk_into(starts[i].first, starts[i].second, face, false);
          simple_face_with(face, own, counts[w], block_triangles[b]);
        }
        if (w == 0) {
          done = static_cast<double>(std::min(blocks, next_block.load())) / blocks;
          if (progress) progress->tick(done);
        }
      }
    });
    for (const MwtFaceResult& c : counts) {
      r.faces += c.faces, r.simple_faces += c.simple_faces, r.dp_runs += c.dp_runs;
      r.simple_polygons += c.simple_polygons, r.exact_decisions += c.exact_decisions;
      r.largest_face = std::max(r.largest_face, c.largest_face);
    }
    for (std::vector<std::int32_t>& t : block_triangles) {
      r.triangles.insert(r.triangles.end(), t.begin(), t.end());
      std::vector<std::int32_t>().swap(t);
    }
    return r;
  }

  // Disconnected: all cycles first.
  std::vector<std::uint32_t> cyc_first{0}, cycle_of(nc);
  std::vector<Corner> corners;
  for (std::size_t v = 0; v < n; ++v)
    for (std::uint32_t c = cfirst[v]; c < cfirst[v + 1]; ++c) {
      if (seen[c]) continue;
      walk(c, static_cast<std::int32_t>(v));
      for (const Corner& k : cyc) {
        auto lo = cert.begin() + cfirst[k.v], hi = cert.begin() + cfirst[k.v + 1];
        cycle_of[std::lower_bound(lo, hi, k.lo) - cert.begin()] =
            static_cast<std::uint32_t>(cyc_first.size() - 1);
      }
      corners.insert(corners.end(), cyc.begin(), cyc.end());
      cyc_first.push_back(static_cast<std::uint32_t>(corners.size()));
    }
  const std::size_t ncyc = cyc_first.size() - 1;
  enum Kind : std::uint8_t { kFace, kInner, kOutside };
  std::vector<std::uint8_t> kind(ncyc, kFace);
  for (std::size_t k = 0; k < ncyc; ++k)
    if (g.hull[g.twin[corners[cyc_first[k]].lo]]) kind[k] = kOutside;
  // The outer cycle of each component: at its lexicographically smallest vertex (all neighbours
  // at angles in [0, pi/2] or (3pi/2, 2pi)), the wedge that contains direction pi, i.e. the one
  // after the last certain half-edge with angle < pi.
  std::vector<std::int32_t> lexmin(n, -1);
  for (std::size_t v = 0; v < n; ++v) {
    if (cfirst[v] == cfirst[v + 1]) continue;
    std::int32_t root = uf.find(static_cast<std::int32_t>(v));
    if (lexmin[root] < 0 || lex_less(points[v], points[lexmin[root]]))
      lexmin[root] = static_cast<std::int32_t>(v);
  }
  for (std::size_t root = 0; root < n; ++root) {
    std::int32_t v = lexmin[root];
    if (v < 0) continue;
    const Point& o = points[v];
    std::uint32_t c = cfirst[v];
    while (c < cfirst[v + 1]) {
      const Point& q = points[g.target[cert[c]]];
      if (q.y < o.y || (q.y == o.y && q.x < o.x)) break;  // lower half: angle in [pi, 2pi)
      ++c;
    }
    c = (c == cfirst[v] ? cfirst[v + 1] : c) - 1;
    if (kind[cycle_of[c]] == kFace) kind[cycle_of[c]] = kInner;
  }
  // Points without certain edges, then faces: cycles and points joined by a possible edge lie
  // in the same face (possible edges cross no certain edge).
  std::vector<std::int32_t> lone;
  std::vector<std::uint32_t> lone_id(n, kNone);
  for (std::size_t v = 0; v < n; ++v)
    if (cfirst[v] == cfirst[v + 1]) {
      lone_id[v] = static_cast<std::uint32_t>(ncyc + lone.size());
      lone.push_back(static_cast<std::int32_t>(v));
    }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> owner;  // (possible half-edge, cycle/point)
  for (std::size_t v = 0; v < n; ++v) {
    std::uint32_t cur = cfirst[v + 1] - 1, nextc = cfirst[v];
    for (std::uint32_t h = g.first[v]; h < g.first[v + 1]; ++h) {
      if (nextc < cfirst[v + 1] && cert[nextc] == h) {
        cur = nextc++;
      } else if (g.status[h] == EdgeStatus::Possible) {
        owner.push_back({h, lone_id[v] != kNone ? lone_id[v] : cycle_of[cur]});
      }
    }
  }
  UnionFind faces(ncyc + lone.size());
  for (const auto& [h, id] : owner) {
    std::uint32_t t = g.twin[h];
    if (t < h) continue;
    auto it = std::lower_bound(owner.begin(), owner.end(), std::make_pair(t, 0u));
    if (it == owner.end() || it->first != t) throw std::logic_error("mwt_faces: bad twin");
    faces.unite(static_cast<std::int32_t>(id), static_cast<std::int32_t>(it->second));
  }
  std::vector<std::int32_t> face_of(ncyc + lone.size(), -1);
  std::vector<std::uint32_t> face_cycle;
  for (std::size_t k = 0; k < ncyc; ++k) {
    if (kind[k] != kFace) continue;
    std::int32_t root = faces.find(static_cast<std::int32_t>(k));
    if (face_of[root] >= 0)
      throw std::logic_error("mwt_faces: a possible edge joins two faces (crosses a certain edge)");
    face_of[root] = static_cast<std::int32_t>(face_cycle.size());
    face_cycle.push_back(static_cast<std::uint32_t>(k));
  }
  std::vector<std::uint32_t> inner_first(face_cycle.size() + 1, 0), inner;
  std::vector<std::int32_t> inner_face(ncyc + lone.size(), -1);
  for (std::size_t k = 0; k < ncyc + lone.size(); ++k) {
    if (k < ncyc && kind[k] != kInner) continue;
    std::int32_t f = face_of[faces.find(static_cast<std::int32_t>(k))];
    if (f < 0)
      throw std::logic_error("mwt_faces: an inner component has no possible edge to its face");
    inner_face[k] = f;
    ++inner_first[f + 1];
  }
  for (std::size_t f = 0; f < face_cycle.size(); ++f) inner_first[f + 1] += inner_first[f];
  inner.resize(inner_first.back());
  {
    std::vector<std::uint32_t> fill(inner_first.begin(), inner_first.end() - 1);
    for (std::size_t k = 0; k < inner_face.size(); ++k)
      if (inner_face[k] >= 0) inner[fill[inner_face[k]]++] = static_cast<std::uint32_t>(k);
  }
  auto cycle = [&](std::uint32_t k) {
    if (k >= ncyc) return Cycle{Corner{lone[k - ncyc], kNone, kNone}};
    return Cycle(corners.begin() + cyc_first[k], corners.begin() + cyc_first[k + 1]);
  };
  std::vector<Cycle> holes;
  for (std::size_t f = 0; f < face_cycle.size(); ++f) {
    Cycle outer = cycle(face_cycle[f]);
    if (inner_first[f] == inner_first[f + 1]) {
      simple_face(outer);
    } else {
      holes.clear();
      std::size_t size = outer.size();
      for (std::uint32_t i = inner_first[f]; i < inner_first[f + 1]; ++i) {
        holes.push_back(cycle(inner[i]));
        size += holes.back().size();
      }
      ++r.faces, ++r.nonsimple_faces;
      r.largest_face = std::max(r.largest_face, size);
      if (!branching.solve(outer, holes, r.triangles))
        r.unsolved.push_back(describe_face(g, points, outer, holes));
    }
    done = static_cast<double>(f + 1) / face_cycle.size();
    if (progress) progress->tick(done);
  }
  return r;
}

}  // namespace optimaltin
