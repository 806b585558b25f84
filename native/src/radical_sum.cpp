#include "optimaltin/radical_sum.hpp"

#include <gmpxx.h>
#include <mpfr.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace optimaltin {

namespace {

constexpr double kU = 0x1p-53;  // unit roundoff

struct Term {
  std::int32_t s, t;
  int sign;
  double sq;   // dx^2 + dy^2 in doubles
  bool exact;  // sq is the exact squared length
};

// a - b with the exact rounding error (Knuth's TwoSum; valid without overflow).
inline double diff_error(double a, double b, double& d) {
  d = a - b;
  double bb = d - a;
  return (a - (d - bb)) + (-b - bb);
}

void make_term(const Point* p, std::int32_t s, std::int32_t t, int sign, Term& out) {
  if (s > t) std::swap(s, t);
  out.s = s, out.t = t, out.sign = sign;
  double dx, dy;
  double ex = diff_error(p[t].x, p[s].x, dx), ey = diff_error(p[t].y, p[s].y, dy);
  double xx = dx * dx, yy = dy * dy, sq = xx + yy;
  out.sq = sq;
  double bb = sq - xx, es = (xx - (sq - bb)) + (yy - bb);
  out.exact = ex == 0 && ey == 0 && std::fma(dx, dx, -xx) == 0 && std::fma(dy, dy, -yy) == 0 &&
              es == 0 && std::isfinite(sq) && (sq == 0 || sq > 1e-290);
}

// Sign of sum_c coef[c] * sqrt(rep[c]) (rep[c] > 0) by interval evaluation with directed
// rounding at `prec` bits; 0 when the interval holds 0.
int interval_sign(const std::vector<mpq_class>& coef, const std::vector<mpq_class>& rep,
                  mpfr_prec_t prec) {
  mpfr_t lo, hi, slo, shi, clo, chi, t;
  for (mpfr_ptr x : {lo, hi, slo, shi, clo, chi, t}) mpfr_init2(x, prec);
  mpfr_set_zero(lo, 1);
  mpfr_set_zero(hi, 1);
  for (std::size_t c = 0; c < coef.size(); ++c) {
    int sc = sgn(coef[c]);
    if (sc == 0) continue;
    mpfr_set_q(slo, rep[c].get_mpq_t(), MPFR_RNDD);
    mpfr_sqrt(slo, slo, MPFR_RNDD);
    mpfr_set_q(shi, rep[c].get_mpq_t(), MPFR_RNDU);
    mpfr_sqrt(shi, shi, MPFR_RNDU);
    mpfr_set_q(clo, coef[c].get_mpq_t(), MPFR_RNDD);
    mpfr_set_q(chi, coef[c].get_mpq_t(), MPFR_RNDU);
    // [clo, chi] * [slo, shi] with slo > 0.
    mpfr_mul(t, clo, sc > 0 ? slo : shi, MPFR_RNDD);
    mpfr_add(lo, lo, t, MPFR_RNDD);
    mpfr_mul(t, chi, sc > 0 ? shi : slo, MPFR_RNDU);
    mpfr_add(hi, hi, t, MPFR_RNDU);
  }
  int result = mpfr_sgn(lo) > 0 ? 1 : (mpfr_sgn(hi) < 0 ? -1 : 0);
  for (mpfr_ptr x : {lo, hi, slo, shi, clo, chi, t}) mpfr_clear(x);
  return result;
}

// The same when the sum is known to be nonzero (reps pairwise independent, some coef nonzero):
// at doubling precision until the interval excludes 0.
int sign_of_radicals(const std::vector<mpq_class>& coef, const std::vector<mpq_class>& rep) {
  for (mpfr_prec_t prec = 128;; prec *= 2)
    if (int result = interval_sign(coef, rep, prec)) return result;
}

int exact_sign(const Point* p, const std::vector<Term>& terms) {
  // The exact squared lengths; first an interval evaluation of the sum as it stands, which
  // decides every sum that is not (nearly) zero without the grouping below (quadratic in the
  // number of terms: pairwise perfect-square tests).
  std::vector<mpq_class> squares, signs;
  mpq_class dx, dy;
  for (const Term& e : terms) {
    dx = mpq_class(p[e.t].x) - mpq_class(p[e.s].x);
    dy = mpq_class(p[e.t].y) - mpq_class(p[e.s].y);
    squares.push_back(dx * dx + dy * dy);
    signs.emplace_back(sgn(squares.back()) == 0 ? 0 : e.sign);
  }
  if (int result = interval_sign(signs, squares, 128)) return result;
  std::vector<mpq_class> rep, coef;
  mpq_class ratio;
  mpz_class rn, rd;
  for (std::size_t k = 0; k < terms.size(); ++k) {
    const Term& e = terms[k];
    const mpq_class& sq = squares[k];
    if (sgn(sq) == 0) continue;
    bool placed = false;
    for (std::size_t c = 0; c < rep.size() && !placed; ++c) {
      ratio = sq / rep[c];  // canonical: numerator and denominator coprime
      if (!mpz_perfect_square_p(ratio.get_num_mpz_t()) ||
          !mpz_perfect_square_p(ratio.get_den_mpz_t()))
        continue;
      mpz_sqrt(rn.get_mpz_t(), ratio.get_num_mpz_t());
      mpz_sqrt(rd.get_mpz_t(), ratio.get_den_mpz_t());
      mpq_class q(rn, rd);
      q.canonicalize();
      if (e.sign > 0)
        coef[c] += q;
      else
        coef[c] -= q;
      placed = true;
    }
    if (!placed) {
      rep.push_back(sq);
      coef.emplace_back(e.sign);
    }
  }
  int pos = 0, neg = 0;
  for (const mpq_class& c : coef) pos += sgn(c) > 0, neg += sgn(c) < 0;
  if (pos == 0 && neg == 0) return 0;
  if (neg == 0) return 1;
  if (pos == 0) return -1;
  return sign_of_radicals(coef, rep);
}

// Multiset difference: keeps |net| copies of each key with the net sign. `same` compares keys of
// terms sorted so that equal keys are adjacent.
template <class Same>
void cancel(std::vector<Term>& terms, Same same) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < terms.size();) {
    std::size_t j = i;
    int net = 0;
    while (j < terms.size() && same(terms[i], terms[j])) net += terms[j++].sign;
    for (int c = 0; c < std::abs(net); ++c) {
      terms[out] = terms[i];
      terms[out++].sign = net > 0 ? 1 : -1;
    }
    i = j;
  }
  terms.resize(out);
}

int wide_sign(const Point* p, const std::vector<Term>& terms) {
  using Wide = long double;
  using Limits = std::numeric_limits<Wide>;
  if constexpr (Limits::digits < 64 || Limits::max_exponent < 4 * 1024 ||
                Limits::min_exponent > -4 * 1100) {
    return 0;  // not wider than double here
  } else {
    Wide sum = 0, abs_sum = 0;
    for (const Term& e : terms) {
      const Wide dx = static_cast<Wide>(p[e.t].x) - p[e.s].x;
      const Wide dy = static_cast<Wide>(p[e.t].y) - p[e.s].y;
      const Wide len = std::sqrt(dx * dx + dy * dy);
      sum += e.sign > 0 ? len : -len;
      abs_sum += len;
    }
    const Wide u = std::ldexp(Wide{1}, -Limits::digits);
    const Wide bound = (5 + static_cast<Wide>(terms.size())) * u * abs_sum * (1 + 0x1p-40L);
    if (sum > bound) return 1;
    if (-sum > bound) return -1;
    return 0;
  }
}

}  // namespace

int compare_total_length(const Point* points, const std::vector<MwtEdge>& a,
                         const std::vector<MwtEdge>& b) {
  std::vector<Term> terms(a.size() + b.size());
  for (std::size_t i = 0; i < a.size(); ++i) make_term(points, a[i].s, a[i].t, 1, terms[i]);
  for (std::size_t i = 0; i < b.size(); ++i)
    make_term(points, b[i].s, b[i].t, -1, terms[a.size() + i]);
  // 1. Common edges, then equal exact squared lengths.
  std::sort(terms.begin(), terms.end(), [](const Term& x, const Term& y) {
    return x.s < y.s || (x.s == y.s && x.t < y.t);
  });
  cancel(terms, [](const Term& x, const Term& y) { return x.s == y.s && x.t == y.t; });
  std::stable_partition(terms.begin(), terms.end(), [](const Term& x) { return x.exact; });
  auto inexact = std::find_if(terms.begin(), terms.end(), [](const Term& x) { return !x.exact; });
  std::vector<Term> rest(inexact, terms.end());
  terms.erase(inexact, terms.end());
  std::sort(terms.begin(), terms.end(), [](const Term& x, const Term& y) { return x.sq < y.sq; });
  cancel(terms, [](const Term& x, const Term& y) { return x.sq == y.sq; });
  terms.insert(terms.end(), rest.begin(), rest.end());
  terms.erase(std::remove_if(terms.begin(), terms.end(),
                             [](const Term& x) { return x.exact && x.sq == 0; }),
              terms.end());  // a point paired with itself (or a copy of it)
  if (terms.empty()) return 0;
  // 2. Doubles with an a-priori bound, while nothing over- or underflows.
  bool filter = true;
  int pos = 0, neg = 0;
  double sum = 0, abs_sum = 0;
  for (const Term& e : terms) {
    if (!(e.sq > 1e-290 && e.sq < 1e300)) filter = false;
    double len = std::sqrt(e.sq);
    sum += e.sign * len;
    abs_sum += len;
    (e.sign > 0 ? pos : neg) += 1;
  }
  if (neg == 0) return 1;  // lengths of distinct points are positive
  if (pos == 0) return -1;
  if (filter) {
    double bound = (5.0 + static_cast<double>(terms.size())) * kU * abs_sum * (1 + 0x1p-40);
    if (sum > bound) return 1;
    if (-sum > bound) return -1;
  }
  // 3. The same in long double where it is wider (x87: 64-bit significand, 15-bit exponent):
  // the squares of differences of doubles neither over- nor underflow there, and the bound's
  // derivation is the one above with u = 2^-64. It decides differences down to about k 1e-19
  // of the total, which is what symmetric inputs (regular polygons) produce.
  if (int sign = wide_sign(points, terms)) return sign;
  // 4. Exact.
  return exact_sign(points, terms);
}

}  // namespace optimaltin
