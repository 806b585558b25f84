#include "optimaltin/stabbing_bounds.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include "optimaltin/delaunay.hpp"

namespace optimaltin {

namespace {

// Points of one sweep in (x, y) order and the x-rank ("group") of each.
struct Sweep {
  std::vector<Point> p;
  std::vector<std::int32_t> group;
  std::int32_t groups = 0;
};

Sweep make_sweep(std::vector<Point> p) {
  // A lambda, not &lex_less, so that the comparison inlines (the sort dominates the run time).
  std::sort(p.begin(), p.end(), [](const Point& a, const Point& b) { return lex_less(a, b); });
  Sweep s{std::move(p), {}, 0};
  s.group.resize(s.p.size());
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    if (k > 0 && s.p[k] == s.p[k - 1])
      throw DuplicateError("bridge_bounds: two points are equal");
    if (k > 0 && s.p[k].x != s.p[k - 1].x) ++s.groups;
    s.group[k] = s.groups;
  }
  ++s.groups;
  return s;
}

// The same points as (-x, y), again in (x, y) order: groups reversed, y order kept inside each.
Sweep mirrored(const Sweep& s) {
  Sweep m;
  std::size_t n = s.p.size();
  m.p.reserve(n);
  m.group.reserve(n);
  m.groups = s.groups;
  for (std::size_t end = n; end > 0;) {
    std::size_t begin = end;
    while (begin > 0 && s.group[begin - 1] == s.group[end - 1]) --begin;
    for (std::size_t k = begin; k < end; ++k) {
      m.p.push_back({-s.p[k].x, s.p[k].y});
      m.group.push_back(s.groups - 1 - s.group[k]);
    }
    end = begin;
  }
  return m;
}

// Monotone chain keeping collinear points: pops only on a strict turn of the wrong sign
// (sign +1 for the upper chain, which must turn right, -1 for the lower one).
struct Chain {
  int wrong_turn;
  std::vector<std::int32_t> stack;

  void push(const std::vector<Point>& p, std::int32_t k) {
    while (stack.size() >= 2 &&
           orient_filtered(p[stack[stack.size() - 2]], p[stack.back()], p[k]) == wrong_turn)
      stack.pop_back();
    stack.push_back(k);
  }
};

// For each gap g: |B_U(g)| of the points with group <= g.
std::vector<std::int32_t> visible_low_side(const Sweep& s) {
  std::size_t n = s.p.size();
  std::int32_t gaps = s.groups - 1;
  Chain upper{+1, {}}, lower{-1, {}};
  upper.stack.reserve(n);
  lower.stack.reserve(n);
  // Stack positions never change while a point is on a stack, and a popped point never returns.
  std::vector<std::int32_t> upos(n), lpos(n);
  std::vector<std::int32_t> usize(gaps), lsize(gaps), count(gaps);
  for (std::size_t k = 0; k < n; ++k) {
    auto i = static_cast<std::int32_t>(k);
    upper.push(s.p, i);
    lower.push(s.p, i);
    upos[k] = static_cast<std::int32_t>(upper.stack.size()) - 1;
    lpos[k] = static_cast<std::int32_t>(lower.stack.size()) - 1;
    std::int32_t g = s.group[k];
    if (g < gaps && s.group[k + 1] != g) {  // last point of the low side of gap g
      usize[g] = static_cast<std::int32_t>(upper.stack.size());
      lsize[g] = static_cast<std::int32_t>(lower.stack.size());
      count[g] = i + 1;
    }
  }
  // Now the stacks are the global chains; t_U(g) = their last point with group <= g.
  std::vector<std::int32_t> visible(gaps);
  std::size_t ut = 0, lt = 0;
  for (std::int32_t g = 0; g < gaps; ++g) {
    while (s.group[upper.stack[ut + 1]] <= g) ++ut;
    while (s.group[lower.stack[lt + 1]] <= g) ++lt;
    std::int32_t pu = upos[upper.stack[ut]], pl = lpos[lower.stack[lt]];
    // Both chains hold every point only when the low side is collinear: otherwise they share
    // just two points and |U| + |L| - 2 <= count.
    bool collinear = usize[g] == count[g] && lsize[g] == count[g];
    // The chains share the first and last point; the first is counted twice only when both
    // tangents start there.
    visible[g] = collinear ? count[g]
                           : (usize[g] - pu) + (lsize[g] - pl) - 1 - (pu == 0 && pl == 0);
  }
  return visible;
}

// LB for every gap of the sweep's x axis.
std::vector<std::int32_t> axis_bounds(const Sweep& s) {
  std::vector<std::int32_t> low = visible_low_side(s), high = visible_low_side(mirrored(s));
  std::size_t gaps = low.size();
  std::vector<std::int32_t> lb(gaps);
  for (std::size_t g = 0; g < gaps; ++g) lb[g] = low[g] + high[gaps - 1 - g] - 1;
  return lb;
}

void require_not_collinear(const Sweep& s) {
  std::size_t n = s.p.size();
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (orient(s.p[0], s.p[n - 1], s.p[k]) != 0) return;
  throw CollinearError("bridge_bounds: all points are collinear");
}

}  // namespace

StabBounds bridge_bounds(const Point* points, std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("bridge_bounds: too many points");
  if (n < 3) throw CollinearError("bridge_bounds needs at least 3 points");
  Sweep by_x = make_sweep(std::vector<Point>(points, points + n));
  require_not_collinear(by_x);
  std::vector<Point> swapped(n);
  for (std::size_t i = 0; i < n; ++i) swapped[i] = {points[i].y, points[i].x};
  StabBounds b;
  b.vertical = axis_bounds(by_x);
  b.horizontal = axis_bounds(make_sweep(std::move(swapped)));
  return b;
}

}  // namespace optimaltin
