#include "optimaltin/stabbing_greedy.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "optimaltin/input_checks.hpp"
#include "optimaltin/stabbing_flip.hpp"
#include "optimaltin/stabs.hpp"

namespace optimaltin {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("stabbing_greedy: " + what);
}

// Exact comparison of |ab|^2 < |cd|^2: a floating filter (each squared length is computed with
// relative error below 4.01 u, u = 2^-53, so a gap above 1e-15 of the sum is certain), then
// CGAL's exact predicate.
bool shorter(const Point& a, const Point& b, double ab, const Point& c, const Point& d,
             double cd) {
  double gap = cd - ab, sum = ab + cd;
  if (sum > 1e-250 && sum < 1e250) {
    if (gap > 1e-15 * sum) return true;
    if (-gap > 1e-15 * sum) return false;
  }
  detail::Kernel k;
  return k.compare_distance_2_object()(detail::cgal(a), detail::cgal(b), detail::cgal(c),
                                       detail::cgal(d)) == CGAL::SMALLER;
}

// Uniform grid over the bounding box with about `cells` cells. It only proposes candidates for
// exact tests, so cell arithmetic may round: queries pad their cell ranges by one cell.
class Grid {
 public:
  Grid(const Point* points, std::size_t n, std::size_t cells) {
    double x1 = points[0].x, y1 = points[0].y;
    x0_ = x1, y0_ = y1;
    for (std::size_t i = 1; i < n; ++i) {
      x0_ = std::min(x0_, points[i].x), x1 = std::max(x1, points[i].x);
      y0_ = std::min(y0_, points[i].y), y1 = std::max(y1, points[i].y);
    }
    double w = x1 - x0_, h = y1 - y0_;  // both > 0: the points are not collinear
    double side = std::sqrt(w * h / static_cast<double>(std::max<std::size_t>(cells, 1)));
    nx_ = static_cast<std::int32_t>(std::clamp(w / side, 1.0, 4096.0));
    ny_ = static_cast<std::int32_t>(std::clamp(h / side, 1.0, 4096.0));
    cw_ = w / nx_, ch_ = h / ny_;
  }

  std::size_t size() const { return static_cast<std::size_t>(nx_) * ny_; }
  std::int32_t cell(const Point& p) const { return row(p.y) * nx_ + col(p.x); }

  // Calls f(cell) for the cells segment ab passes, widened by `pad` cells in each direction.
  template <class F>
  void cells(const Point& a, const Point& b, int pad, F&& f) const {
    const Point &l = a.x <= b.x ? a : b, &r = a.x <= b.x ? b : a;
    std::int32_t c0 = col(l.x), c1 = col(r.x);
    std::int32_t r0 = row(std::min(a.y, b.y)), r1 = row(std::max(a.y, b.y));
    if ((c1 - c0 + 1) * (r1 - r0 + 1) <= 4) {  // short segment: its padded box of cells
      for (std::int32_t rr = std::max(r0 - pad, 0); rr <= std::min(r1 + pad, ny_ - 1); ++rr)
        for (std::int32_t c = std::max(c0 - pad, 0); c <= std::min(c1 + pad, nx_ - 1); ++c)
          f(rr * nx_ + c);
      return;
    }
    for (std::int32_t c = std::max(c0 - pad, 0); c <= std::min(c1 + pad, nx_ - 1); ++c) {
      std::int32_t cc = std::clamp(c, c0, c1);  // padded columns reuse the nearest real one
      double ylo = std::min(l.y, r.y), yhi = std::max(l.y, r.y);
      if (l.x < r.x) {  // the segment's y over column cc
        double xa = std::max(l.x, x0_ + cc * cw_), xb = std::min(r.x, x0_ + (cc + 1) * cw_);
        double slope = (r.y - l.y) / (r.x - l.x);
        double ya = l.y + (xa - l.x) * slope, yb = l.y + (xb - l.x) * slope;
        ylo = std::max(ylo, std::min(ya, yb)), yhi = std::min(yhi, std::max(ya, yb));
        if (ylo > yhi) std::swap(ylo, yhi);
      }
      std::int32_t r0 = std::max(row(ylo) - pad, 0), r1 = std::min(row(yhi) + pad, ny_ - 1);
      for (std::int32_t rr = r0; rr <= r1; ++rr) f(rr * nx_ + c);
    }
  }

 private:
  std::int32_t col(double x) const {
    return static_cast<std::int32_t>(std::clamp(std::floor((x - x0_) / cw_), 0.0, nx_ - 1.0));
  }
  std::int32_t row(double y) const {
    return static_cast<std::int32_t>(std::clamp(std::floor((y - y0_) / ch_), 0.0, ny_ - 1.0));
  }
  double x0_, y0_, cw_, ch_;
  std::int32_t nx_, ny_;
};

// The ends(S) bookkeeping of a vertex on one axis: its inserted edges cross gaps [lo, rank) to
// the left and [rank, hi) to the right (together, as scoring reads all three).
struct Reach {
  std::int32_t rank, lo, hi;
};

// Candidates are handled by their position in (exact length, index) order, the tie-break of the
// greedy, which also keeps each level's sweep sequential in memory.
class Greedy {
 public:
  Greedy(const Point* points, std::size_t n, const std::int32_t* edges, std::size_t m,
         const std::int32_t* base_v, const std::int32_t* base_h, Progress& progress)
      : p_(points), n_(n), m_(m), progress_(progress),
        axis_{stab_axis(points, n, 0), stab_axis(points, n, 1)},
        base_{RangeAddMax(bases(axis_[0], base_v, n)), RangeAddMax(bases(axis_[1], base_h, n))},
        ends_{RangeAddMax(std::vector<std::int32_t>(axis_[0].stabs(), 0)),
              RangeAddMax(std::vector<std::int32_t>(axis_[1].stabs(), 0))},
        grid_(points, n, n) {
    for (int a = 0; a < 2; ++a) {
      reach_[a].resize(n);
      for (std::size_t v = 0; v < n; ++v) {
        std::int32_t r = axis_[a].rank[v];
        reach_[a][v] = {r, r, r};
      }
    }
    sort_candidates(edges);
    index_points();
    index_candidates();
  }

  std::vector<std::int32_t> run(StabbingGreedyStats* stats) {
    // Buckets by score of candidate positions. Re-scored candidates only move to higher buckets,
    // so a bucket is complete when its level starts: sorted once, then swept in order. This is
    // the lazy greedy with a bucketed priority queue.
    std::vector<std::vector<std::uint32_t>> bucket;
    auto put = [&](std::int32_t score, std::size_t pos) {
      if (static_cast<std::size_t>(score) >= bucket.size()) bucket.resize(score + 1);
      bucket[score].push_back(static_cast<std::uint32_t>(pos));
    };
    for (std::size_t i = 0; i < m_; ++i) {
      progress_.tick(0.05);
      put(score(i), i);
    }
    std::vector<std::int32_t> inserted;
    std::vector<std::uint32_t> level_items;
    std::size_t swept = 0;
    for (std::size_t level = 0; level < bucket.size(); ++level) {
      level_items.swap(bucket[level]);
      std::sort(level_items.begin(), level_items.end());
      for (std::uint32_t pos : level_items) {
        ++swept;  // each candidate is swept about once per level it waits: a rough fraction
        progress_.tick(0.05 + 0.75 * static_cast<double>(swept) / static_cast<double>(swept + m_));
        if (dead_[pos]) continue;
        std::int32_t now = score(pos, static_cast<std::int32_t>(level));
        if (static_cast<std::size_t>(now) > level) {
          ++rescored_;
          put(now, pos);
          continue;
        }
        std::int32_t a = cand_[2 * pos], b = cand_[2 * pos + 1];
        if (through_point(a, b)) {
          ++through_point_;
          continue;
        }
        insert(pos);
        inserted.push_back(a);
        inserted.push_back(b);
      }
      level_items.clear();
      std::vector<std::uint32_t>().swap(bucket[level]);
    }
    if (stats) {
      stats->rescored = rescored_, stats->crossing = crossing_, stats->through_point = through_point_;
      stats->lower_bound = 0;
      for (int x = 0; x < 2; ++x)
        stats->lower_bound = std::max({stats->lower_bound, base_[x].max(), ends_[x].max() - 1});
    }
    return inserted;
  }

 private:
  // Scores index the buckets, so the bounds must be plausible loads: a stab crosses fewer than
  // the 3n edges of a triangulation.
  static std::vector<std::int32_t> bases(const StabAxis& axis, const std::int32_t* base,
                                         std::size_t n) {
    std::vector<std::int32_t> v(base, base + axis.stabs());
    for (std::int32_t b : v)
      require(b >= 0 && static_cast<std::size_t>(b) <= 3 * n, "base bounds must be in 0..3n");
    return v;
  }

  // cand_: the candidates by exact length, then index; static_base_: max base(S) over each
  // candidate's stabs (fixed, so computed once).
  void sort_candidates(const std::int32_t* edges) {
    std::vector<double> length2(m_);
    for (std::size_t e = 0; e < m_; ++e) {
      progress_.tick(0.0);
      std::int32_t a = edges[2 * e], b = edges[2 * e + 1];
      require(a >= 0 && b >= 0 && static_cast<std::size_t>(a) < n_ &&
                  static_cast<std::size_t>(b) < n_ && a != b,
              "candidate edge " + std::to_string(e) + " has bad endpoints");
      double dx = p_[a].x - p_[b].x, dy = p_[a].y - p_[b].y;
      length2[e] = dx * dx + dy * dy;
    }
    std::vector<std::int32_t> order(m_);
    std::iota(order.begin(), order.end(), 0);
    progress_.tick(0.0);
    std::sort(order.begin(), order.end(), [&](std::int32_t e, std::int32_t f) {
      const std::int32_t *u = edges + 2 * e, *w = edges + 2 * f;
      if (shorter(p_[u[0]], p_[u[1]], length2[e], p_[w[0]], p_[w[1]], length2[f])) return true;
      if (shorter(p_[w[0]], p_[w[1]], length2[f], p_[u[0]], p_[u[1]], length2[e])) return false;
      return e < f;
    });
    cand_.resize(2 * m_);
    static_base_.resize(m_);
    for (std::size_t i = 0; i < m_; ++i) {
      std::int32_t a = edges[2 * order[i]], b = edges[2 * order[i] + 1];
      cand_[2 * i] = a, cand_[2 * i + 1] = b;
      std::int32_t best = 0;
      for (int x = 0; x < 2; ++x) {
        std::int32_t lo, hi;
        axis_[x].crossed(a, b, lo, hi);
        best = std::max(best, base_[x].max(lo, hi));
      }
      static_base_[i] = best;
    }
    dead_.assign(m_, 0);
    mark_.assign(m_, 0);
  }

  // The pieces of ab's gap range on one axis with a constant number (0..2) of new endpoints:
  // the left end u gains S in [reach_hi(u), hi), the right end w in [lo, reach_lo(w)).
  template <class F>
  void pieces(int x, std::int32_t a, std::int32_t b, F&& f) const {
    const Reach &ra = reach_[x][a], &rb = reach_[x][b];
    if (ra.rank == rb.rank) return;
    const Reach &u = ra.rank < rb.rank ? ra : rb, &w = ra.rank < rb.rank ? rb : ra;
    std::int32_t lo = u.rank, hi = w.rank;
    std::int32_t p = std::clamp(u.hi, lo, hi), q = std::clamp(w.lo, lo, hi);
    std::int32_t cut[4] = {lo, std::min(p, q), std::max(p, q), hi};
    for (int i = 0; i < 3; ++i)
      if (cut[i] < cut[i + 1]) f(cut[i], cut[i + 1], int(cut[i] >= p) + int(cut[i] < q));
  }

  // Max over the stabs candidate `pos` crosses of LB(S) = max(base(S), ends(S) - 1) after
  // inserting it; or, as soon as a piece exceeds `stop`, that piece's value (a lower bound of
  // the score above `stop`: keys of the lazy queue only need to be lower bounds).
  // Pieces that gain more endpoints go first: they are the likeliest to exceed.
  std::int32_t score(std::size_t pos, std::int32_t stop = std::numeric_limits<std::int32_t>::max()) const {
    std::int32_t a = cand_[2 * pos], b = cand_[2 * pos + 1], best = static_base_[pos];
    struct Piece {
      std::int32_t lo, hi;
      int axis, gained;
    } piece[6];
    int count = 0;
    for (int x = 0; x < 2; ++x)
      pieces(x, a, b, [&](std::int32_t lo, std::int32_t hi, int gained) {
        piece[count++] = {lo, hi, x, gained};
      });
    for (int gained = 2; gained >= 0; --gained)
      for (int i = 0; i < count && best <= stop; ++i)
        if (piece[i].gained == gained)
          best = std::max(best, ends_[piece[i].axis].max(piece[i].lo, piece[i].hi) + gained - 1);
    return best;
  }

  // Inserts candidate `pos` into E': ends(S) and the reaches, then every live candidate it
  // crosses dies.
  void insert(std::size_t pos) {
    std::int32_t a = cand_[2 * pos], b = cand_[2 * pos + 1];
    for (int x = 0; x < 2; ++x) {
      pieces(x, a, b, [&](std::int32_t lo, std::int32_t hi, int gained) {
        if (gained) ends_[x].add(lo, hi, gained);
      });
      Reach &ra = reach_[x][a], &rb = reach_[x][b];
      Reach &u = ra.rank < rb.rank ? ra : rb, &w = ra.rank < rb.rank ? rb : ra;
      u.hi = std::max(u.hi, w.rank);
      w.lo = std::min(w.lo, u.rank);
    }
    dead_[pos] = 1;
    kill_crossed(a, b);
  }

  // Points by grid cell (CSR).
  void index_points() {
    start_.assign(grid_.size() + 1, 0);
    for (std::size_t i = 0; i < n_; ++i) ++start_[grid_.cell(p_[i]) + 1];
    for (std::size_t c = 0; c < grid_.size(); ++c) start_[c + 1] += start_[c];
    in_cell_.resize(n_);
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n_; ++i) in_cell_[fill[grid_.cell(p_[i])]++] = static_cast<std::int32_t>(i);
  }

  // Candidates by the grid cells they pass (CSR; queries pad by one cell).
  void index_candidates() {
    cand_start_.assign(grid_.size() + 1, 0);
    for (std::size_t i = 0; i < m_; ++i) {
      progress_.tick(0.0);
      grid_.cells(p_[cand_[2 * i]], p_[cand_[2 * i + 1]], 0, [&](std::int32_t c) { ++cand_start_[c + 1]; });
    }
    for (std::size_t c = 0; c < grid_.size(); ++c) cand_start_[c + 1] += cand_start_[c];
    cand_in_cell_.resize(cand_start_.back());
    std::vector<std::size_t> fill(cand_start_.begin(), cand_start_.end() - 1);
    for (std::size_t i = 0; i < m_; ++i)
      grid_.cells(p_[cand_[2 * i]], p_[cand_[2 * i + 1]], 0,
                  [&](std::int32_t c) { cand_in_cell_[fill[c]++] = static_cast<std::uint32_t>(i); });
  }

  bool through_point(std::int32_t a, std::int32_t b) const {
    bool hit = false;
    grid_.cells(p_[a], p_[b], 1, [&](std::int32_t c) {
      for (std::int32_t i = start_[c]; i < start_[c + 1] && !hit; ++i) {
        std::int32_t v = in_cell_[i];
        hit = v != a && v != b && orient_filtered(p_[a], p_[b], p_[v]) == 0 &&
              strictly_between(p_[a], p_[b], p_[v]);
      }
    });
    return hit;
  }

  // Marks dead every live candidate that crosses the inserted edge ab properly or is ab itself
  // (E' only grows, so they can never be inserted). Collinear overlaps need no test: one segment
  // would pass through an endpoint of the other (an input point), and such candidates are never
  // inserted; segments sharing one endpoint cannot cross properly.
  void kill_crossed(std::int32_t a, std::int32_t b) {
    if (++stamp_ == 0) std::fill(mark_.begin(), mark_.end(), 0), stamp_ = 1;
    const Point &pa = p_[a], &pb = p_[b];
    grid_.cells(pa, pb, 1, [&](std::int32_t c) {
      for (std::size_t i = cand_start_[c]; i < cand_start_[c + 1]; ++i) {
        std::uint32_t pos = cand_in_cell_[i];
        if (dead_[pos] || mark_[pos] == stamp_) continue;
        mark_[pos] = stamp_;
        std::int32_t u = cand_[2 * pos], w = cand_[2 * pos + 1];
        bool shared_a = u == a || w == a, shared_b = u == b || w == b;
        bool crossed;
        if (shared_a || shared_b) {
          crossed = shared_a && shared_b;
        } else {
          const Point &pu = p_[u], &pw = p_[w];
          crossed = orient_filtered(pa, pb, pu) * orient_filtered(pa, pb, pw) < 0 &&
                    orient_filtered(pu, pw, pa) * orient_filtered(pu, pw, pb) < 0;
        }
        if (crossed) dead_[pos] = 1, ++crossing_;
      }
    });
  }

  const Point* p_;
  std::size_t n_, m_;
  Progress& progress_;
  StabAxis axis_[2];
  RangeAddMax base_[2], ends_[2];
  std::vector<Reach> reach_[2];                    // per axis, per vertex
  Grid grid_;
  std::vector<std::int32_t> cand_;                 // candidate endpoints by position
  std::vector<std::int32_t> static_base_;          // per position: max base(S) over its stabs
  std::vector<std::uint8_t> dead_;                 // per position: crosses E' or is in it
  std::vector<std::uint32_t> mark_;                // per position: visit stamp
  std::uint32_t stamp_ = 0;
  std::vector<std::int32_t> start_, in_cell_;      // points by cell
  std::vector<std::size_t> cand_start_;            // candidates by cell
  std::vector<std::uint32_t> cand_in_cell_;
  std::size_t rescored_ = 0, crossing_ = 0, through_point_ = 0;
};

// Completes the non-crossing edges to the constrained Delaunay triangulation of all points and
// returns it in the flat format (CGAL faces are counter-clockwise).
Triangulation complete(const Point* points, std::size_t n, const std::vector<std::int32_t>& edges,
                       Progress& progress) {
  using K = detail::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::int32_t, K>;
  using Fb = CGAL::Triangulation_face_base_with_info_2<std::int32_t, K,
                                                       CGAL::Constrained_triangulation_face_base_2<K>>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
  std::vector<std::pair<K::Point_2, std::int32_t>> input(n);
  for (std::size_t i = 0; i < n; ++i) input[i] = {detail::cgal(points[i]), static_cast<std::int32_t>(i)};
  CDT cdt;
  cdt.insert(input.begin(), input.end());
  progress.report(0.85);
  std::vector<CDT::Vertex_handle> vertex(n);
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    vertex[v->info()] = v;
  for (std::size_t i = 0; i < edges.size(); i += 2) {
    progress.tick(0.85 + 0.1 * static_cast<double>(i) / static_cast<double>(edges.size()));
    cdt.insert_constraint(vertex[edges[i]], vertex[edges[i + 1]]);
  }
  if (cdt.number_of_vertices() != n || cdt.dimension() != 2)
    throw std::logic_error("stabbing_greedy: constrained triangulation lost points");
  Triangulation out;
  std::int32_t count = 0;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) f->info() = count++;
  out.triangles.resize(3 * static_cast<std::size_t>(count));
  out.halfedges.resize(out.triangles.size());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    std::int32_t t = f->info();
    for (int i = 0; i < 3; ++i) {
      out.triangles[3 * t + i] = f->vertex(i)->info();
      // Half-edge v_i -> v_{i+1} is the CGAL edge opposite v_{i+2}.
      auto g = f->neighbor((i + 2) % 3);
      out.halfedges[3 * t + i] =
          cdt.is_infinite(g) ? -1 : 3 * g->info() + (g->index(f) + 1) % 3;
    }
  }
  return out;
}

}  // namespace

Triangulation stabbing_greedy(const Point* points, std::size_t n,
                              const std::int32_t* candidate_edges, std::size_t m,
                              const std::int32_t* base_vertical,
                              const std::int32_t* base_horizontal, Progress& progress,
                              StabbingGreedyStats* stats) {
  require_distinct_spanning(points, n, "stabbing_greedy");
  require(m < (std::size_t{1} << 31), "too many candidate edges");
  Greedy greedy(points, n, candidate_edges, m, base_vertical, base_horizontal, progress);
  std::vector<std::int32_t> inserted = greedy.run(stats);
  Triangulation out = complete(points, n, inserted, progress);
  if (stats) stats->inserted = std::move(inserted);
  progress.report(1.0);
  return out;
}

}  // namespace optimaltin
