#include "optimaltin/empty_triangles.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "optimaltin/delaunay.hpp"

namespace optimaltin {

namespace {

constexpr std::size_t kMaxTriangles = std::numeric_limits<std::int32_t>::max() / 3;

bool yx_less(const Point& a, const Point& b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }

// The points after the apex in (y, x) order, sorted by angle around it, nearest first on each
// ray (points on a ray from the apex go outward in (y, x) order); ray_start marks the rays.
struct Fan {
  std::vector<std::int32_t> by_angle;
  std::vector<std::size_t> ray_start;  // one past the end: by_angle.size()
};

void build_fan(const Point* p, std::int32_t apex, const std::int32_t* later, std::size_t count,
               Fan& fan) {
  const Point& a = p[apex];
  fan.by_angle.assign(later, later + count);  // already in (y, x) order
  std::stable_sort(fan.by_angle.begin(), fan.by_angle.end(), [&](std::int32_t u, std::int32_t v) {
    return orient_filtered(a, p[u], p[v]) > 0;
  });
  fan.ray_start.clear();
  for (std::size_t k = 0; k < count; ++k)
    if (k == 0 || orient_filtered(a, p[fan.by_angle[k - 1]], p[fan.by_angle[k]]) != 0)
      fan.ray_start.push_back(k);
  fan.ray_start.push_back(count);
}

// Appends the empty triangles apex, b_i, b_j for the nearest point b_i of ray i.
void scan_from(const Point* p, std::int32_t apex, const Fan& fan, std::size_t i,
               std::vector<std::int32_t>& out) {
  std::int32_t b = fan.by_angle[fan.ray_start[i]];
  const Point& pb = p[b];
  std::int32_t q = -1;  // most counter-clockwise seen from b in the open wedge so far
  std::size_t rays = fan.ray_start.size() - 1;
  for (std::size_t j = i + 1; j < rays; ++j) {
    std::int32_t c = fan.by_angle[fan.ray_start[j]];
    if (q < 0 || orient_filtered(pb, p[c], p[q]) < 0) {
      if (out.size() / 3 >= kMaxTriangles)
        throw std::length_error("empty_triangles: more than 2^31 / 3 triangles");
      out.insert(out.end(), {apex, b, c});
    }
    // b lies right of ray j, so the ray's farther points are clockwise of c seen from b: its
    // nearest point c is the only one that can become q.
    if (q < 0 || orient_filtered(pb, p[q], p[c]) > 0) q = c;
  }
}

}  // namespace

std::vector<std::int32_t> empty_triangles(const Point* points, std::size_t n, Progress& progress) {
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("empty_triangles: too many points");
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::int32_t u, std::int32_t v) { return yx_less(points[u], points[v]); });
  for (std::size_t k = 1; k < n; ++k)
    if (points[order[k]] == points[order[k - 1]])
      throw DuplicateError("empty_triangles: two points are equal");
  std::vector<std::int32_t> out;
  Fan fan;
  for (std::size_t k = 0; k + 2 < n; ++k) {
    build_fan(points, order[k], order.data() + k + 1, n - k - 1, fan);
    // Work left after apex k is about ((n - k) / n)^3 of the total.
    double rest = double(n - k) / double(n), done = 1.0 - rest * rest * rest;
    for (std::size_t i = 0; i + 1 < fan.ray_start.size(); ++i) {
      progress.tick(done);
      scan_from(points, order[k], fan, i, out);
    }
  }
  progress.report(1.0);
  return out;
}

}  // namespace optimaltin
