// LMT-skeleton: the triangle enumeration against the definition of empty triangles; the
// statuses against an oracle that enumerates every triangulation of small sets (random, exact
// grids, circle plus centre, collinear-heavy): every edge of every locally minimal triangulation
// (so of every MWT) stays non-Impossible, every Certain edge is in all of them, Certain edges do
// not cross, hull edges are Certain. On complete candidate graphs the enumerated triangles are
// exactly the empty ones, so LMT and LMT+ must equal brute-force fixed points. Larger random sets:
// Certain edges equal the brute-force uncrossed survivors, LMT+ keeps no more than LMT.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <bitset>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_faces.hpp"
#include "optimaltin/mwt_halfedges.hpp"
#include "optimaltin/mwt_lmt.hpp"

using namespace optimaltin;

namespace {

using Points = std::vector<Point>;

// LMT+ on or off (the tests of LMT+ itself run it whatever the faces are).
LmtPlus plus_mode(bool plus) { return plus ? LmtPlus::kAlways : LmtPlus::kNever; }

bool point_free(const Points& p, int a, int b) {
  for (int r = 0; r < static_cast<int>(p.size()); ++r)
    if (r != a && r != b && orient(p[a], p[b], p[r]) == 0 && strictly_between(p[a], p[b], p[r]))
      return false;
  return true;
}

std::vector<MwtEdge> all_pairs(const Points& p) {
  std::vector<MwtEdge> e;
  for (int a = 0; a < static_cast<int>(p.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(p.size()); ++b)
      if (point_free(p, a, b)) e.push_back({a, b});
  return e;
}

// Closed triangle a b c (ccw) holds no other point.
bool empty_triangle(const Points& p, int a, int b, int c) {
  if (orient(p[a], p[b], p[c]) <= 0) return false;
  for (int r = 0; r < static_cast<int>(p.size()); ++r)
    if (r != a && r != b && r != c && orient(p[a], p[b], p[r]) >= 0 &&
        orient(p[b], p[c], p[r]) >= 0 && orient(p[c], p[a], p[r]) >= 0)
      return false;
  return true;
}

bool cross(const Points& p, int a, int b, int c, int d) {
  if (a == c || a == d || b == c || b == d) return false;
  return orient(p[a], p[b], p[c]) * orient(p[a], p[b], p[d]) < 0 &&
         orient(p[c], p[d], p[a]) * orient(p[c], p[d], p[b]) < 0;
}

// Independent exact local minimality: diagonal a-b, apexes c and d on either side.
bool oracle_locally_minimal(const Points& p, int a, int b, int c, int d) {
  if (orient(p[c], p[d], p[a]) * orient(p[c], p[d], p[b]) >= 0) return true;
  detail::Kernel k;
  return k.compare_distance_2_object()(detail::cgal(p[a]), detail::cgal(p[b]),
                                       detail::cgal(p[c]), detail::cgal(p[d])) != CGAL::LARGER;
}

Points random_points(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points p(n);
  for (auto& q : p) q = {u(rng), u(rng)};
  return p;
}

Points grid(int w, int h) {
  Points p;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p.push_back({double(x), double(y)});
  return p;
}

// Distinct points drawn from a small integer grid: many collinear triples.
Points lattice_subset(std::mt19937_64& rng, int n, int side) {
  std::set<std::pair<int, int>> s;
  std::uniform_int_distribution<int> u(0, side - 1);
  while (static_cast<int>(s.size()) < n) s.insert({u(rng), u(rng)});
  Points p;
  for (auto [x, y] : s) p.push_back({double(x), double(y)});
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

Points circle_centre(int k) {
  Points p;
  for (int i = 0; i < k; ++i)
    p.push_back({std::cos(2 * M_PI * i / k) * 8, std::sin(2 * M_PI * i / k) * 8});
  p.push_back({0.01, -0.02});
  return p;
}

// ---------------------------------------------------------------------------------------------
// Oracle: every triangulation, built triangle by triangle on the left of an open edge.

struct Oracle {
  const Points& p;
  int n;
  std::vector<MwtEdge> edges;
  std::vector<std::vector<int>> id;  // id[a][b] or -1
  std::vector<std::vector<char>> filled, present;
  std::vector<std::vector<char>> crosses;  // by edge id
  std::bitset<256> lmt_union, lmt_inter, mwt_union, mwt_inter, current;
  std::vector<std::array<int, 3>> tris;
  double best = INFINITY;
  std::vector<std::pair<double, std::bitset<256>>> all_weights;
  long triangulations = 0, lmts = 0;

  explicit Oracle(const Points& pts) : p(pts), n(static_cast<int>(pts.size())) {
    edges = all_pairs(p);
    if (edges.size() > 256) throw std::runtime_error("oracle too big");
    id.assign(n, std::vector<int>(n, -1));
    for (std::size_t k = 0; k < edges.size(); ++k)
      id[edges[k].s][edges[k].t] = id[edges[k].t][edges[k].s] = static_cast<int>(k);
    crosses.assign(edges.size(), std::vector<char>(edges.size(), 0));
    for (std::size_t a = 0; a < edges.size(); ++a)
      for (std::size_t b = 0; b < edges.size(); ++b)
        crosses[a][b] = cross(p, edges[a].s, edges[a].t, edges[b].s, edges[b].t);
    filled.assign(n, std::vector<char>(n, 0));
    present.assign(n, std::vector<char>(n, 0));
    lmt_inter.set();
    mwt_inter.set();
    std::vector<std::int32_t> hull = hull_boundary(p.data(), p.size());
    for (std::size_t i = 0; i < hull.size(); ++i) {
      int a = hull[i], b = hull[(i + 1) % hull.size()];
      present[a][b] = present[b][a] = 1;
      filled[b][a] = 1;  // outside
      current.set(id[a][b]);
    }
    recurse();
    for (auto& [w, set] : all_weights)
      if (w <= best * (1 + 1e-12)) mwt_union |= set, mwt_inter &= set;
  }

  bool free_edge(int a, int b) const {  // a new edge crossing nothing present
    if (present[a][b]) return true;
    int e = id[a][b];
    if (e < 0) return false;
    for (std::size_t f = 0; f < edges.size(); ++f)
      if (current[f] && crosses[e][f]) return false;
    return true;
  }

  void complete() {
    ++triangulations;
    // Local minimality of every interior edge: apex on each side.
    std::vector<std::vector<int>> apex(n, std::vector<int>(n, -1));  // apex left of a->b
    for (auto& t : tris)
      for (int k = 0; k < 3; ++k) apex[t[k]][t[(k + 1) % 3]] = t[(k + 2) % 3];
    bool lmt = true;
    double w = 0;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (!current[e]) continue;
      int a = edges[e].s, b = edges[e].t;
      w += std::hypot(p[a].x - p[b].x, p[a].y - p[b].y);
      if (apex[a][b] >= 0 && apex[b][a] >= 0 &&
          !oracle_locally_minimal(p, a, b, apex[a][b], apex[b][a]))
        lmt = false;
    }
    if (lmt) ++lmts, lmt_union |= current, lmt_inter &= current;
    best = std::min(best, w);
    all_weights.push_back({w, current});
  }

  void recurse() {
    int a = -1, b = -1;
    for (std::size_t e = 0; e < edges.size() && a < 0; ++e) {
      if (!current[e]) continue;
      int s = edges[e].s, t = edges[e].t;
      if (!filled[s][t]) a = s, b = t;
      else if (!filled[t][s]) a = t, b = s;
    }
    if (a < 0) return complete();
    for (int c = 0; c < n; ++c) {
      if (c == a || c == b || filled[b][c] || filled[c][a]) continue;
      if (!empty_triangle(p, a, b, c) || !free_edge(b, c) || !free_edge(c, a)) continue;
      bool nbc = !present[b][c], nca = !present[c][a];
      if (nbc) present[b][c] = present[c][b] = 1, current.set(id[b][c]);
      if (nca) present[c][a] = present[a][c] = 1, current.set(id[c][a]);
      filled[a][b] = filled[b][c] = filled[c][a] = 1;
      tris.push_back({a, b, c});
      recurse();
      tris.pop_back();
      filled[a][b] = filled[b][c] = filled[c][a] = 0;
      if (nbc) present[b][c] = present[c][b] = 0, current.reset(id[b][c]);
      if (nca) present[c][a] = present[a][c] = 0, current.reset(id[c][a]);
    }
  }
};

// Status of edge (a, b) in the graph, or -1 if absent.
int status_of(const MwtGraph& g, int a, int b) {
  for (std::uint32_t h = g.begin(a); h < g.end(a); ++h)
    if (g.target[h] == b) return static_cast<int>(g.status[h]);
  return -1;
}

void check_structure(const MwtGraph& g, const Points& p, const std::string& what) {
  std::vector<std::pair<int, int>> certain;
  for (std::size_t v = 0; v < g.num_points; ++v)
    for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
      ASSERT_EQ(g.status[h], g.status[g.twin[h]]) << what << ": twins disagree";
      if (g.hull[h]) {
        ASSERT_EQ(g.status[h], EdgeStatus::Certain) << what << ": hull edge";
      }
      if (g.status[h] == EdgeStatus::Certain && static_cast<int>(v) < g.target[h])
        certain.push_back({static_cast<int>(v), g.target[h]});
    }
  for (std::size_t i = 0; i < certain.size(); ++i)
    for (std::size_t j = i + 1; j < certain.size(); ++j)
      ASSERT_FALSE(cross(p, certain[i].first, certain[i].second, certain[j].first,
                         certain[j].second))
          << what << ": certain edges cross";
}

void check_against_oracle(const Points& p, const std::string& what) {
  Oracle oracle(p);
  ASSERT_GT(oracle.lmts, 0) << what;
  for (bool plus : {false, true}) {
    MwtGraph g = build_halfedges(p.data(), p.size(), all_pairs(p));
    lmt_skeleton(g, p.data(), plus_mode(plus));
    std::string tag = what + (plus ? " LMT+" : " LMT");
    check_structure(g, p, tag);
    for (std::size_t e = 0; e < oracle.edges.size(); ++e) {
      int a = oracle.edges[e].s, b = oracle.edges[e].t;
      int st = status_of(g, a, b);
      ASSERT_GE(st, 0);
      if (oracle.lmt_union[e]) {
        EXPECT_NE(st, 0) << tag << ": edge of a locally minimal triangulation impossible " << a
                         << "-" << b;
      }
      if (oracle.mwt_union[e]) {
        EXPECT_NE(st, 0) << tag << ": MWT edge impossible " << a << "-" << b;
      }
      if (st == 2) {
        EXPECT_TRUE(oracle.lmt_inter[e]) << tag << ": certain edge not in every LMT " << a << "-"
                                         << b;
        EXPECT_TRUE(oracle.mwt_inter[e]) << tag << ": certain edge not in every MWT " << a << "-"
                                         << b;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Brute-force fixed points on a complete candidate graph (all point-free segments).

struct Brute {
  const Points& p;
  int n;
  std::vector<std::vector<char>> alive, hull;
  std::vector<std::vector<int>> left;  // left[a*n+b]: apexes of empty triangles left of a->b

  explicit Brute(const Points& pts) : p(pts), n(static_cast<int>(pts.size())) {
    alive.assign(n, std::vector<char>(n, 0));
    hull.assign(n, std::vector<char>(n, 0));
    for (auto e : all_pairs(p)) alive[e.s][e.t] = alive[e.t][e.s] = 1;
    std::vector<std::int32_t> hb = hull_boundary(p.data(), p.size());
    for (std::size_t i = 0; i < hb.size(); ++i) {
      int a = hb[i], b = hb[(i + 1) % hb.size()];
      hull[a][b] = hull[b][a] = 1;
    }
    left.resize(n * n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        if (a != b && alive[a][b])
          for (int c = 0; c < n; ++c)
            if (c != a && c != b && empty_triangle(p, a, b, c)) left[a * n + b].push_back(c);
  }

  bool tri_ok(int a, int b, int c) const { return alive[a][c] && alive[b][c]; }

  // Side edge x->y with apex c on its right: hull, or a certificate using that triangle.
  bool supported(int x, int y, int c) const {
    if (hull[x][y]) return true;
    for (int z : left[x * n + y])
      if (tri_ok(x, y, z) && oracle_locally_minimal(p, x, y, z, c)) return true;
    return false;
  }

  bool certificate(int s, int t, bool plus) const {
    for (int u : left[s * n + t]) {
      if (!tri_ok(s, t, u)) continue;
      for (int w : left[t * n + s]) {
        if (!tri_ok(s, t, w) || !oracle_locally_minimal(p, s, t, u, w)) continue;
        if (!plus || (supported(s, u, t) && supported(u, t, s) && supported(w, s, t) &&
                      supported(t, w, s)))
          return true;
      }
    }
    return false;
  }

  void fixpoint(bool plus) {
    for (bool changed = true; changed;) {
      changed = false;
      for (int s = 0; s < n; ++s)
        for (int t = s + 1; t < n; ++t)
          if (alive[s][t] && !hull[s][t] && !certificate(s, t, plus))
            alive[s][t] = alive[t][s] = 0, changed = true;
    }
  }
};

// remembered: LMT+'s resumed side-edge searches for lists from this length (0: all of them;
// the default leaves these small sets to fresh searches).
void check_fixpoint(const Points& p, const std::string& what, bool plus,
                    std::uint32_t remembered = 128) {
  Brute brute(p);
  brute.fixpoint(false);
  if (plus) brute.fixpoint(true);
  MwtGraph g = build_halfedges(p.data(), p.size(), all_pairs(p));
  LmtStats st = lmt_skeleton(g, p.data(), plus_mode(plus), nullptr, 1, remembered);
  std::size_t alive = 0;
  for (std::size_t v = 0; v < g.num_points; ++v)
    for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
      int a = static_cast<int>(v), b = g.target[h];
      ASSERT_EQ(g.status[h] != EdgeStatus::Impossible, bool(brute.alive[a][b]))
          << what << (plus ? " LMT+" : " LMT") << " edge " << a << "-" << b;
      if (a < b && brute.alive[a][b]) ++alive;
      // Certain iff alive and crossed by no alive edge.
      if (g.status[h] != EdgeStatus::Impossible) {
        bool crossed = false;
        for (int c = 0; c < brute.n && !crossed; ++c)
          for (int d = c + 1; d < brute.n && !crossed; ++d)
            crossed = brute.alive[c][d] && cross(p, a, b, c, d);
        ASSERT_EQ(g.status[h] == EdgeStatus::Certain, !crossed) << what << " " << a << "-" << b;
      }
    }
  std::size_t kept = plus ? st.possible_plus + st.certain_plus : st.possible_lmt + st.certain_lmt;
  EXPECT_EQ(kept, alive) << what;
}

// Fixed point on any candidate graph, with the enumeration the implementation uses: every
// surviving edge has a certificate (LMT+ certificate with `plus`) over non-Impossible edges,
// every Impossible edge has none (statuses only decrease, so none at the end either).
void check_own_fixpoint(const MwtGraph& g, const Points& p, bool plus, const std::string& what) {
  std::vector<std::vector<std::int32_t>> apexes = lmt_left_apexes(g, p.data());
  auto half = [&](int a, int b) -> std::int64_t {
    for (std::uint32_t h = g.begin(a); h < g.end(a); ++h)
      if (g.target[h] == b) return h;
    return -1;
  };
  auto alive = [&](int a, int b) {
    std::int64_t h = half(a, b);
    return h >= 0 && g.status[h] != EdgeStatus::Impossible;
  };
  auto supported = [&](int x, int y, int c) {
    std::int64_t h = half(x, y);
    if (g.hull[h] || g.hull[g.twin[h]]) return true;
    for (int z : apexes[h])
      if (alive(x, z) && alive(y, z) && oracle_locally_minimal(p, x, y, z, c)) return true;
    return false;
  };
  for (std::size_t v = 0; v < g.num_points; ++v)
    for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
      int s = static_cast<int>(v), t = g.target[h];
      if (s > t || g.hull[h] || g.hull[g.twin[h]]) continue;
      bool cert = false;
      for (int u : apexes[h]) {
        if (cert || !alive(s, u) || !alive(t, u)) continue;
        for (int w : apexes[g.twin[h]]) {
          if (!alive(s, w) || !alive(t, w) || !oracle_locally_minimal(p, s, t, u, w)) continue;
          if (!plus || (supported(s, u, t) && supported(u, t, s) && supported(w, s, t) &&
                        supported(t, w, s))) {
            cert = true;
            break;
          }
        }
      }
      ASSERT_EQ(cert, g.status[h] != EdgeStatus::Impossible)
          << what << (plus ? " LMT+" : " LMT") << " edge " << s << "-" << t;
    }
}

// ---------------------------------------------------------------------------------------------

TEST(MwtLmt, EnumerationIsExactlyEmptyTrianglesOnCompleteGraphs) {
  std::mt19937_64 rng(11);
  std::vector<Points> sets = {grid(4, 4), grid(3, 5), circle_centre(9)};
  for (int k = 0; k < 20; ++k) sets.push_back(random_points(rng, 8 + k));
  for (int k = 0; k < 10; ++k) sets.push_back(lattice_subset(rng, 10 + k, 5));
  for (const Points& p : sets) {
    MwtGraph g = build_halfedges(p.data(), p.size(), all_pairs(p));
    std::vector<std::vector<std::int32_t>> apexes = lmt_left_apexes(g, p.data());
    for (std::size_t v = 0; v < g.num_points; ++v)
      for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
        const std::vector<std::int32_t>& got = apexes[h];
        std::set<std::int32_t> gs(got.begin(), got.end()), want;
        ASSERT_EQ(gs.size(), got.size()) << "apex reported twice";
        for (int c = 0; c < static_cast<int>(p.size()); ++c)
          if (c != static_cast<int>(v) && c != g.target[h] &&
              empty_triangle(p, static_cast<int>(v), g.target[h], c))
            want.insert(c);
        ASSERT_EQ(gs, want) << "n " << p.size() << " edge " << v << "-" << g.target[h];
      }
  }
}

TEST(MwtLmt, EnumerationFindsEveryEmptyTriangleOfSparseGraphs) {
  std::mt19937_64 rng(12);
  for (int round = 0; round < 60; ++round) {
    Points p = round % 3 == 0 ? lattice_subset(rng, 14, 6) : random_points(rng, 16);
    std::vector<MwtEdge> all = all_pairs(p), keep;
    std::vector<std::int32_t> hb = hull_boundary(p.data(), p.size());
    std::set<std::pair<int, int>> hull;
    for (std::size_t i = 0; i < hb.size(); ++i) {
      int a = hb[i], b = hb[(i + 1) % hb.size()];
      hull.insert({std::min(a, b), std::max(a, b)});
    }
    std::bernoulli_distribution coin(round % 2 ? 0.3 : 0.6);
    for (auto e : all)
      if (hull.count({e.s, e.t}) || coin(rng)) keep.push_back(e);
    MwtGraph g = build_halfedges(p.data(), p.size(), keep);
    std::set<std::pair<int, int>> has;
    for (auto e : keep) has.insert({e.s, e.t}), has.insert({e.t, e.s});
    std::vector<std::vector<std::int32_t>> apexes = lmt_left_apexes(g, p.data());
    for (std::size_t v = 0; v < g.num_points; ++v)
      for (std::uint32_t h = g.begin(v); h < g.end(v); ++h) {
        int s = static_cast<int>(v), t = g.target[h];
        const std::vector<std::int32_t>& got = apexes[h];
        std::set<std::int32_t> gs(got.begin(), got.end());
        for (std::int32_t u : got) {
          ASSERT_TRUE(has.count({s, u}) && has.count({t, u})) << "apex not a common neighbour";
          ASSERT_GT(orient(p[s], p[t], p[u]), 0) << "apex not on the left";
        }
        for (int c = 0; c < static_cast<int>(p.size()); ++c)
          if (has.count({s, c}) && has.count({t, c}) && empty_triangle(p, s, t, c)) {
            ASSERT_TRUE(gs.count(c)) << "missed empty triangle " << s << " " << t << " " << c;
          }
      }
  }
}

TEST(MwtLmt, OracleGridsCircleCollinear) {
  check_against_oracle(grid(3, 3), "grid 3x3");
  check_against_oracle(grid(3, 4), "grid 3x4");
  check_against_oracle(grid(3, 5), "grid 3x5");
  check_against_oracle(grid(4, 4), "grid 4x4");
  check_against_oracle(circle_centre(8), "circle 8 + centre");
  check_against_oracle(circle_centre(11), "circle 11 + centre");
  Points col = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {0, 1}, {2, 2}, {4, 1}, {2, 1}, {1, 3}};
  check_against_oracle(col, "collinear row");
  std::mt19937_64 rng(5);
  for (int k = 0; k < 25; ++k)
    check_against_oracle(lattice_subset(rng, 7 + k % 5, 4 + k % 3),
                         "lattice subset " + std::to_string(k));
}

TEST(MwtLmt, OracleRandomSmallSets) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 80; ++k)
    check_against_oracle(random_points(rng, 5 + k % 7), "random " + std::to_string(k));
}

TEST(MwtLmt, OracleTieHeavySets) {
  // Near-regular polygons with a centre and axis-aligned structures: many equal lengths.
  check_against_oracle({{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}}, "square + centre");
  check_against_oracle({{0, 0}, {2, 0}, {4, 0}, {1, 2}, {3, 2}, {2, 4}, {2, 1}}, "triangle grid");
  check_against_oracle({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {2, 0}, {2, 1}, {3, 0}, {3, 1}},
                       "strip of squares");
}

TEST(MwtLmt, CompleteGraphsEqualBruteForceFixpoints) {
  std::mt19937_64 rng(21);
  for (int k = 0; k < 12; ++k)
    check_fixpoint(random_points(rng, 18 + 2 * k), "random " + std::to_string(k), false);
  for (int k = 0; k < 8; ++k)
    check_fixpoint(lattice_subset(rng, 18 + k, 6), "lattice " + std::to_string(k), false);
  check_fixpoint(grid(5, 5), "grid 5x5", false);
  check_fixpoint(circle_centre(16), "circle 16", false);
  for (int k = 0; k < 10; ++k)
    check_fixpoint(random_points(rng, 14 + k), "random+ " + std::to_string(k), true);
  for (int k = 0; k < 5; ++k)
    check_fixpoint(lattice_subset(rng, 14 + k, 5), "lattice+ " + std::to_string(k), true);
  for (int k = 0; k < 6; ++k)
    check_fixpoint(random_points(rng, 30 + 2 * k), "random+ " + std::to_string(k), true);
  check_fixpoint(grid(4, 5), "grid+ 4x5", true);
  check_fixpoint(circle_centre(12), "circle+ 12", true);
  // Every side-edge search remembered and resumed: the same fixpoint.
  for (int k = 0; k < 10; ++k)
    check_fixpoint(random_points(rng, 14 + 2 * k), "random+ resumed " + std::to_string(k), true, 0);
  for (int k = 0; k < 4; ++k)
    check_fixpoint(lattice_subset(rng, 14 + k, 5), "lattice+ resumed " + std::to_string(k), true, 0);
  check_fixpoint(grid(4, 5), "grid+ 4x5 resumed", true, 0);
  check_fixpoint(circle_centre(12), "circle+ 12 resumed", true, 0);
}

// Candidate edges for larger sets: the diamond-test edges (a superset of the MWT edges; a
// truncated set such as "all pairs closer than r" is not, and the LMT loop then legitimately
// removes nearly everything). Reorders the points into Hilbert order as the filter expects.
std::vector<MwtEdge> diamond_candidates(Points& p) {
  std::vector<std::int32_t> order = hilbert_order(p.data(), p.size());
  Points q(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) q[i] = p[order[i]];
  p = q;
  return diamond_edges(p.data(), p.size());
}

TEST(MwtLmt, LargerRandomSets) {
  std::mt19937_64 rng(31);
  // -1500: clustered; -1: a lattice subset (ties everywhere, where LMT+ removes the most);
  // -2: rows of integer points at uneven spacing (drilling-plan-like, as TSPLIB's pla*).
  for (int n : {100, 300, 1000, 2000, -1500, -1, -2}) {
    Points p;
    if (n > 0) {
      p = random_points(rng, n);
    } else if (n == -1) {
      p = lattice_subset(rng, 1500, 50);
      n = static_cast<int>(p.size());
    } else if (n == -2) {
      std::uniform_int_distribution<int> gap(1, 4);
      for (int row = 0; row < 30; ++row)
        for (int x = 0; x < 120; x += gap(rng)) p.push_back({double(x), double(3 * row)});
      n = static_cast<int>(p.size());
    } else {  // clustered: 6 tight normal clusters in the unit square
      n = -n;
      std::normal_distribution<double> gauss(0.0, 0.01);
      Points centre = random_points(rng, 6);
      for (int k = 0; k < n; ++k) {
        const Point& c = centre[k % 6];
        p.push_back({c.x + gauss(rng), c.y + gauss(rng)});
      }
    }
    std::vector<MwtEdge> cand = diamond_candidates(p);
    MwtGraph g1 = build_halfedges(p.data(), p.size(), cand);
    MwtGraph g2 = g1, g3 = g1;
    LmtStats s1 = lmt_skeleton(g1, p.data(), LmtPlus::kNever);
    LmtStats s2 = lmt_skeleton(g2, p.data(), LmtPlus::kAlways);
    lmt_skeleton(g3, p.data(), LmtPlus::kAlways, nullptr, 1, 0);  // every side-edge search resumed
    std::string what = "n " + std::to_string(n);
    ASSERT_EQ(g2.status, g3.status) << what << ": resumed side-edge searches changed LMT+";
    check_structure(g1, p, what);
    check_structure(g2, p, what + " LMT+");
    check_own_fixpoint(g1, p, false, what);
    check_own_fixpoint(g2, p, true, what);
    EXPECT_EQ(s1.possible_lmt, s2.possible_lmt) << what;
    EXPECT_EQ(s1.certain_lmt, s2.certain_lmt) << what;
    EXPECT_LE(s2.possible_plus, s2.possible_lmt) << what;
    EXPECT_GE(s2.certain_plus, s2.certain_lmt) << what;
    EXPECT_GT(s1.certain_lmt, 2u * n) << what;  // most of the 3n - h - 3 MWT edges
    // LMT+ only removes: its non-Impossible edges are a subset; Certain edges are exactly the
    // uncrossed non-Impossible ones (brute force over the survivors).
    for (const MwtGraph* g : {&g1, &g2}) {
      std::vector<std::pair<int, int>> alive;
      for (std::size_t v = 0; v < g->num_points; ++v)
        for (std::uint32_t h = g->begin(v); h < g->end(v); ++h)
          if (static_cast<int>(v) < g->target[h] && g->status[h] != EdgeStatus::Impossible)
            alive.push_back({static_cast<int>(v), g->target[h]});
      std::vector<char> crossed(alive.size(), 0);
      for (std::size_t i = 0; i < alive.size(); ++i)
        for (std::size_t j = i + 1; j < alive.size(); ++j)
          if (cross(p, alive[i].first, alive[i].second, alive[j].first, alive[j].second))
            crossed[i] = crossed[j] = 1;
      for (std::size_t i = 0; i < alive.size(); ++i)
        ASSERT_EQ(status_of(*g, alive[i].first, alive[i].second) == 2, !crossed[i]) << what;
    }
    for (std::size_t h = 0; h < g1.num_halfedges(); ++h)
      if (g1.status[h] == EdgeStatus::Impossible) {
        ASSERT_EQ(g2.status[h], EdgeStatus::Impossible) << what << ": LMT+ revived an edge";
      }
  }
}

// The parallel loops (Haas §4.4), plain and LMT+, must give exactly the sequential statuses, for
// any number of threads (the fixed points do not depend on the processing order). Inputs:
// uniform, clustered, grid (collinear, ties), points on a circle (about half the edges cross the
// top cut) and a lattice subset.
TEST(MwtLmt, ParallelLoopGivesSequentialStatuses) {
  std::mt19937_64 rng(51);
  struct Case {
    std::string name;
    Points p;
    bool plus;
  };
  std::vector<Case> cases;
  for (int n : {1000, 10000, 100000}) cases.push_back({"uniform " + std::to_string(n),
                                                      random_points(rng, n), n <= 10000});
  {
    std::normal_distribution<double> gauss(0.0, 0.004);
    Points centre = random_points(rng, 20), p;
    for (int k = 0; k < 20000; ++k) {
      const Point& c = centre[k % 20];
      p.push_back({c.x + gauss(rng), c.y + gauss(rng)});
    }
    cases.push_back({"clustered 20000", p, true});
  }
  cases.push_back({"grid 100x100", grid(100, 100), true});
  cases.push_back({"grid 37x29", grid(37, 29), true});
  {
    Points p;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 500; ++k) {
      double a = 2 * M_PI * u(rng), r = 1 + 1e-3 * u(rng);
      p.push_back({r * std::cos(a), r * std::sin(a)});
    }
    for (int k = 0; k < 10; ++k) p.push_back({0.5 * u(rng) - 0.25, 0.5 * u(rng) - 0.25});
    cases.push_back({"circle-ish 510", p, false});  // the loop is slow here (large degrees)
  }
  cases.push_back({"lattice 3000", lattice_subset(rng, 3000, 80), true});
  for (Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<MwtEdge> cand = diamond_candidates(c.p);
    const MwtGraph g0 = build_halfedges(c.p.data(), c.p.size(), cand);
    for (bool plus : {false, true}) {
      if (plus && !c.plus) continue;
      MwtGraph ref = g0;
      LmtStats s1 = lmt_skeleton(ref, c.p.data(), plus_mode(plus), nullptr, 1);
      EXPECT_EQ(s1.loop_root_edges, 0u);
      for (unsigned threads : {2u, 3u, 8u}) {
        std::string what = c.name + (plus ? " LMT+" : " LMT") + " threads " +
                           std::to_string(threads);
        MwtGraph g = g0;
        LmtStats s = lmt_skeleton(g, c.p.data(), plus_mode(plus), nullptr, threads);
        EXPECT_GT(s.loop_root_edges, 0u) << what << ": the parallel loop did not run";
        if (plus) EXPECT_GT(s.plus_root_edges, 0u) << what << ": LMT+ did not run in parallel";
        ASSERT_TRUE(g.status == ref.status) << what;
        EXPECT_EQ(s.possible_lmt, s1.possible_lmt) << what;
        EXPECT_EQ(s.certain_lmt, s1.certain_lmt) << what;
        EXPECT_EQ(s.possible_plus, s1.possible_plus) << what;
        EXPECT_EQ(s.certain_plus, s1.certain_plus) << what;
      }
    }
  }
  // Small inputs fall back to the sequential loop (fewer than 64 points per thread).
  Points small = random_points(rng, 100);
  std::vector<MwtEdge> cand = diamond_candidates(small);
  MwtGraph a = build_halfedges(small.data(), small.size(), cand), b = a;
  lmt_skeleton(a, small.data(), LmtPlus::kAlways, nullptr, 1);
  EXPECT_EQ(lmt_skeleton(b, small.data(), LmtPlus::kAlways, nullptr, 8).loop_root_edges, 0u);
  EXPECT_TRUE(a.status == b.status);
}

// By default LMT+ runs only when the plain skeleton leaves a face that is not simple, and then
// gives LMT+'s statuses; otherwise the plain ones. every_face_simple must agree with the faces
// stage's own count of faces that are not simple.
TEST(MwtLmt, PlusRunsOnlyWhereAFaceIsNotSimple) {
  std::mt19937_64 rng(77);
  std::vector<Points> inputs{random_points(rng, 400), grid(12, 9), lattice_subset(rng, 300, 30),
                             circle_centre(24), circle_centre(17)};
  Points rings = circle_centre(20);  // a circle with its centre inside a random cloud
  for (Point& q : rings) q.x += 30, q.y += 30;
  std::uniform_real_distribution<double> u(0.0, 60.0);
  while (rings.size() < 300) {
    Point q{u(rng), u(rng)};
    if (std::hypot(q.x - 30, q.y - 30) > 10) rings.push_back(q);
  }
  inputs.push_back(rings);
  int simple_cases = 0, other_cases = 0;
  for (Points& p : inputs) {
    SCOPED_TRACE(p.size());
    std::vector<MwtEdge> cand = diamond_candidates(p);
    const MwtGraph g0 = build_halfedges(p.data(), p.size(), cand);
    MwtGraph plain = g0, chosen = g0, always = g0;
    lmt_skeleton(plain, p.data(), LmtPlus::kNever);
    const bool simple = every_face_simple(plain);
    EXPECT_EQ(simple, triangulate_faces(plain, p.data()).nonsimple_faces == 0);
    ++(simple ? simple_cases : other_cases);
    LmtStats s = lmt_skeleton(chosen, p.data(), LmtPlus::kIfNonsimpleFaces, nullptr, 2);
    EXPECT_EQ(s.ran_plus, !simple);
    lmt_skeleton(always, p.data(), LmtPlus::kAlways);
    EXPECT_TRUE(chosen.status == (simple ? plain.status : always.status));
  }
  EXPECT_GE(simple_cases, 2);
  EXPECT_GE(other_cases, 2);
}

TEST(MwtLmt, ParallelLoopFixpointAndCancel) {
  std::mt19937_64 rng(52);
  Points p = random_points(rng, 2000);
  std::vector<MwtEdge> cand = diamond_candidates(p);
  MwtGraph g = build_halfedges(p.data(), p.size(), cand);
  lmt_skeleton(g, p.data(), LmtPlus::kNever, nullptr, 4);
  check_structure(g, p, "parallel");
  check_own_fixpoint(g, p, false, "parallel");
  Points q = random_points(rng, 20000);
  cand = diamond_candidates(q);
  MwtGraph g2 = build_halfedges(q.data(), q.size(), cand);
  std::atomic<int> calls{0};
  // Cancel from within the loop (after a few calls), so that it happens on the calling thread
  // while the other workers run.
  Progress cancel([&](double f) { return f < 0.1 || ++calls < 3; },
                  std::chrono::milliseconds(0));
  EXPECT_THROW(lmt_skeleton(g2, q.data(), LmtPlus::kNever, &cancel, 2), Canceled);
}

TEST(MwtLmt, ProgressIsCalled) {
  std::mt19937_64 rng(41);
  Points p = random_points(rng, 3000);
  std::vector<MwtEdge> cand = diamond_candidates(p);
  MwtGraph g = build_halfedges(p.data(), p.size(), cand);
  int calls = 0;
  Progress progress([&](double f) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    ++calls;
    return true;
  });
  lmt_skeleton(g, p.data(), LmtPlus::kAlways, &progress);
  EXPECT_GT(calls, 1);
  Progress cancel([](double) { return false; });
  MwtGraph g2 = build_halfedges(p.data(), p.size(), cand);
  EXPECT_THROW(lmt_skeleton(g2, p.data(), LmtPlus::kNever, &cancel), Canceled);
}

}  // namespace
