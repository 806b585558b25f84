#include "optimaltin/mwt_halfedges.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "optimaltin/parallel.hpp"

namespace optimaltin {

std::int32_t MwtGraph::source(std::uint32_t h) const {
  auto it = std::upper_bound(first.begin(), first.end(), h);
  return static_cast<std::int32_t>(it - first.begin()) - 1;
}

namespace {

// Increasing with the counter-clockwise angle of (dx, dy) from the positive x axis, in [0, 4)
// (up to rounding: a pre-sort key, not a decision).
double angle_key(double dx, double dy) {
  const double pa = pseudo_angle(dx, dy);
  return pa < 0 ? pa + 4 : pa;
}

// 0 for directions in [0, pi), 1 for [pi, 2 pi). The sign of a difference of doubles is exact.
int half(const Point& o, const Point& p) {
  double dy = p.y - o.y;
  return (dy < 0 || (dy == 0 && p.x < o.x)) ? 1 : 0;
}

}  // namespace

bool angle_less(const Point& o, const Point& b, const Point& c) {
  int hb = half(o, b), hc = half(o, c);
  if (hb != hc) return hb < hc;
  return orient_filtered(o, b, c) > 0;
}

MwtGraph build_halfedges(const Point* points, std::size_t n, const std::vector<MwtEdge>& edges,
                         Progress* progress, unsigned threads) {
  MwtGraph g;
  g.num_points = n;
  const std::size_t m = 2 * edges.size();
  if (m > UINT32_MAX) throw std::length_error("build_halfedges: too many edges");
  const unsigned nt =
      std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(n / 1024 + 1)));
  // Each slot holds its edge's index (in twin, as scratch until the twins are set), the slots
  // of a vertex in edge order: a counting sort, each thread counting and then placing a
  // contiguous share of the edges, its slots after those of the shares before it.
  g.target.resize(m);
  g.twin.resize(m);
  {
    std::vector<std::vector<std::uint32_t>> at(nt, std::vector<std::uint32_t>(n, 0));
    const std::size_t ne = edges.size();
    run_on_threads(nt, [&](unsigned w, const std::atomic<bool>&) {
      for (std::size_t i = ne * w / nt; i < ne * (w + 1) / nt; ++i)
        ++at[w][edges[i].s], ++at[w][edges[i].t];
    });
    g.first.assign(n + 1, 0);
    for (std::size_t v = 0; v < n; ++v) {
      std::uint32_t slot = g.first[v];
      for (unsigned w = 0; w < nt; ++w) {
        const std::uint32_t count = at[w][v];
        at[w][v] = slot;
        slot += count;
      }
      g.first[v + 1] = slot;
    }
    run_on_threads(nt, [&](unsigned w, const std::atomic<bool>&) {
      std::vector<std::uint32_t>& next = at[w];
      for (std::size_t i = ne * w / nt; i < ne * (w + 1) / nt; ++i) {
        g.twin[next[edges[i].s]++] = static_cast<std::uint32_t>(i);
        g.twin[next[edges[i].t]++] = static_cast<std::uint32_t>(i);
      }
    });
  }
  if (progress) progress->report(0.2);
  // Each source's slots sorted counter-clockwise (vertex ranges on `threads` threads).
  run_on_threads(nt, [&](unsigned w, const std::atomic<bool>& stop) {
    struct Slot {
      double key;  // approximates the angle: only the pre-sort uses it
      std::int32_t target;
      std::uint32_t edge;
    };
    std::vector<Slot> buf;
    const std::size_t lo = n * w / nt, hi = n * (w + 1) / nt;
    for (std::size_t v = lo; v < hi; ++v) {
      if ((v & 1023) == 0 && stop.load(std::memory_order_relaxed)) return;
      const Point& o = points[v];
      buf.clear();
      for (std::uint32_t h = g.first[v]; h < g.first[v + 1]; ++h) {
        const MwtEdge& e = edges[g.twin[h]];
        const std::int32_t t = e.s == static_cast<std::int32_t>(v) ? e.t : e.s;
        buf.push_back({angle_key(points[t].x - o.x, points[t].y - o.y), t, g.twin[h]});
      }
      // Sorted by the rounded key, then put in the exact order by insertion (a total order: no
      // two candidate edges of a vertex share a ray, the nearer point would lie on the other).
      // The insertion does the exact comparisons, about one per slot when the keys were right.
      std::sort(buf.begin(), buf.end(), [](const Slot& a, const Slot& b) { return a.key < b.key; });
      for (std::size_t i = 1; i < buf.size(); ++i) {
        const Slot x = buf[i];
        std::size_t j = i;
        for (; j > 0 && angle_less(o, points[x.target], points[buf[j - 1].target]); --j)
          buf[j] = buf[j - 1];
        buf[j] = x;
      }
      std::uint32_t h = g.first[v];
      for (const Slot& x : buf) g.target[h] = x.target, g.twin[h++] = x.edge;
      if (w == 0 && progress) progress->tick(0.2 + 0.6 * (v - lo) / (hi - lo));
    }
  });
  // Twins: the two slots of each edge, met in slot order (the scratch index is read before the
  // slot is overwritten: a slot is overwritten only as the partner of a later one).
  {
    std::vector<std::uint32_t> seen(edges.size(), UINT32_MAX);
    for (std::uint32_t h = 0; h < m; ++h) {
      const std::uint32_t e = g.twin[h];
      if (seen[e] == UINT32_MAX) {
        seen[e] = h;
      } else {
        g.twin[h] = seen[e];
        g.twin[seen[e]] = h;
      }
    }
  }
  if (progress) progress->report(0.9);
  auto find = [&](std::int32_t s, std::int32_t t) -> std::uint32_t {
    for (std::uint32_t h = g.first[s]; h < g.first[s + 1]; ++h)
      if (g.target[h] == t) return h;
    return UINT32_MAX;
  };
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
