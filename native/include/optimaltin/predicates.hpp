// Exact geometric predicates: the only place where combinatorial decisions are made.
//
// CGAL's Exact_predicates_inexact_constructions_kernel evaluates each sign with a floating-point
// filter and falls back to exact arithmetic when the filter cannot decide, so every answer is the
// sign of the exact determinant over the input doubles. No epsilon anywhere.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

namespace optimaltin {

struct Point {
  double x, y;
};

inline bool operator==(const Point& a, const Point& b) { return a.x == b.x && a.y == b.y; }
// Lexicographic (x, then y) order: translation invariant, used to break cocircular ties.
inline bool lex_less(const Point& a, const Point& b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

namespace detail {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
inline Kernel::Point_2 cgal(const Point& p) { return Kernel::Point_2(p.x, p.y); }
}  // namespace detail

// +1 if a, b, c turn left (counter-clockwise), -1 if right, 0 if collinear.
inline int orient(const Point& a, const Point& b, const Point& c) {
  return static_cast<int>(CGAL::orientation(detail::cgal(a), detail::cgal(b), detail::cgal(c)));
}

// For counter-clockwise a, b, c: +1 if d is strictly inside their circumcircle, -1 if strictly
// outside, 0 if on it.
inline int incircle(const Point& a, const Point& b, const Point& c, const Point& d) {
  return static_cast<int>(CGAL::side_of_oriented_circle(detail::cgal(a), detail::cgal(b),
                                                        detail::cgal(c), detail::cgal(d)));
}

// incircle under a symbolic perturbation of the lifting map (w_i = x_i^2 + y_i^2 + eps_i, where
// the lexicographically larger point gets the infinitely larger eps). Never 0 for four distinct
// points: the determinant is linear in the eps column, so on a tie the sign is that of the
// dominant point's cofactor. Lifting d raises it above the plane (outside); lifting a circle
// vertex moves the plane at d by d's barycentric coordinate for that vertex.
inline int incircle_perturbed(const Point& a, const Point& b, const Point& c, const Point& d) {
  int s = incircle(a, b, c, d);
  if (s != 0) return s;
  const Point* top = &d;
  for (const Point* q : {&a, &b, &c})
    if (lex_less(*top, *q)) top = q;
  if (top == &d) return -1;
  if (top == &a) return orient(d, b, c);
  if (top == &b) return orient(a, d, c);
  return orient(a, b, d);
}

// The same signs with a floating-point filter in front (Shewchuk's a-priori error bounds
// "A" on the permanent, valid while nothing over- or underflows, which the range test ensures);
// what the filter cannot decide goes to the exact predicates above. For loops that evaluate
// millions of predicates on small neighbourhoods (the order-k enumeration).
inline int orient_filtered(const Point& a, const Point& b, const Point& c) {
  double l = (b.x - a.x) * (c.y - a.y), r = (b.y - a.y) * (c.x - a.x);
  double det = l - r, permanent = std::fabs(l) + std::fabs(r);
  double bound = 3.3306690738754716e-16 * permanent;
  if (permanent > 1e-250 && permanent < 1e250) {
    if (det > bound) return 1;
    if (-det > bound) return -1;
  }
  return orient(a, b, c);
}

inline int incircle_filtered(const Point& a, const Point& b, const Point& c, const Point& d) {
  double adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y;
  double cdx = c.x - d.x, cdy = c.y - d.y;
  double bc = bdx * cdy - cdx * bdy, ca = cdx * ady - adx * cdy, ab = adx * bdy - bdx * ady;
  double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy;
  double clift = cdx * cdx + cdy * cdy;
  double det = alift * bc + blift * ca + clift * ab;
  double permanent = (std::fabs(bdx * cdy) + std::fabs(cdx * bdy)) * alift +
                     (std::fabs(cdx * ady) + std::fabs(adx * cdy)) * blift +
                     (std::fabs(adx * bdy) + std::fabs(bdx * ady)) * clift;
  double bound = 1.1102230246251577e-15 * permanent;
  if (permanent > 1e-250 && permanent < 1e250) {
    if (det > bound) return 1;
    if (-det > bound) return -1;
  }
  return incircle(a, b, c, d);
}

// True when c lies strictly between a and b, given that a, b, c are collinear.
inline bool strictly_between(const Point& a, const Point& b, const Point& c) {
  if (a.x != b.x) return (a.x < c.x && c.x < b.x) || (b.x < c.x && c.x < a.x);
  return (a.y < c.y && c.y < b.y) || (b.y < c.y && c.y < a.y);
}

// Not a predicate: a rounded key. Moret & Shapiro's pseudo-angle sign(y) (1 - x / (|x| + |y|)),
// sign(0) = 1: strictly monotone in the polar angle over (-pi, pi], values in (-2, 2];
// |d pa / d angle| lies in [1/2, 1].
inline double pseudo_angle(double x, double y) {
  double a = 1.0 - x / (std::fabs(x) + std::fabs(y));
  return y < 0 ? -a : a;
}

}  // namespace optimaltin
