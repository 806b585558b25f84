#include "optimaltin/mwt_halfedges.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace optimaltin {

std::int32_t MwtGraph::source(std::uint32_t h) const {
  auto it = std::upper_bound(first.begin(), first.end(), h);
  return static_cast<std::int32_t>(it - first.begin()) - 1;
}

namespace {

// 0 for directions in [0, pi), 1 for [pi, 2 pi). The sign of a difference of doubles is exact.
int half(const Point& o, const Point& p) {
  double dy = p.y - o.y;
  return (dy < 0 || (dy == 0 && p.x < o.x)) ? 1 : 0;
}

}  // namespace

bool angle_less(const Point& o, const Point& b, const Point& c) {
  int hb = half(o, b), hc = half(o, c);
  if (hb != hc) return hb < hc;
  return orient(o, b, c) > 0;
}

std::vector<std::int32_t> hull_boundary(const Point* points, std::size_t n) {
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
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

MwtGraph build_halfedges(const Point* points, std::size_t n, const std::vector<MwtEdge>& edges,
                         Progress* progress) {
  MwtGraph g;
  g.num_points = n;
  std::size_t m = 2 * edges.size();
  g.first.assign(n + 1, 0);
  for (const MwtEdge& e : edges) ++g.first[e.s + 1], ++g.first[e.t + 1];
  std::partial_sum(g.first.begin(), g.first.end(), g.first.begin());
  g.target.resize(m);
  std::vector<std::uint32_t> fill(g.first.begin(), g.first.end() - 1);
  for (const MwtEdge& e : edges) g.target[fill[e.s]++] = e.t, g.target[fill[e.t]++] = e.s;
  if (progress) progress->report(0.2);
  for (std::size_t v = 0; v < n; ++v) {
    const Point& o = points[v];
    std::sort(g.target.begin() + g.first[v], g.target.begin() + g.first[v + 1],
              [&](std::int32_t a, std::int32_t b) { return angle_less(o, points[a], points[b]); });
    if (progress) progress->tick(0.2 + 0.5 * v / n);
  }
  // Twins: within each source, the half-edges ordered by target, searched by binary search.
  std::vector<std::uint32_t> by_target(m);
  std::iota(by_target.begin(), by_target.end(), 0u);
  for (std::size_t v = 0; v < n; ++v)
    std::sort(by_target.begin() + g.first[v], by_target.begin() + g.first[v + 1],
              [&](std::uint32_t a, std::uint32_t b) { return g.target[a] < g.target[b]; });
  auto find = [&](std::int32_t s, std::int32_t t) -> std::uint32_t {
    auto lo = by_target.begin() + g.first[s], hi = by_target.begin() + g.first[s + 1];
    auto it = std::lower_bound(lo, hi, t,
                               [&](std::uint32_t h, std::int32_t x) { return g.target[h] < x; });
    return (it != hi && g.target[*it] == t) ? *it : UINT32_MAX;
  };
  g.twin.resize(m);
  for (std::size_t v = 0; v < n; ++v)
    for (std::uint32_t h = g.first[v]; h < g.first[v + 1]; ++h)
      g.twin[h] = find(g.target[h], static_cast<std::int32_t>(v));
  if (progress) progress->report(0.9);
  g.status.assign(m, EdgeStatus::Possible);
  g.hull.assign(m, 0);
  std::vector<std::int32_t> hull = hull_boundary(points, n);
  for (std::size_t i = 0; i < hull.size(); ++i) {
    std::int32_t a = hull[i], b = hull[(i + 1) % hull.size()];
    std::uint32_t h = find(a, b);
    if (h == UINT32_MAX)
      throw std::invalid_argument("candidate edges miss a convex hull edge");
    g.hull[h] = 1;
    g.status[h] = g.status[g.twin[h]] = EdgeStatus::Certain;
  }
  return g;
}

}  // namespace optimaltin
