#include "optimaltin/measures.hpp"

#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace optimaltin {

std::vector<std::int32_t> hull_boundary(const Point* points, std::size_t n) {
  // Akl-Toussaint with eight extreme points (of x, y, x + y and x - y: a square's corners too),
  // in counter-clockwise order of their directions. A point strictly left of every side of
  // this closed sequence of input points is strictly inside the hull (seen from a point outside
  // or on the hull's boundary, the sides could not all turn counter-clockwise), so it is not on
  // the boundary. Exact tests; the extremes only need to be good, not exact.
  if (n == 0) return {};
  constexpr int kDirections = 8;
  const double dx[kDirections] = {-1, -1, 0, 1, 1, 1, 0, -1};
  const double dy[kDirections] = {0, -1, -1, -1, 0, 1, 1, 1};
  std::int32_t extreme[kDirections] = {0, 0, 0, 0, 0, 0, 0, 0};
  double best[kDirections];
  for (int d = 0; d < kDirections; ++d) best[d] = dx[d] * points[0].x + dy[d] * points[0].y;
  for (std::size_t i = 1; i < n; ++i)
    for (int d = 0; d < kDirections; ++d) {
      double v = dx[d] * points[i].x + dy[d] * points[i].y;
      if (v > best[d]) best[d] = v, extreme[d] = static_cast<std::int32_t>(i);
    }
  std::vector<std::int32_t> ring;
  for (std::int32_t v : extreme)
    if (ring.empty() || ring.back() != v) ring.push_back(v);
  while (ring.size() > 1 && ring.back() == ring.front()) ring.pop_back();
  std::vector<std::int32_t> order;
  for (std::size_t i = 0; i < n; ++i) {
    bool inside = ring.size() >= 3;
    for (std::size_t k = 0; k < ring.size() && inside; ++k)
      inside = orient_filtered(points[ring[k]], points[ring[(k + 1) % ring.size()]], points[i]) > 0;
    if (!inside) order.push_back(static_cast<std::int32_t>(i));
  }
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return lex_less(points[a], points[b]); });
  // Andrew's monotone chain keeping collinear boundary points (pop only on a right turn).
  std::vector<std::int32_t> hull;
  auto chain = [&](auto begin, auto end) {
    std::size_t base = hull.size();
    for (auto it = begin; it != end; ++it) {
      while (hull.size() >= base + 2 &&
             orient(points[hull[hull.size() - 2]], points[hull.back()], points[*it]) < 0)
        hull.pop_back();
      hull.push_back(*it);
    }
    hull.pop_back();  // the last point starts the other chain
  };
  chain(order.begin(), order.end());
  chain(order.rbegin(), order.rend());
  return hull;
}

std::vector<std::uint8_t> convex_hull_mask(const Point* points, std::size_t n) {
  std::vector<std::uint8_t> mask(n, n < 3 ? 1 : 0);  // one or two points: all on the hull
  if (n >= 3)
    for (std::int32_t v : hull_boundary(points, n)) mask[v] = 1;
  return mask;
}

bool locally_delaunay(const Point* points, const std::int32_t* triangles,
                      const std::int32_t* halfedges, std::size_t m) {
  for (std::size_t e = 0; e < 3 * m; ++e) {
    std::int32_t twin = halfedges[e];
    // One test per interior edge: the in-circle sign of the quadrilateral is the same from both
    // sides (the lifted determinant is invariant under the even permutation swapping the pairs).
    if (twin < static_cast<std::int32_t>(e)) continue;
    std::size_t t = e / 3;
    std::int32_t apex = triangles[3 * (twin / 3) + (twin % 3 + 2) % 3];  // start of prev(twin)
    const std::int32_t* v = triangles + 3 * t;
    if (incircle_filtered(points[v[0]], points[v[1]], points[v[2]], points[apex]) > 0) return false;
  }
  return true;
}

std::vector<std::int32_t> unique_edges(const std::int32_t* triangles, const std::int32_t* halfedges,
                                       std::size_t m) {
  std::vector<std::int32_t> edges;
  edges.reserve(3 * m + 6);  // E = (3m + hull edges) / 2 <= 3m / 2 + n
  for (std::size_t e = 0; e < 3 * m; ++e) {
    std::int32_t twin = halfedges[e];
    if (twin >= 0 && twin < static_cast<std::int32_t>(e)) continue;
    std::int32_t a = triangles[e], b = triangles[e % 3 == 2 ? e - 2 : e + 1];
    edges.push_back(std::min(a, b));
    edges.push_back(std::max(a, b));
  }
  return edges;
}

std::vector<std::int32_t> unique_edges_of_triangles(const std::int32_t* triangles, std::size_t m) {
  // One pass over the sides with an open-addressing set of (smaller, larger) keys: a side is
  // emitted when its key is new. Vertex ids are in no spatial order, so nearly every probe is a
  // cache miss; the slot of the side kAhead places on is prefetched to keep many in flight. A
  // triangulation has about half as many edges as sides: the table starts at twice that and
  // doubles whenever it gets half full.
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no key: ids are below 2^31
  const std::size_t sides = 3 * m;
  int bits = 4;
  while ((std::size_t{1} << bits) < sides) ++bits;
  std::vector<std::uint64_t> table(std::size_t{1} << bits, kEmpty);
  auto slot = [&bits](std::uint64_t k) {
    return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> (64 - bits));
  };
  auto insert = [&](std::uint64_t k) {  // false when k was there
    const std::size_t mask = table.size() - 1;
    std::size_t i = slot(k);
    while (table[i] != kEmpty && table[i] != k) i = (i + 1) & mask;
    if (table[i] == k) return false;
    table[i] = k;
    return true;
  };
  auto key = [triangles](std::size_t e) {
    const auto a = static_cast<std::uint32_t>(triangles[e]);
    const auto b = static_cast<std::uint32_t>(triangles[e % 3 == 2 ? e - 2 : e + 1]);
    return a < b ? (std::uint64_t{a} << 32) | b : (std::uint64_t{b} << 32) | a;
  };
  constexpr std::size_t kAhead = 16;
  std::vector<std::int32_t> edges;
  edges.reserve(sides + 6);
  for (std::size_t e = 0; e < sides; ++e) {
    if (e + kAhead < sides) __builtin_prefetch(&table[slot(key(e + kAhead))], 1);
    const std::uint64_t k = key(e);
    if (!insert(k)) continue;
    edges.push_back(static_cast<std::int32_t>(k >> 32));
    edges.push_back(static_cast<std::int32_t>(k & 0xffffffffu));
    if (edges.size() > table.size()) {  // half full (two ids per edge): twice the size
      std::vector<std::uint64_t> old(std::size_t{2} << bits, kEmpty);
      old.swap(table);
      ++bits;
      for (std::uint64_t x : old)
        if (x != kEmpty) insert(x);
    }
  }
  return edges;
}

std::vector<std::uint8_t> local_minima(const double* z, std::size_t n, const std::int32_t* edges,
                                       std::size_t count) {
  enum : std::uint8_t { kHasEdge = 1, kHasLower = 2 };
  std::vector<std::uint8_t> state(n, 0);
  for (std::size_t e = 0; e < count; ++e) {
    std::int32_t a = edges[2 * e], b = edges[2 * e + 1];
    bool a_lower = z[a] < z[b] || (z[a] == z[b] && a < b);
    state[a] |= a_lower ? kHasEdge : kHasEdge | kHasLower;
    state[b] |= a_lower ? kHasEdge | kHasLower : kHasEdge;
  }
  for (std::uint8_t& s : state) s = s == kHasEdge;
  return state;
}

std::vector<double> edge_lengths(const Point* points, const std::int32_t* edges, std::size_t count) {
  std::vector<double> out(count);
  for (std::size_t e = 0; e < count; ++e) {
    const Point &a = points[edges[2 * e]], &b = points[edges[2 * e + 1]];
    out[e] = std::hypot(b.x - a.x, b.y - a.y);
  }
  return out;
}

double exact_sum(const double* values, std::size_t count) {
  // partials: non-overlapping, increasing in magnitude, summing exactly to the values so far.
  std::vector<double> partials;
  for (std::size_t k = 0; k < count; ++k) {
    double x = values[k];
    if (!std::isfinite(x)) return x - x + x;  // NaN for an infinity or a NaN
    std::size_t kept = 0;
    for (double y : partials) {
      if (std::fabs(x) < std::fabs(y)) std::swap(x, y);
      const double hi = x + y, lo = y - (hi - x);  // hi + lo == x + y exactly (|x| >= |y|)
      if (lo != 0.0) partials[kept++] = lo;
      x = hi;
    }
    if (!std::isfinite(x)) return x;  // a partial sum overflowed
    partials.resize(kept);
    partials.push_back(x);
  }
  // Add from the largest down until the rest cannot change the rounding; then a tie (the rest
  // exactly half an ulp of the result) is broken by the sign of what lies below it.
  double hi = 0.0, lo = 0.0;
  std::size_t n = partials.size();
  if (n > 0) {
    hi = partials[--n];
    while (n > 0) {
      const double x = hi, y = partials[--n];
      hi = x + y;
      lo = y - (hi - x);
      if (lo != 0.0) break;
    }
    if (n > 0 && ((lo < 0.0 && partials[n - 1] < 0.0) || (lo > 0.0 && partials[n - 1] > 0.0))) {
      const double y = 2.0 * lo, x = hi + y;
      if (y == x - hi) hi = x;
    }
  }
  return hi;
}

namespace {

using Interval = CGAL::Interval_nt<false>;  // inside Protect_FPU_rounding (rounding upwards)

// Uniform grid of point buckets (about two points per cell) over the bounding box.
class BucketGrid {
 public:
  BucketGrid(const Point* points, std::size_t n) : points_(points) {
    xmin_ = xmax_ = points[0].x;
    ymin_ = ymax_ = points[0].y;
    for (std::size_t i = 1; i < n; ++i) {
      xmin_ = std::min(xmin_, points[i].x);
      xmax_ = std::max(xmax_, points[i].x);
      ymin_ = std::min(ymin_, points[i].y);
      ymax_ = std::max(ymax_, points[i].y);
    }
    // Shape the grid from the aspect ratio, never from w * h: that product underflows for
    // extents below ~1e-154 and overflows above ~1e154.
    double w = xmax_ - xmin_, h = ymax_ - ymin_;
    double cells = std::max(1.0, n / 2.0);
    double columns = w > 0 && h > 0 ? std::sqrt(cells) * std::sqrt(w) / std::sqrt(h)
                                    : (w > 0 ? cells : 1.0);
    nx_ = static_cast<int>(std::clamp(std::ceil(columns), 1.0, std::min(cells, 65536.0)));
    ny_ = h > 0 ? static_cast<int>(std::clamp(std::ceil(cells / nx_), 1.0, 65536.0)) : 1;
    cw_ = w / nx_;
    ch_ = h / ny_;
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    std::vector<std::size_t> cell(n);
    for (std::size_t i = 0; i < n; ++i) {
      cell[i] = cell_of(points[i].x, points[i].y);
      ++start_[cell[i] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(n);
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items_[fill[cell[i]]++] = static_cast<std::int32_t>(i);
  }

  // Call f(point index) for every point in cells meeting [x0, x1] x [y0, y1].
  template <class F>
  void for_each_in_box(double x0, double x1, double y0, double y1, F&& f) const {
    if (x1 < xmin_ || x0 > xmax_ || y1 < ymin_ || y0 > ymax_) return;
    int i0 = column(x0), i1 = column(x1), j0 = row(y0), j1 = row(y1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        std::size_t c = static_cast<std::size_t>(j) * nx_ + i;
        for (std::int32_t k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
      }
  }

 private:
  // Cell lookups only pick candidates. Floating-point rounding is monotone, so a point inside a
  // box always falls in a cell between the cells of the box corners.
  int column(double x) const {
    if (nx_ == 1) return 0;
    double c = std::floor((x - xmin_) / cw_);
    return static_cast<int>(std::clamp(c, 0.0, double(nx_ - 1)));
  }
  int row(double y) const {
    if (ny_ == 1) return 0;
    double c = std::floor((y - ymin_) / ch_);
    return static_cast<int>(std::clamp(c, 0.0, double(ny_ - 1)));
  }
  std::size_t cell_of(double x, double y) const {
    return static_cast<std::size_t>(row(y)) * nx_ + column(x);
  }

 public:
  double cell_width() const { return cw_; }
  double cell_height() const { return ch_; }

 private:
  const Point* points_;
  double xmin_, xmax_, ymin_, ymax_, cw_, ch_;
  int nx_, ny_;
  std::vector<std::int32_t> start_, items_;
};

}  // namespace

std::vector<std::int32_t> triangle_orders(const Point* points, std::size_t n,
                                          const std::int32_t* triangles, std::size_t m,
                                          Progress& progress) {
  std::vector<std::int32_t> order(m, 0);
  if (m == 0 || n == 0) return order;
  BucketGrid grid(points, n);
  // Pass 1, rounding upwards: a box that certainly encloses each circumcircle. The exact
  // predicates of pass 2 need round-to-nearest, hence two passes.
  std::vector<std::array<double, 4>> boxes(m);
  {
    CGAL::Protect_FPU_rounding<true> upward;
    for (std::size_t t = 0; t < m; ++t) {
      const Point& a = points[triangles[3 * t]];
      const Point& b = points[triangles[3 * t + 1]];
      const Point& c = points[triangles[3 * t + 2]];
      Interval ux = Interval(b.x) - a.x, uy = Interval(b.y) - a.y;
      Interval vx = Interval(c.x) - a.x, vy = Interval(c.y) - a.y;
      Interval d = 2 * (ux * vy - uy * vx);  // either orientation: the centre formula is the same
      if (d.inf() <= 0 && d.sup() >= 0) {  // cannot bound the circle: every point is a candidate
        boxes[t] = {-HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL};
        continue;
      }
      Interval uu = ux * ux + uy * uy, vv = vx * vx + vy * vy;
      Interval cx = (vy * uu - uy * vv) / d, cy = (ux * vv - vx * uu) / d;
      Interval r = CGAL::sqrt(cx * cx + cy * cy);
      boxes[t] = {(a.x + cx - r).inf(), (a.x + cx + r).sup(), (a.y + cy - r).inf(),
                  (a.y + cy + r).sup()};
    }
  }
  progress.report(0.2);
  for (std::size_t t = 0; t < m; ++t) {
    const Point* a = &points[triangles[3 * t]];
    const Point* b = &points[triangles[3 * t + 1]];
    const Point* c = &points[triangles[3 * t + 2]];
    int o = orient(*a, *b, *c);
    if (o == 0) {  // a degenerate triangle has no circumcircle
      order[t] = -1;
      continue;
    }
    if (o < 0) std::swap(b, c);
    const auto& box = boxes[t];
    std::int32_t count = 0;
    grid.for_each_in_box(box[0], box[1], box[2], box[3], [&](std::int32_t q) {
      const Point& p = points[q];
      if (p.x >= box[0] && p.x <= box[1] && p.y >= box[2] && p.y <= box[3])
        count += incircle(*a, *b, *c, p) > 0;
    });
    order[t] = count;
    progress.tick(0.2 + 0.8 * static_cast<double>(t) / m);
  }
  return order;
}

namespace {
// Binary exponent e with |x| in [2^(e-1), 2^e); 0 for x = 0.
int exponent_of(double x) {
  int e = 0;
  std::frexp(x, &e);
  return e;
}
}  // namespace

TriangleShapes triangle_shapes(const Point* points, const double* z,
                               const std::int32_t* triangles, std::size_t m) {
  constexpr double kDegrees = 180.0 / 3.14159265358979323846;
  TriangleShapes out;
  for (auto* v : {&out.area, &out.slope_deg, &out.aspect_deg, &out.min_angle_deg}) v->resize(m);
  for (std::size_t t = 0; t < m; ++t) {
    const std::int32_t* v = triangles + 3 * t;
    const Point &a = points[v[0]], &b = points[v[1]], &c = points[v[2]];
    // Edge vectors are scaled by a power of two (exact) so that products neither underflow nor
    // overflow at any magnitude; the scales come back in as ratios.
    double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - a.x, vy = c.y - a.y;
    double du = z[v[1]] - z[v[0]], dv = z[v[2]] - z[v[0]];
    int ex = exponent_of(std::max({std::abs(ux), std::abs(uy), std::abs(vx), std::abs(vy)}));
    int ez = exponent_of(std::max(std::abs(du), std::abs(dv)));
    ux = std::ldexp(ux, -ex), uy = std::ldexp(uy, -ex), vx = std::ldexp(vx, -ex), vy = std::ldexp(vy, -ex);
    du = std::ldexp(du, -ez), dv = std::ldexp(dv, -ez);
    double cross = ux * vy - uy * vx;
    out.area[t] = std::ldexp(0.5 * std::abs(cross), 2 * ex);
    // Plane z = z0 + gx * dx + gy * dy through the three vertices (gradient in scaled units).
    double gx = (du * vy - dv * uy) / cross, gy = (dv * ux - du * vx) / cross;
    double gradient = std::ldexp(std::sqrt(gx * gx + gy * gy), ez - ex);
    bool flat = du == 0 && dv == 0;
    out.slope_deg[t] = flat ? 0.0 : std::atan(gradient) * kDegrees;
    double aspect = std::atan2(-gx, -gy) * kDegrees;
    out.aspect_deg[t] = flat ? -1.0 : (aspect < 0 ? aspect + 360.0 : aspect);
    // The smallest angle (<= 60 degrees, where asin is well conditioned) lies between the two
    // longer sides: sin = |cross| / (their product).
    double wx = vx - ux, wy = vy - uy;  // sqrt, not hypot: hypot is slow; scaled, so no overflow
    double s[3] = {std::sqrt(ux * ux + uy * uy), std::sqrt(wx * wx + wy * wy),
                   std::sqrt(vx * vx + vy * vy)};
    std::sort(s, s + 3);
    double sine = s[1] * s[2] > 0 ? std::min(1.0, std::abs(cross) / (s[1] * s[2])) : 0.0;
    out.min_angle_deg[t] = std::asin(sine) * kDegrees;
  }
  return out;
}

}  // namespace optimaltin
