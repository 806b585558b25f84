// Theorem 4 of Silveira & van Kreveld over the order-k candidates of a polygon without points
// inside (pair_objectives.hpp).
#include "optimaltin/pair_objectives.hpp"

#include <gmpxx.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace optimaltin {
namespace {

constexpr std::int64_t kInfinite = std::numeric_limits<std::int64_t>::max() / 4;

// Twice the area of triangle t: a double with a rigorous error bound, and exactly on demand.
class Areas {
 public:
  Areas(const Point* p, const std::int32_t* triangles, std::size_t m) : p_(p), tri_(triangles),
        exact_(m), have_(m, 0), value_(m), error_(m) {
    constexpr double u = 1.1102230246251565e-16;
    for (std::size_t t = 0; t < m; ++t) {
      const Point &a = p[tri_[3 * t]], &b = p[tri_[3 * t + 1]], &d = p[tri_[3 * t + 2]];
      double l = (b.x - a.x) * (d.y - a.y), r = (b.y - a.y) * (d.x - a.x);
      value_[t] = std::fabs(l - r);
      // Differences and products each within u relative, the subtraction too: a safe bound.
      error_[t] = 8 * u * (std::fabs(l) + std::fabs(r));
    }
  }
  double value(std::size_t t) const { return value_[t]; }
  double error(std::size_t t) const { return error_[t]; }
  const mpq_class& exact(std::size_t t) {
    if (!have_[t]) {
      const Point &a = p_[tri_[3 * t]], &b = p_[tri_[3 * t + 1]], &d = p_[tri_[3 * t + 2]];
      mpq_class ax(a.x), ay(a.y);
      mpq_class det = mpq_class(mpq_class(b.x) - ax) * mpq_class(mpq_class(d.y) - ay) -
                      mpq_class(mpq_class(b.y) - ay) * mpq_class(mpq_class(d.x) - ax);
      exact_[t] = abs(det);
      have_[t] = 1;
    }
    return exact_[t];
  }

 private:
  const Point* p_;
  const std::int32_t* tri_;
  std::vector<mpq_class> exact_;
  std::vector<std::uint8_t> have_;
  std::vector<double> value_, error_;
};

int compare_exact(Areas& areas, std::int32_t a1, std::int32_t b1, std::int32_t a2, std::int32_t b2);

// Is r1 = max(A1, B1) / min(A1, B1) smaller than r2 (same for pair 2)? Exact.
int compare_ratio(Areas& areas, std::int32_t a1, std::int32_t b1, std::int32_t a2, std::int32_t b2) {
  auto hi_lo = [&](std::int32_t a, std::int32_t b) {
    return areas.value(a) >= areas.value(b) ? std::make_pair(a, b) : std::make_pair(b, a);
  };
  auto [h1, l1] = hi_lo(a1, b1);
  auto [h2, l2] = hi_lo(a2, b2);
  // The filter needs the larger area of each pair known for sure: a pair whose two areas are
  // within their error bounds of each other goes to the exact comparison.
  bool separated = areas.value(h1) - areas.value(l1) > areas.error(h1) + areas.error(l1) &&
                   areas.value(h2) - areas.value(l2) > areas.error(h2) + areas.error(l2);
  if (!separated) return compare_exact(areas, a1, b1, a2, b2);
  // Interval filter on h1 * l2 vs h2 * l1 (all positive).
  double x = areas.value(h1) * areas.value(l2), y = areas.value(h2) * areas.value(l1);
  double ex = areas.error(h1) * areas.value(l2) + areas.error(l2) * areas.value(h1) +
              areas.error(h1) * areas.error(l2) + 4e-16 * x;
  double ey = areas.error(h2) * areas.value(l1) + areas.error(l1) * areas.value(h2) +
              areas.error(h2) * areas.error(l1) + 4e-16 * y;
  if (x + ex < y - ey) return -1;
  if (y + ey < x - ex) return 1;
  return compare_exact(areas, a1, b1, a2, b2);
}

// The same comparison in exact rationals.
int compare_exact(Areas& areas, std::int32_t a1, std::int32_t b1, std::int32_t a2, std::int32_t b2) {
  const mpq_class &A1 = areas.exact(a1), &B1 = areas.exact(b1), &A2 = areas.exact(a2),
                  &B2 = areas.exact(b2);
  mpq_class H1 = A1 >= B1 ? A1 : B1, L1 = A1 >= B1 ? B1 : A1;
  mpq_class H2 = A2 >= B2 ? A2 : B2, L2 = A2 >= B2 ? B2 : A2;
  mpq_class left = H1 * L2, right = H2 * L1;
  return cmp(left, right) < 0 ? -1 : cmp(left, right) > 0 ? 1 : 0;
}

// Dense exact ranks of the pairs' area ratios (equal ratio, equal rank).
std::vector<std::int32_t> rank_pairs(Areas& areas,
                                     const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs) {
  std::vector<std::int32_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t u, std::int32_t v) {
    return compare_ratio(areas, pairs[u].first, pairs[u].second, pairs[v].first, pairs[v].second) < 0;
  });
  std::vector<std::int32_t> rank(pairs.size(), 0);
  for (std::size_t i = 1; i < order.size(); ++i) {
    const auto &u = pairs[order[i - 1]], &v = pairs[order[i]];
    rank[order[i]] = rank[order[i - 1]] + (compare_ratio(areas, u.first, u.second, v.first, v.second) != 0);
  }
  return rank;
}

}  // namespace

bool convex_edge(const Point* p, const double* z, std::int32_t x, std::int32_t y, std::int32_t w,
                 std::int32_t a) {
  using P3 = detail::Kernel::Point_3;
  // (x, y, w) is counter-clockwise in the plane, so its normal points up: POSITIVE = above.
  return CGAL::orientation(P3(p[x].x, p[x].y, z[x]), P3(p[y].x, p[y].y, z[y]),
                           P3(p[w].x, p[w].y, z[w]), P3(p[a].x, p[a].y, z[a])) == CGAL::POSITIVE;
}

std::vector<std::int32_t> area_ratio_ranks(
    const Point* p, const std::int32_t* triangles, std::size_t m,
    const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs, std::vector<double>* ratios) {
  Areas areas(p, triangles, m);
  if (ratios != nullptr) {
    ratios->resize(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      double a = areas.value(pairs[i].first), b = areas.value(pairs[i].second);
      (*ratios)[i] = std::max(a, b) / std::min(a, b);
    }
  }
  return rank_pairs(areas, pairs);
}

PairSolution optimize_pairs(const Point* p, const double* z, const OrderKCandidates& c,
                            const OrderKSubdivision& s, const std::vector<std::uint8_t>& outside,
                            std::int32_t root, PairObjective objective, Progress& progress) {
  std::size_t nd = 2 * c.num_edges();
  const auto& off = s.left_offsets;
  const auto& entries = s.left_entries;
  // Position of every entry 3t + i in the left lists (the outside triangle of a child).
  std::vector<std::int32_t> entry_pos(3 * c.num_triangles(), -1);
  for (std::size_t j = 0; j < entries.size(); ++j) entry_pos[entries[j]] = static_cast<std::int32_t>(j);
  // States (d, j): j indexes the left list of d ^ 1 (the triangle on the right of d), or the
  // extra last slot for "none".
  std::vector<std::int64_t> base(nd + 1, 0);
  for (std::size_t d = 0; d < nd; ++d) base[d + 1] = base[d] + (off[(d ^ 1) + 1] - off[d ^ 1]) + 1;
  auto state = [&](std::int32_t d, std::int32_t j) {
    return base[d] + (j < 0 ? off[(d ^ 1) + 1] - off[d ^ 1] : j - off[d ^ 1]);
  };
  std::vector<std::int64_t> value(base[nd], -2);  // -2: not computed, -3: on the stack

  // Exact pair costs: convex edges directly; area ratios ranked over all adjacent pairs.
  std::vector<std::int32_t> pair_base(nd + 1, 0), pair_rank;
  Areas areas(p, c.triangles.data(), c.num_triangles());
  if (objective == PairObjective::area_ratio) {
    // Pairs (left entry of d, left entry of d ^ 1) for even d (each undirected edge once).
    for (std::size_t d = 0; d < nd; ++d)
      pair_base[d + 1] = pair_base[d] + (d % 2 == 0 ? (off[d + 1] - off[d]) * (off[d + 2] - off[d + 1]) : 0);
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs(pair_base[nd]);
    for (std::size_t d = 0; d < nd; d += 2)
      for (std::int32_t i = off[d], q = pair_base[d]; i < off[d + 1]; ++i)
        for (std::int32_t j = off[d + 1]; j < off[d + 2]; ++j, ++q)
          pairs[q] = {entries[i] / 3, entries[j] / 3};
    pair_rank = rank_pairs(areas, pairs);
  }
  bool bottleneck = objective == PairObjective::area_ratio;
  // Cost of the pair across d: entry e on the left of d, entry o (or -1) on the left of d ^ 1.
  auto pair_cost = [&](std::int32_t d, std::int32_t e, std::int32_t o) -> std::int64_t {
    if (o < 0) return bottleneck ? -1 : 0;
    if (bottleneck) {
      std::int32_t even = d & ~1, le = d == even ? e : o, ro = d == even ? o : e;
      return pair_rank[pair_base[even] + (entry_pos[le] - off[even]) * (off[even + 2] - off[even + 1]) +
                       (entry_pos[ro] - off[even + 1])];
    }
    std::int32_t t = e / 3, i = e % 3, u = o / 3, k = o % 3;
    std::int32_t x = c.triangles[3 * t + i], y = c.triangles[3 * t + (i + 1) % 3],
                 w = c.triangles[3 * t + (i + 2) % 3], a = c.triangles[3 * u + (k + 2) % 3];
    return convex_edge(p, z, x, y, w, a) ? 0 : 1;
  };
  auto combine = [&](std::int64_t a, std::int64_t b) { return bottleneck ? std::max(a, b) : a + b; };
  // The triangle of entry e = 3t + i on the left of d and its children (directed, each with
  // the entry of t on the left of its reverse).
  struct Child { std::int32_t d, j; };
  auto children = [&](std::int32_t e, Child out[2]) {
    std::int32_t t = e / 3, i = e % 3;
    const std::int32_t* te = &c.triangle_edges[3 * t];
    std::int32_t s_left = te[(i + 2) % 3], s_right = te[(i + 1) % 3];  // w -> x, y -> w
    out[0] = {s_left ^ 1, entry_pos[3 * t + (i + 2) % 3]};
    out[1] = {s_right ^ 1, entry_pos[3 * t + (i + 1) % 3]};
  };
  auto child_value = [&](const Child& ch) -> std::int64_t {
    if (outside[ch.d]) return bottleneck ? -1 : 0;
    return value[state(ch.d, ch.j)];
  };
  auto best_of = [&](std::int32_t d, std::int32_t j, std::int32_t* chosen) {
    std::int64_t best = kInfinite;
    for (std::int32_t q = off[d]; q < off[d + 1]; ++q) {
      Child ch[2];
      children(entries[q], ch);
      std::int64_t l = child_value(ch[0]), r = child_value(ch[1]);
      if (l >= kInfinite || r >= kInfinite) continue;
      std::int64_t v = combine(combine(pair_cost(d, entries[q], j < 0 ? -1 : entries[j]), l), r);
      if (v < best) best = v, *chosen = entries[q];
    }
    return best;
  };

  struct Frame { std::int32_t d, j; };
  std::vector<Frame> stack{{root, -1}};
  std::size_t done = 0;
  while (!stack.empty()) {
    Frame f = stack.back();
    std::int64_t& v = value[state(f.d, f.j)];
    if (v >= -1 || v == kInfinite) {  // computed
      stack.pop_back();
      continue;
    }
    if (v == -2) {
      v = -3;
      for (std::int32_t q = off[f.d]; q < off[f.d + 1]; ++q) {
        Child ch[2];
        children(entries[q], ch);
        for (const Child& x : ch)
          if (!outside[x.d]) {
            std::int64_t cv = value[state(x.d, x.j)];
            if (cv == -3) throw std::logic_error("pair dynamic program: cycle");
            if (cv == -2) stack.push_back({x.d, x.j});
          }
      }
      continue;
    }
    std::int32_t chosen = -1;
    v = best_of(f.d, f.j, &chosen);
    stack.pop_back();
    if (++done % 4096 == 0) progress.tick(std::min(0.99, static_cast<double>(done) / static_cast<double>(value.size())));
  }

  PairSolution out;
  out.value = value[state(root, -1)];
  if (out.value >= kInfinite) {
    out.infeasible = true;
    return out;
  }
  std::vector<Frame> todo{{root, -1}};
  std::int64_t worst = -1;
  double worst_ratio = 1.0;
  while (!todo.empty()) {
    Frame f = todo.back();
    todo.pop_back();
    std::int32_t chosen = -1;
    best_of(f.d, f.j, &chosen);
    out.triangles.push_back(chosen / 3);
    if (bottleneck && f.j >= 0) {
      std::int64_t r = pair_cost(f.d, chosen, entries[f.j]);
      if (r > worst) {
        worst = r;
        double a = areas.value(chosen / 3), b = areas.value(entries[f.j] / 3);
        worst_ratio = std::max(a, b) / std::min(a, b);
      }
    }
    Child ch[2];
    children(chosen, ch);
    for (const Child& x : ch)
      if (!outside[x.d]) todo.push_back({x.d, x.j});
  }
  out.ratio = worst_ratio;
  return out;
}

}  // namespace optimaltin
