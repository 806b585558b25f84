#include "optimaltin/triangle_ranks.hpp"

#include <gmpxx.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

namespace optimaltin {

namespace {

constexpr double kU = 0x1p-53;  // unit roundoff
constexpr double kInf = std::numeric_limits<double>::infinity();
// min_angle keys are cos^2 <= 1, so their error bound is absolute (derivation in angle_bounds).
constexpr double kAngleBound = 32 * kU;

// Edge vectors u = b - a, v = c - a, w = c - b, each one rounded difference of input coordinates
// (w is not v - u, which would round twice): |computed - exact| <= kU |exact|.
struct Edges {
  double ux, uy, vx, vy, wx, wy;
};

Edges edges_of(const Point& a, const Point& b, const Point& c) {
  return {b.x - a.x, b.y - a.y, c.x - a.x, c.y - a.y, c.x - b.x, c.y - b.y};
}

// The bounds use the model fl(x op y) = (x op y)(1 + d), |d| <= kU. For sums it holds at any
// magnitude short of overflow, for products only without underflow: with every nonzero
// difference in [2^-200, 2^200], products of two or four of them are normal doubles. A computed
// difference is 0 exactly when the exact one is.
bool in_filter_range(const Edges& e) {
  for (double d : {e.ux, e.uy, e.vx, e.vy, e.wx, e.wy}) {
    double mag = std::fabs(d);
    if (!(mag == 0 || (mag >= 0x1p-200 && mag <= 0x1p200))) return false;  // rejects NaN too
  }
  return true;
}

// In all three the bound is well above the first-order error (8u against ~4u, 32u against
// ~19u), which leaves room for the O(u^2) terms and the rounding of the bound itself and of
// lo = key - bound, hi = key + bound. FMA contraction by the compiler only removes roundings, so
// the bounds stay valid under it.

// max_area, det = ux vy - uy vx: each product of two rounded differences is within gamma_3 ~ 3u
// of the exact product, the subtraction adds u |det|, so |error| <= ~4u (|ux vy| + |uy vx|).
detail::KeyBounds area_bounds(const Edges& e) {
  double l = e.ux * e.vy, r = e.uy * e.vx;
  double key = std::fabs(l - r), bound = 8 * kU * (std::fabs(l) + std::fabs(r));
  return {key - bound, key, key + bound};
}

// max_edge: a squared length (two rounded differences squared, one sum of positive terms) is
// within gamma_4 ~ 4u relatively, hence so is the maximum of three.
detail::KeyBounds edge_bounds(const Edges& e) {
  double key = std::max({e.ux * e.ux + e.uy * e.uy, e.vx * e.vx + e.vy * e.vy,
                         e.wx * e.wx + e.wy * e.wy});
  double bound = 8 * kU * key;
  return {key - bound, key, key + bound};
}

// min_angle: cos^2 at a corner with edge vectors p, q is dot^2 / (|p|^2 |q|^2). The computed dot
// is within ~4u (|px qx| + |py qy|) <= 4u |p||q| (Cauchy-Schwarz) of the exact one, which moves
// cos^2 by at most 2 * 4u; the squared lengths (~4u each) and the three remaining roundings add
// ~11u relatively to a value <= 1: ~19u absolute. The key is the maximum over corners with a
// positive dot, and the maximal corner has cos^2 >= 1/4; a corner whose computed dot has the
// wrong sign has a computed cos^2 of order (8u)^2 and is never the maximum, so the maximum is
// within ~19u too.
// (A dot^2 that underflows belongs to a corner with cos^2 < 2^-200, equally irrelevant.)
// The three corners: at a (u, v), at b (-u, w), at c (-v, -w).
struct AngleCorners {
  double dot[3], s1[3], s2[3];
};

AngleCorners corners_of(const Edges& e, double su, double sv, double sw) {
  return {{e.ux * e.vx + e.uy * e.vy, -(e.ux * e.wx + e.uy * e.wy), e.vx * e.wx + e.vy * e.wy},
          {su, su, sv},
          {sv, sw, sw}};
}

detail::KeyBounds angle_bounds(const Edges& e) {
  double su = e.ux * e.ux + e.uy * e.uy, sv = e.vx * e.vx + e.vy * e.vy;
  double sw = e.wx * e.wx + e.wy * e.wy;
  // A repeated vertex (a zero difference is exact): smallest angle 0 by convention, cos^2 = 1.
  if (su == 0 || sv == 0 || sw == 0) return {1, 1, 1};
  AngleCorners k = corners_of(e, su, sv, sw);
  double key = 0;
  for (int i = 0; i < 3; ++i)
    if (k.dot[i] > 0) key = std::max(key, k.dot[i] * k.dot[i] / (k.s1[i] * k.s2[i]));
  return {key - kAngleBound, key, key + kAngleBound};
}

// Error-free checks that one rounded operation was exact (TwoSum; the FMA residual of a product
// or quotient). Used in the filter range, where the residual of an inexact product of normal
// doubles is far above underflow, so a zero residual means exact.
bool sub_exact(double x, double y, double d) {  // d = fl(x - y)
  double yy = d - x;
  return (x - (d - yy)) + (-y - yy) == 0;
}
bool add_exact(double x, double y, double s) {  // s = fl(x + y)
  double yy = s - x;
  return (x - (s - yy)) + (y - yy) == 0;
}
bool mul_exact(double x, double y, double p) { return std::fma(x, y, -p) == 0; }
bool div_exact(double n, double d, double q) { return std::fma(q, d, -n) == 0; }

// Squared length x^2 + y^2; exact is cleared when it was rounded.
double squared(double x, double y, bool& exact) {
  double xx = x * x, yy = y * y, s = xx + yy;
  exact = mul_exact(x, x, xx) && mul_exact(y, y, yy) && add_exact(xx, yy, s);
  return s;
}

// The exact key as a double, when the filter's evaluation was free of rounding (integer and grid
// coordinates, most exact ties): the cheap first stage of an exact comparison.
bool exact_in_doubles(const Point& a, const Point& b, const Point& c, TriangleMeasure measure,
                      double& key) {
  Edges e = edges_of(a, b, c);
  if (!in_filter_range(e)) return false;
  if (!sub_exact(b.x, a.x, e.ux) || !sub_exact(b.y, a.y, e.uy) || !sub_exact(c.x, a.x, e.vx) ||
      !sub_exact(c.y, a.y, e.vy) || !sub_exact(c.x, b.x, e.wx) || !sub_exact(c.y, b.y, e.wy))
    return false;
  if (measure == TriangleMeasure::max_area) {
    double l = e.ux * e.vy, r = e.uy * e.vx, d = l - r;
    key = std::fabs(d);
    return mul_exact(e.ux, e.vy, l) && mul_exact(e.uy, e.vx, r) && sub_exact(l, r, d);
  }
  bool eu, ev, ew;
  double su = squared(e.ux, e.uy, eu), sv = squared(e.vx, e.vy, ev), sw = squared(e.wx, e.wy, ew);
  if (measure == TriangleMeasure::max_edge) {
    key = std::max({su, sv, sw});
    return eu && ev && ew;
  }
  if (su == 0 || sv == 0 || sw == 0) return key = 1, true;
  // Only corners with computed cos^2 >= 1/8 can hold the maximum (exact >= 1/4, errors
  // <= kAngleBound in any evaluation order), so only they need to be exact; that also keeps every
  // residual checked here far above underflow. Corner b's vectors are negated, which is exact.
  const double p[3][4] = {
      {e.ux, e.vx, e.uy, e.vy}, {-e.ux, e.wx, -e.uy, e.wy}, {e.vx, e.wx, e.vy, e.wy}};
  const double s1[3] = {su, su, sv}, s2[3] = {sv, sw, sw};
  const bool exact_s[3] = {eu && ev, eu && ew, ev && ew};
  key = 0;
  for (int i = 0; i < 3; ++i) {
    double px = p[i][0] * p[i][1], py = p[i][2] * p[i][3], dot = px + py;
    if (!(dot > 0)) continue;
    double dd = dot * dot, ss = s1[i] * s2[i], q = dd / ss;
    if (q < 0.125) continue;
    if (!(exact_s[i] && mul_exact(p[i][0], p[i][1], px) && mul_exact(p[i][2], p[i][3], py) &&
          add_exact(px, py, dot) && mul_exact(dot, dot, dd) && mul_exact(s1[i], s2[i], ss) &&
          div_exact(dd, ss, q)))
      return false;
    key = std::max(key, q);
  }
  return true;
}

// The exact stage in integers. A triangle's six coordinates are written as integers times 2^s
// with one shift s per triangle (every double is an integer times a power of two), so all the
// arithmetic is in mpz, without the gcds of rationals. Keys:
//   max_area, max_edge: num * 2^exp (num >= 0), compared by leading bit, then aligned;
//   min_angle: num / den > 0, scale free, not reduced (compared by cross-multiplication).
struct ExactKey {
  mpz_class num, den;
  long exp = 0;
};

// x = mant * 2^exp with an odd mant (0 for x = 0).
struct Dyadic {
  std::int64_t mant;
  long exp;
};

Dyadic dyadic_of(double x) {
  if (x == 0) return {0, 0};
  int e;
  auto mant = static_cast<std::int64_t>(std::ldexp(std::frexp(x, &e), 53));  // |mant| < 2^53
  long exp = static_cast<long>(e) - 53;
  for (; mant % 2 == 0; mant /= 2) ++exp;
  return {mant, exp};
}

// Computes and compares exact keys; the integers are members so that their allocations are
// reused from one triangle to the next. (gmpxx expressions are always assigned to an mpz_class,
// never held in auto.)
class ExactArithmetic {
 public:
  explicit ExactArithmetic(TriangleMeasure measure) : measure_(measure) {}

  void key(const Point& a, const Point& b, const Point& c, ExactKey& out) {
    Dyadic d[6] = {dyadic_of(a.x), dyadic_of(a.y), dyadic_of(b.x),
                   dyadic_of(b.y), dyadic_of(c.x), dyadic_of(c.y)};
    long s = std::numeric_limits<long>::max();
    for (const Dyadic& q : d)
      if (q.mant != 0) s = std::min(s, q.exp);
    for (int i = 0; i < 6; ++i) {
      mpz_set_d(xy_[i].get_mpz_t(), static_cast<double>(d[i].mant));  // an integer < 2^53
      if (d[i].mant != 0) mpz_mul_2exp(xy_[i].get_mpz_t(), xy_[i].get_mpz_t(), d[i].exp - s);
    }
    ux_ = xy_[2] - xy_[0], uy_ = xy_[3] - xy_[1], vx_ = xy_[4] - xy_[0], vy_ = xy_[5] - xy_[1];
    wx_ = xy_[4] - xy_[2], wy_ = xy_[5] - xy_[3];
    if (measure_ == TriangleMeasure::max_area) {
      out.num = ux_ * vy_ - uy_ * vx_;
      out.num = abs(out.num);
      out.exp = 2 * s;
      return;
    }
    su_ = ux_ * ux_ + uy_ * uy_, sv_ = vx_ * vx_ + vy_ * vy_, sw_ = wx_ * wx_ + wy_ * wy_;
    if (measure_ == TriangleMeasure::max_edge) {
      const mpz_class* top = &su_;
      for (const mpz_class* l : {&sv_, &sw_})
        if (*l > *top) top = l;
      out.num = *top;
      out.exp = 2 * s;
      return;
    }
    if (sgn(su_) == 0 || sgn(sv_) == 0 || sgn(sw_) == 0) {  // repeated vertex: cos^2 = 1
      out.num = 1, out.den = 1;
      return;
    }
    // cos^2 = dot^2 / (|p|^2 |q|^2) at the corners a (u, v), b (-u, w), c (-v, -w).
    out.num = 0, out.den = 1;
    const mpz_class* s1[3] = {&su_, &su_, &sv_};
    const mpz_class* s2[3] = {&sv_, &sw_, &sw_};
    for (int i = 0; i < 3; ++i) {
      if (i == 0) dot_ = ux_ * vx_ + uy_ * vy_;
      if (i == 1) dot_ = -(ux_ * wx_ + uy_ * wy_);
      if (i == 2) dot_ = vx_ * wx_ + vy_ * wy_;
      if (sgn(dot_) <= 0) continue;
      p_ = dot_ * dot_, q_ = *s1[i] * *s2[i];
      t1_ = p_ * out.den, t2_ = out.num * q_;
      if (t1_ > t2_) out.num = p_, out.den = q_;
    }
  }

  bool less(const ExactKey& x, const ExactKey& y) {
    if (measure_ == TriangleMeasure::min_angle) {
      t1_ = x.num * y.den, t2_ = y.num * x.den;
      return t1_ < t2_;
    }
    int sx = sgn(x.num), sy = sgn(y.num);  // both >= 0
    if (sx == 0 || sy == 0) return sx < sy;
    // Compare the positions of the leading bits, then the aligned integers.
    long tx = static_cast<long>(mpz_sizeinbase(x.num.get_mpz_t(), 2)) + x.exp;
    long ty = static_cast<long>(mpz_sizeinbase(y.num.get_mpz_t(), 2)) + y.exp;
    if (tx != ty) return tx < ty;
    if (x.exp == y.exp) return x.num < y.num;
    if (x.exp > y.exp) {
      mpz_mul_2exp(t1_.get_mpz_t(), x.num.get_mpz_t(), x.exp - y.exp);
      return t1_ < y.num;
    }
    mpz_mul_2exp(t1_.get_mpz_t(), y.num.get_mpz_t(), y.exp - x.exp);
    return x.num < t1_;
  }

 private:
  TriangleMeasure measure_;
  mpz_class xy_[6], ux_, uy_, vx_, vy_, wx_, wy_, su_, sv_, sw_, dot_, p_, q_, t1_, t2_;
};

// Exact comparisons of keys inside a cluster. Each triangle is checked at most once for an
// error-free double evaluation, and its integer key computed at most once, only when compared
// with a triangle whose double evaluation was not exact.
class ExactOrder {
 public:
  ExactOrder(const Point* points, const std::int32_t* triangles, TriangleMeasure measure,
             const std::vector<detail::KeyBounds>& bounds)
      : points_(points),
        triangles_(triangles),
        measure_(measure),
        bounds_(bounds),
        arithmetic_(measure),
        in_doubles_(bounds.size(), kUnknown),
        double_key_(bounds.size()),
        slot_(bounds.size(), -1) {}

  // Exactly: key(s) < key(t). The filter decides when the intervals are disjoint.
  bool less(std::int32_t s, std::int32_t t) {
    const detail::KeyBounds &x = bounds_[s], &y = bounds_[t];
    if (x.hi < y.lo) return true;
    if (y.hi < x.lo) return false;
    if (in_doubles(s) && in_doubles(t)) return double_key_[s] < double_key_[t];
    return arithmetic_.less(exact_key(s), exact_key(t));
  }

 private:
  static constexpr std::int8_t kUnknown = -1;

  const Point& vertex(std::int32_t t, int k) const {
    return points_[triangles_[3 * static_cast<std::size_t>(t) + k]];
  }

  bool in_doubles(std::int32_t t) {
    if (in_doubles_[t] == kUnknown)
      in_doubles_[t] =
          exact_in_doubles(vertex(t, 0), vertex(t, 1), vertex(t, 2), measure_, double_key_[t]);
    return in_doubles_[t] != 0;
  }

  const ExactKey& exact_key(std::int32_t t) {
    if (slot_[t] < 0) {
      slot_[t] = static_cast<std::int32_t>(keys_.size());
      keys_.emplace_back();
      arithmetic_.key(vertex(t, 0), vertex(t, 1), vertex(t, 2), keys_.back());
    }
    return keys_[slot_[t]];
  }

  const Point* points_;
  const std::int32_t* triangles_;
  TriangleMeasure measure_;
  const std::vector<detail::KeyBounds>& bounds_;
  ExactArithmetic arithmetic_;
  std::vector<std::int8_t> in_doubles_;  // kUnknown, 0 or 1
  std::vector<double> double_key_;       // the exact key, where in_doubles_ is 1
  std::vector<std::int32_t> slot_;       // index into keys_, or -1
  std::deque<ExactKey> keys_;            // a deque: no reallocation of GMP values
};

}  // namespace

namespace detail {
KeyBounds filtered_key(const Point& a, const Point& b, const Point& c, TriangleMeasure measure) {
  Edges e = edges_of(a, b, c);
  if (!in_filter_range(e)) return {-kInf, std::numeric_limits<double>::quiet_NaN(), kInf};
  switch (measure) {
    case TriangleMeasure::max_area: return area_bounds(e);
    case TriangleMeasure::max_edge: return edge_bounds(e);
    case TriangleMeasure::min_angle: return angle_bounds(e);
  }
  throw std::invalid_argument("filtered_key: unknown measure");
}
}  // namespace detail

std::vector<std::int32_t> triangle_ranks(const Point* points, const std::int32_t* triangles,
                                         std::size_t m, TriangleMeasure measure) {
  if (m > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("triangle_ranks: too many triangles");
  std::vector<detail::KeyBounds> bounds(m);
  std::vector<std::pair<double, std::int32_t>> order(m);  // (lo, triangle)
  for (std::size_t t = 0; t < m; ++t) {
    const std::int32_t* v = triangles + 3 * t;
    const Point &a = points[v[0]], &b = points[v[1]], &c = points[v[2]];
    for (const Point* p : {&a, &b, &c})
      if (!std::isfinite(p->x) || !std::isfinite(p->y))
        throw std::invalid_argument("triangle_ranks: non-finite coordinate");
    bounds[t] = detail::filtered_key(a, b, c, measure);
    order[t] = {bounds[t].lo, static_cast<std::int32_t>(t)};
  }
  std::sort(order.begin(), order.end());

  // Clusters: maximal runs (in lo order) where each interval starts no later than the furthest
  // end so far. The next run's first lo, and so every later lo and exact key, is above every hi
  // of the run, so the runs are ordered with certainty and equal keys share a run.
  std::vector<std::int32_t> rank(m), cluster;
  std::optional<ExactOrder> exact;  // only built when some cluster needs it
  std::int32_t next = 0;
  for (std::size_t i = 0; i < m;) {
    double reach = bounds[order[i].second].hi;
    std::size_t j = i + 1;
    for (; j < m && order[j].first <= reach; ++j)
      reach = std::max(reach, bounds[order[j].second].hi);
    if (j == i + 1) {
      rank[order[i].second] = next++;
    } else {
      if (!exact) exact.emplace(points, triangles, measure, bounds);
      cluster.clear();
      for (std::size_t k = i; k < j; ++k) cluster.push_back(order[k].second);
      auto less = [&](std::int32_t s, std::int32_t t) { return exact->less(s, t); };
      std::sort(cluster.begin(), cluster.end(), less);
      rank[cluster[0]] = next;
      for (std::size_t k = 1; k < cluster.size(); ++k) {
        if (less(cluster[k - 1], cluster[k])) ++next;
        rank[cluster[k]] = next;
      }
      ++next;
    }
    i = j;
  }
  return rank;
}

double triangle_measure_value(const Point* points, const std::int32_t* tri,
                              TriangleMeasure measure) {
  constexpr double kDegrees = 180.0 / 3.14159265358979323846;
  Edges e = edges_of(points[tri[0]], points[tri[1]], points[tri[2]]);
  // Scaled by a power of two (exact) so that products neither overflow nor underflow.
  double big = std::max({std::fabs(e.ux), std::fabs(e.uy), std::fabs(e.vx), std::fabs(e.vy),
                         std::fabs(e.wx), std::fabs(e.wy)});
  if (!std::isfinite(big)) return std::numeric_limits<double>::quiet_NaN();
  if (big == 0) return 0;
  int ex;
  std::frexp(big, &ex);
  for (double* d : {&e.ux, &e.uy, &e.vx, &e.vy, &e.wx, &e.wy}) *d = std::ldexp(*d, -ex);
  switch (measure) {
    case TriangleMeasure::max_area:
      return std::ldexp(0.5 * std::fabs(e.ux * e.vy - e.uy * e.vx), 2 * ex);
    case TriangleMeasure::max_edge:
      return std::ldexp(std::sqrt(std::max({e.ux * e.ux + e.uy * e.uy, e.vx * e.vx + e.vy * e.vy,
                                            e.wx * e.wx + e.wy * e.wy})),
                        ex);
    case TriangleMeasure::min_angle: {
      // atan2(|cross|, dot) per corner, from that corner's own edge vectors: accurate for small
      // angles too. A repeated vertex gives atan2(0, 0) = 0, the convention of triangle_ranks.
      double at_a = std::atan2(std::fabs(e.ux * e.vy - e.uy * e.vx), e.ux * e.vx + e.uy * e.vy);
      double at_b =
          std::atan2(std::fabs(e.ux * e.wy - e.uy * e.wx), -(e.ux * e.wx + e.uy * e.wy));
      double at_c = std::atan2(std::fabs(e.vx * e.wy - e.vy * e.wx), e.vx * e.wx + e.vy * e.wy);
      return std::min({at_a, at_b, at_c}) * kDegrees;
    }
  }
  throw std::invalid_argument("triangle_measure_value: unknown measure");
}

}  // namespace optimaltin
