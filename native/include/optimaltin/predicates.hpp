// Exact geometric predicates: the only place where combinatorial decisions are made.
//
// CGAL's Exact_predicates_inexact_constructions_kernel evaluates each sign with a floating-point
// filter and falls back to exact arithmetic when the filter cannot decide, so every answer is the
// sign of the exact determinant over the input doubles. No epsilon anywhere.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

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

// True when c lies strictly between a and b, given that a, b, c are collinear.
inline bool strictly_between(const Point& a, const Point& b, const Point& c) {
  if (a.x != b.x) return (a.x < c.x && c.x < b.x) || (b.x < c.x && c.x < a.x);
  return (a.y < c.y && c.y < b.y) || (b.y < c.y && c.y < a.y);
}

}  // namespace optimaltin
