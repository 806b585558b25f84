#include "optimaltin/delaunay.hpp"

#include <string>

#include "optimaltin/hilbert.hpp"

namespace optimaltin {
namespace {

constexpr std::int32_t kInfinite = -1;  // the vertex at infinity of ghost triangles

// Triangulation of the sphere under construction. Ghost triangles store the infinite vertex in
// position 2, so half-edge 3t is the hull edge u -> v with the outside of the hull on its left.
class Builder {
 public:
  // A triangulation of the sphere with n + 1 vertices has 2n - 2 triangles, and each insertion
  // frees its cavity before filling it, so 2n slots always suffice: allocate them once.
  Builder(const Point* points, std::size_t n)
      : p_(points), vertices_(6 * n), twins_(6 * n), fan_(n + 1, -1), mark_(2 * n, 0) {}

  void start(std::int32_t a, std::int32_t b, std::int32_t c) {  // a, b, c counter-clockwise
    std::int32_t t = make(a, b, c);
    std::int32_t g0 = make(b, a, kInfinite), g1 = make(c, b, kInfinite), g2 = make(a, c, kInfinite);
    link(3 * t, 3 * g0);
    link(3 * t + 1, 3 * g1);
    link(3 * t + 2, 3 * g2);
    // ghost (u, v, inf): half-edge v -> inf is followed by the ghost of the next hull edge.
    link(3 * g0 + 1, 3 * g2 + 2);
    link(3 * g1 + 1, 3 * g0 + 2);
    link(3 * g2 + 1, 3 * g1 + 2);
    last_ = t;
  }

  void insert(std::int32_t v) {
    std::int32_t t = locate(v);
    dig_cavity(t, v);
    fill_cavity(v);
  }

  Triangulation finish();

 private:
  const Point& pt(std::int32_t v) const { return p_[v]; }
  bool ghost(std::int32_t t) const { return vertices_[3 * t + 2] == kInfinite; }

  std::int32_t make(std::int32_t a, std::int32_t b, std::int32_t c) {
    std::int32_t t;
    if (!free_.empty()) {
      t = free_.back();
      free_.pop_back();
    } else {
      t = slots_++;
    }
    vertices_[3 * t] = a;
    vertices_[3 * t + 1] = b;
    vertices_[3 * t + 2] = c;
    return t;
  }

  void link(std::int32_t e, std::int32_t f) {
    twins_[e] = f;
    twins_[f] = e;
  }

  // Does the (generalised) circumcircle of t strictly contain v? For a ghost triangle
  // (u, w, inf) that is the open half-plane left of u -> w plus the open segment uw.
  bool conflict(std::int32_t t, std::int32_t v) const {
    const std::int32_t* tv = &vertices_[3 * t];
    if (tv[2] == kInfinite) {
      int o = orient(pt(tv[0]), pt(tv[1]), pt(v));
      return o > 0 || (o == 0 && strictly_between(pt(tv[0]), pt(tv[1]), pt(v)));
    }
    return incircle_perturbed(pt(tv[0]), pt(tv[1]), pt(tv[2]), pt(v)) > 0;
  }

  // Visibility walk from the last triangle made; returns a triangle in conflict with v.
  std::int32_t locate(std::int32_t v) {
    const Point& q = pt(v);
    std::int32_t t = last_;
    std::int32_t entered = -1;  // half-edge we came in through: q is known to be on its left
    for (;;) {
      // Start at a varying edge: a deterministic walk can cycle only in degenerate ways, but
      // rotating the start costs nothing.
      seed_ = seed_ * 1103515245u + 12345u;
      int first = static_cast<int>((seed_ >> 16) % 3);
      std::int32_t next = -1;
      for (int k = 0; k < 3; ++k) {
        std::int32_t e = 3 * t + (first + k) % 3;
        if (e != entered && orient(pt(vertices_[e]), pt(vertices_[next_halfedge(e)]), q) < 0) {
          next = twins_[e];
          break;
        }
      }
      if (next < 0) break;
      t = next / 3;
      entered = next;
      if (ghost(t)) return t;  // v is strictly outside the hull, beyond this ghost's edge
    }
    for (int k = 0; k < 3; ++k)
      if (pt(vertices_[3 * t + k]) == q)
        throw DuplicateError("two input points have the same coordinates (" +
                             std::to_string(q.x) + ", " + std::to_string(q.y) + ")");
    return t;  // v in the closed triangle, not a vertex: strictly inside its circumcircle
  }

  // Collect the triangles in conflict with v (a connected, star-shaped region) and its boundary.
  void dig_cavity(std::int32_t t0, std::int32_t v) {
    ++stamp_;
    cavity_.clear();
    boundary_.clear();
    mark_[t0] = stamp_;
    cavity_.push_back(t0);
    for (std::size_t i = 0; i < cavity_.size(); ++i) {
      std::int32_t t = cavity_[i];
      for (int k = 0; k < 3; ++k) {
        std::int32_t e = 3 * t + k;
        std::int32_t outer = twins_[e];
        std::int32_t u = outer / 3;
        if (mark_[u] == stamp_) continue;
        if (conflict(u, v)) {
          mark_[u] = stamp_;
          cavity_.push_back(u);
        } else {
          // Copied now: filling the cavity reuses the slots of its triangles.
          boundary_.push_back({vertices_[e], vertices_[next_halfedge(e)], outer});
        }
      }
    }
  }

  // Replace the cavity by the fan of triangles (boundary edge, v).
  void fill_cavity(std::int32_t v) {
    for (std::int32_t t : cavity_) free_.push_back(t);
    // A boundary edge e (a -> b) of a conflict triangle, with v strictly on its left, becomes
    // triangle (a, b, v), stored rotated so that an infinite vertex sits in position 2.
    std::size_t nb = boundary_.size();
    made_.resize(nb);
    for (std::size_t i = 0; i < nb; ++i) {
      auto [a, b, outer] = boundary_[i];
      std::int32_t t, ab;  // ab: the half-edge a -> b of the new triangle
      if (a == kInfinite) {
        t = make(b, v, kInfinite);
        ab = 3 * t + 2;
      } else if (b == kInfinite) {
        t = make(v, a, kInfinite);
        ab = 3 * t + 1;
      } else {
        t = make(a, b, v);
        ab = 3 * t;
      }
      link(ab, outer);
      made_[i] = ab;
      fan_[slot(a)] = ab;  // the fan triangle whose boundary edge starts at a
      if (a != kInfinite && b != kInfinite) last_ = t;
    }
    // Around v: the edge b -> v of triangle (a, b, v) is the twin of v -> b of the triangle
    // whose boundary edge starts at b.
    for (std::size_t i = 0; i < nb; ++i) {
      std::int32_t ab = made_[i];
      std::int32_t b = vertices_[next_halfedge(ab)];
      std::int32_t bv = next_halfedge(ab);
      std::int32_t vb = prev_halfedge(fan_[slot(b)]);
      twins_[bv] = vb;
      twins_[vb] = bv;
    }
  }

  std::size_t slot(std::int32_t v) const {
    return v == kInfinite ? fan_.size() - 1 : static_cast<std::size_t>(v);
  }

  const Point* p_;
  struct Edge {
    std::int32_t from, to, outer;  // a boundary edge of the cavity and its twin outside
  };
  std::vector<std::int32_t> vertices_, twins_, free_, cavity_, made_, fan_;
  std::vector<Edge> boundary_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t stamp_ = 0, seed_ = 12345u;
  std::int32_t last_ = 0, slots_ = 0;
};

// Compacts the finite triangles in place and hands the arrays over: no second allocation (fresh
// pages cost more than the copy at 1e7 points).
Triangulation Builder::finish() {
  constexpr std::uint32_t kNone = 0xffffffffu;
  // mark_ becomes the new index of each slot (kNone: freed or ghost).
  for (std::int32_t t : free_) mark_[t] = kNone;
  std::uint32_t m = 0;
  for (std::int32_t t = 0; t < slots_; ++t)
    mark_[t] = (mark_[t] == kNone || ghost(t)) ? kNone : m++;
  for (std::int32_t t = 0; t < slots_; ++t) {
    std::uint32_t to = mark_[t];
    if (to == kNone) continue;  // to <= t: writes only land on slots already read
    for (int k = 0; k < 3; ++k) {
      std::int32_t e = 3 * t + k, f = static_cast<std::int32_t>(3 * to) + k;
      std::int32_t twin = twins_[e];
      std::uint32_t u = mark_[twin / 3];
      vertices_[f] = vertices_[e];
      twins_[f] = u == kNone ? -1 : static_cast<std::int32_t>(3 * u) + twin % 3;
    }
  }
  vertices_.resize(3 * std::size_t(m));
  twins_.resize(3 * std::size_t(m));
  Triangulation out;
  out.triangles = std::move(vertices_);
  out.halfedges = std::move(twins_);
  return out;
}

}  // namespace

Triangulation delaunay(const Point* input, std::size_t n, Progress& progress) {
  if (n < 3) throw CollinearError("fewer than 3 points");
  // Work on a copy in insertion order: consecutive insertions then touch nearby memory, which
  // matters at 1e7 points. Vertex ids are mapped back at the end.
  std::vector<std::int32_t> order = brio_order(input, n, &progress);
  std::vector<Point> points(n);
  for (std::size_t i = 0; i < n; ++i) points[i] = input[order[i]];
  // First triangle: the first two points in order and the first point not collinear with them.
  if (points[0] == points[1]) throw DuplicateError("two input points have the same coordinates");
  std::size_t k = 2;
  int o = 0;
  for (; k < n; ++k)
    if ((o = orient(points[0], points[1], points[k])) != 0) break;
  if (k == n) throw CollinearError("all " + std::to_string(n) + " points lie on one line");
  Builder builder(points.data(), n);
  std::int32_t third = static_cast<std::int32_t>(k);
  if (o > 0)
    builder.start(0, 1, third);
  else
    builder.start(0, third, 1);
  for (std::size_t i = 2; i < n; ++i) {
    if (i == k) continue;
    builder.insert(static_cast<std::int32_t>(i));
    progress.tick(static_cast<double>(i) / n);
  }
  Triangulation out = builder.finish();
  for (auto& v : out.triangles) v = order[v];
  progress.report(1.0);
  return out;
}

}  // namespace optimaltin
