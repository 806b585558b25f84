// Face triangulation of the MWT pipeline. The graph is a valid superset built independently of
// the LMT stage: all point pairs whose segment holds no third point, Certain = the edges crossed
// by no other edge (they are in every triangulation), the rest Possible. The result must be a
// triangulation (2n - 2 - h triangles, 3n - 3 - h edges, no crossings, area of the hull) whose
// weight is the brute-force minimum (branch and bound over all triangulations, exact comparison
// at the end). Inputs: random, integer (collinear and tied), grids, circle with centre (a face
// with an edgeless point inside), concentric rings, collinear runs, and hand-made disconnected
// certain graphs (components inside faces).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "optimaltin/hilbert.hpp"
#include "optimaltin/mwt_diamond.hpp"
#include "optimaltin/mwt_faces.hpp"
#include "optimaltin/mwt_halfedges.hpp"
#include "optimaltin/mwt_lmt.hpp"
#include "optimaltin/radical_sum.hpp"

using namespace optimaltin;

namespace {

using Pts = std::vector<Point>;

bool crosses(const Pts& p, MwtEdge a, MwtEdge b) {
  if (a.s == b.s || a.s == b.t || a.t == b.s || a.t == b.t) return false;
  return orient(p[a.s], p[a.t], p[b.s]) * orient(p[a.s], p[a.t], p[b.t]) < 0 &&
         orient(p[b.s], p[b.t], p[a.s]) * orient(p[b.s], p[b.t], p[a.t]) < 0;
}

std::vector<MwtEdge> visibility_edges(const Pts& p) {
  std::vector<MwtEdge> e;
  auto n = static_cast<std::int32_t>(p.size());
  for (std::int32_t s = 0; s < n; ++s)
    for (std::int32_t t = s + 1; t < n; ++t) {
      bool clear = true;
      for (std::int32_t r = 0; r < n && clear; ++r)
        if (r != s && r != t && orient(p[s], p[t], p[r]) == 0 && strictly_between(p[s], p[t], p[r]))
          clear = false;
      if (clear) e.push_back({s, t});
    }
  return e;
}

std::uint32_t find_half(const MwtGraph& g, std::int32_t s, std::int32_t t) {
  for (std::uint32_t h = g.first[s]; h < g.first[s + 1]; ++h)
    if (g.target[h] == t) return h;
  return UINT32_MAX;
}

void set_status(MwtGraph& g, MwtEdge e, EdgeStatus st) {
  std::uint32_t h = find_half(g, e.s, e.t);
  ASSERT_NE(h, UINT32_MAX);
  g.status[h] = g.status[g.twin[h]] = st;
}

double len(const Pts& p, MwtEdge e) {
  return std::hypot(p[e.t].x - p[e.s].x, p[e.t].y - p[e.s].y);
}

struct Instance {
  Pts p;
  std::vector<MwtEdge> edges;
  std::vector<EdgeStatus> status;  // per edge
  MwtGraph g;
};

// All visibility edges; Certain when crossed by none (or in `forced`), Impossible when crossing a
// forced edge, else Possible.
Instance make_setup(const Pts& p, const std::vector<MwtEdge>& forced = {}) {
  Instance s;
  s.p = p;
  s.edges = visibility_edges(p);
  s.g = build_halfedges(p.data(), p.size(), s.edges);
  s.status.assign(s.edges.size(), EdgeStatus::Possible);
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    bool crossed = false, crosses_forced = false;
    for (std::size_t j = 0; j < s.edges.size(); ++j)
      if (crosses(p, s.edges[i], s.edges[j])) crossed = true;
    for (const MwtEdge& f : forced) crosses_forced |= crosses(p, s.edges[i], f);
    bool is_forced = false;
    for (const MwtEdge& f : forced)
      is_forced |= (std::min(f.s, f.t) == s.edges[i].s && std::max(f.s, f.t) == s.edges[i].t);
    if (forced.empty() ? !crossed : is_forced)
      s.status[i] = EdgeStatus::Certain;
    else if (crosses_forced)
      s.status[i] = EdgeStatus::Impossible;
  }
  for (std::size_t i = 0; i < s.edges.size(); ++i)
    if (s.g.status[find_half(s.g, s.edges[i].s, s.edges[i].t)] != EdgeStatus::Certain)
      set_status(s.g, s.edges[i], s.status[i]);
    else
      s.status[i] = EdgeStatus::Certain;  // hull
  return s;
}

// Brute force: all triangulations over the non-impossible edges, branch and bound with the
// threshold `limit` (partial length + edges still missing times the shortest edge). Collects the
// edge sets of all triangulations not longer than `limit`.
struct Brute {
  const Pts& p;
  std::size_t n;
  std::vector<std::vector<char>> allowed, present, open;  // open[a][b]: left of a->b uncovered
  std::vector<MwtEdge> cur;
  std::vector<std::pair<std::int32_t, std::int32_t>> open_list;
  long double limit, min_edge = 1e300L;
  std::size_t target_edges;
  std::vector<std::vector<MwtEdge>> found;
  std::size_t nodes = 0;

  Brute(const Pts& pts, const std::vector<MwtEdge>& edges, const std::vector<EdgeStatus>& st,
        long double lim)
      : p(pts), n(pts.size()), limit(lim) {
    allowed.assign(n, std::vector<char>(n, 0));
    present = open = allowed;
    for (std::size_t i = 0; i < edges.size(); ++i)
      if (st[i] != EdgeStatus::Impossible) {
        allowed[edges[i].s][edges[i].t] = allowed[edges[i].t][edges[i].s] = 1;
        min_edge = std::min<long double>(min_edge, len(p, edges[i]));
      }
    std::vector<std::int32_t> hull = hull_boundary(p.data(), n);
    target_edges = 3 * n - 3 - hull.size();
    long double w = 0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
      std::int32_t a = hull[i], b = hull[(i + 1) % hull.size()];
      present[a][b] = present[b][a] = 1;
      open[a][b] = 1;
      open_list.push_back({a, b});
      cur.push_back({a, b});
      w += len(p, {a, b});
    }
    rec(w);
  }

  bool crosses_present(std::int32_t a, std::int32_t b) {
    for (const MwtEdge& e : cur)
      if (crosses(p, {a, b}, e)) return true;
    return false;
  }

  void rec(long double w) {
    ++nodes;
    long double bound = w + (target_edges - cur.size()) * min_edge * (1 - 1e-12L);
    if (bound > limit) return;
    while (!open_list.empty() && !open[open_list.back().first][open_list.back().second])
      open_list.pop_back();
    if (open_list.empty()) {
      if (cur.size() == target_edges) found.push_back(cur);
      return;
    }
    auto [a, b] = open_list.back();
    for (std::int32_t c = 0; c < static_cast<std::int32_t>(n); ++c) {
      if (c == a || c == b || orient(p[a], p[b], p[c]) <= 0) continue;
      if (!allowed[a][c] || !allowed[b][c]) continue;
      bool empty = true;
      for (std::int32_t r = 0; r < static_cast<std::int32_t>(n) && empty; ++r)
        if (r != a && r != b && r != c && orient(p[a], p[b], p[r]) >= 0 &&
            orient(p[b], p[c], p[r]) >= 0 && orient(p[c], p[a], p[r]) >= 0)
          empty = false;
      if (!empty) continue;
      // Sides b->c and c->a: existing and open towards the triangle, or new and uncrossed.
      bool ok = true;
      bool new_bc = !present[b][c], new_ca = !present[c][a];
      if (!new_bc && !open[b][c]) ok = false;
      if (!new_ca && !open[c][a]) ok = false;
      if (ok && new_bc && crosses_present(b, c)) ok = false;
      if (ok && new_ca && crosses_present(c, a)) ok = false;
      if (!ok) continue;
      std::size_t saved_open = open_list.size(), saved_cur = cur.size();
      long double nw = w;
      open[a][b] = 0;
      auto side = [&](std::int32_t u, std::int32_t v, bool fresh) {
        if (fresh) {
          present[u][v] = present[v][u] = 1;
          open[v][u] = 1;
          open_list.push_back({v, u});
          cur.push_back({u, v});
          nw += len(p, {u, v});
        } else {
          open[u][v] = 0;
        }
      };
      side(b, c, new_bc);
      side(c, a, new_ca);
      std::vector<std::pair<std::int32_t, std::int32_t>> backup(open_list.begin(),
                                                                open_list.end());
      rec(nw);
      open_list = backup;
      // Undo.
      for (std::size_t i = saved_cur; i < cur.size(); ++i) {
        present[cur[i].s][cur[i].t] = present[cur[i].t][cur[i].s] = 0;
        open[cur[i].s][cur[i].t] = open[cur[i].t][cur[i].s] = 0;
      }
      cur.resize(saved_cur);
      open_list.resize(saved_open);
      if (!new_bc) open[b][c] = 1;
      if (!new_ca) open[c][a] = 1;
      open[a][b] = 1;
    }
  }
};

// Checks that `tri` triangulates p with non-impossible edges and returns its edges.
std::vector<MwtEdge> check_triangulation(const Instance& s, const std::vector<std::int32_t>& tri,
                                         const char* what) {
  const Pts& p = s.p;
  std::size_t n = p.size(), h = hull_boundary(p.data(), n).size();
  EXPECT_EQ(tri.size() % 3, 0u);
  EXPECT_EQ(tri.size() / 3, 2 * n - 2 - h) << what;
  std::set<std::pair<std::int32_t, std::int32_t>> es;
  long double area = 0;
  for (std::size_t i = 0; i + 2 < tri.size(); i += 3) {
    const Point &a = p[tri[i]], &b = p[tri[i + 1]], &c = p[tri[i + 2]];
    EXPECT_GT(orient(a, b, c), 0) << what;
    area += ((long double)(b.x - a.x) * (c.y - a.y) - (long double)(b.y - a.y) * (c.x - a.x)) / 2;
    for (int k = 0; k < 3; ++k) {
      std::int32_t u = tri[i + k], v = tri[i + (k + 1) % 3];
      std::uint32_t he = find_half(s.g, u, v);
      EXPECT_NE(he, UINT32_MAX) << what;
      if (he != UINT32_MAX) {
        EXPECT_NE(s.g.status[he], EdgeStatus::Impossible) << what;
      }
      es.insert({std::min(u, v), std::max(u, v)});
    }
  }
  std::vector<MwtEdge> edges;
  for (auto [u, v] : es) edges.push_back({u, v});
  EXPECT_EQ(edges.size(), 3 * n - 3 - h) << what;
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j)
      EXPECT_FALSE(crosses(p, edges[i], edges[j])) << what;
  std::vector<std::int32_t> hull = hull_boundary(p.data(), n);
  long double hull_area = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point &a = p[hull[i]], &b = p[hull[(i + 1) % hull.size()]];
    hull_area += ((long double)a.x * b.y - (long double)a.y * b.x) / 2;
  }
  EXPECT_NEAR((double)area, (double)hull_area, 1e-9 * std::fabs((double)hull_area)) << what;
  // Certain edges are all used.
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    if (s.status[i] == EdgeStatus::Certain) {
      EXPECT_TRUE(es.count({s.edges[i].s, s.edges[i].t})) << what;
    }
  }
  return edges;
}

long double weight(const Pts& p, const std::vector<MwtEdge>& e) {
  long double w = 0;
  for (const MwtEdge& x : e) w += len(p, x);
  return w;
}

// Runs triangulate_faces and the brute force; the result must be a triangulation of exactly
// minimum weight. Returns the face result.
MwtFaceResult expect_optimal(const Instance& s, const std::string& what, bool brute = true,
                            std::size_t cap = 5000) {
  MwtFaceResult r = triangulate_faces(s.g, s.p.data(), nullptr, cap);
  EXPECT_TRUE(r.unsolved.empty()) << what;
  std::vector<MwtEdge> ours = check_triangulation(s, r.triangles, what.c_str());
  if (!brute || ::testing::Test::HasFailure()) return r;
  long double w = weight(s.p, ours);
  Brute b(s.p, s.edges, s.status, w * (1 + 1e-12L));
  EXPECT_FALSE(b.found.empty()) << what;
  for (const auto& t : b.found)
    EXPECT_LE(compare_total_length(s.p.data(), ours, t), 0) << what << " nodes " << b.nodes;
  return r;
}

Pts random_points(std::mt19937_64& rng, int n, bool integer) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> k(0, 4);
  Pts p;
  while (static_cast<int>(p.size()) < n) {
    Point q = integer ? Point{double(k(rng)), double(k(rng))} : Point{u(rng), u(rng)};
    if (std::find(p.begin(), p.end(), q) == p.end()) p.push_back(q);
  }
  return p;
}

bool collinear(const Pts& p) {
  for (std::size_t i = 2; i < p.size(); ++i)
    if (orient(p[0], p[1], p[i]) != 0) return false;
  return true;
}

}  // namespace

TEST(MwtFaces, RandomSetsMatchBruteForce) {
  std::mt19937_64 rng(7);
  std::size_t exact = 0, dp_runs = 0;
  for (int round = 0; round < 300; ++round) {
    int n = 4 + round % 7;  // 4..10
    bool integer = round % 3 == 2;
    Pts p = random_points(rng, n, integer);
    if (collinear(p)) continue;
    Instance s = make_setup(p);
    MwtFaceResult r = expect_optimal(s, "random round " + std::to_string(round));
    exact += r.exact_decisions, dp_runs += r.dp_runs;
    if (HasFailure()) return;
  }
  EXPECT_GT(dp_runs, 100u);
  EXPECT_GT(exact, 0u);  // integer inputs tie
}

TEST(MwtFaces, Grids) {
  for (int k : {2, 3, 4}) {
    Pts p;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) p.push_back({double(i), double(j)});
    // All visibility edges: the (k - 2)^2 inner points have no certain edge. The 4x4 grid needs
    // about 1e4 branches (above the default cap).
    Instance s = make_setup(p);
    MwtFaceResult r = expect_optimal(s, "grid " + std::to_string(k), true, 1000000);
    EXPECT_GT(r.exact_decisions, 0u);
    if (k == 4) {
      // Every 4x4-grid MWT uses the 24 unit sides and 9 unit-square diagonals.
      std::vector<MwtEdge> ours = check_triangulation(s, r.triangles, "grid 4");
      EXPECT_NEAR((double)weight(p, ours), 24 + 9 * std::sqrt(2.0), 1e-12);
      MwtFaceResult capped = triangulate_faces(s.g, p.data());
      EXPECT_EQ(capped.unsolved.size(), 1u);
      EXPECT_EQ(capped.triangles.size(), 0u);
    }
    // LMT-like: the unit sides certain, so every face is a unit square (an exact tie).
    std::vector<MwtEdge> unit;
    for (const MwtEdge& e : visibility_edges(p))
      if (len(p, e) == 1) unit.push_back(e);
    Instance u = make_setup(p, unit);
    MwtFaceResult ru = expect_optimal(u, "unit grid " + std::to_string(k));
    EXPECT_EQ(ru.faces, static_cast<std::size_t>((k - 1) * (k - 1)));
    EXPECT_EQ(ru.exact_decisions, ru.faces);
  }
  // A rectangular grid with a dyadic spacing and an offset.
  Pts p;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) p.push_back({1000.5 + 0.25 * i, -3 + 0.375 * j});
  expect_optimal(make_setup(p), "grid 4x3");
}

TEST(MwtFaces, CircleWithCentre) {
  for (int m : {5, 6, 7, 8, 9, 10}) {
    Pts p{{0, 0}};
    for (int i = 0; i < m; ++i)
      p.push_back({std::cos(2 * M_PI * i / m + 0.1), std::sin(2 * M_PI * i / m + 0.1)});
    Instance s = make_setup(p);
    MwtFaceResult r = expect_optimal(s, "circle " + std::to_string(m));
    EXPECT_EQ(r.nonsimple_faces, 1u) << m;
    EXPECT_EQ(r.faces, 1u) << m;
  }
  // Off-centre, larger (no brute force: the circle DP over the two halves).
  Pts p{{0.1, -0.05}};
  for (int i = 0; i < 24; ++i)
    p.push_back({std::cos(2 * M_PI * i / 24), std::sin(2 * M_PI * i / 24)});
  MwtFaceResult r = expect_optimal(make_setup(p), "circle 24", false);
  EXPECT_EQ(r.nonsimple_faces, 1u);
  EXPECT_EQ(r.dp_runs, 24u);
}

TEST(MwtFaces, ConcentricRings) {
  for (int m : {3, 4, 5, 6}) {
    for (bool centre : {false, true}) {
      Pts p;
      if (centre) p.push_back({0.01, 0.02});
      std::vector<std::int32_t> inner;
      for (int i = 0; i < m; ++i) {
        double a = 2 * M_PI * i / m;
        p.push_back({3 * std::cos(a), 3 * std::sin(a)});
        p.push_back({std::cos(a + M_PI / m), std::sin(a + M_PI / m)});
        inner.push_back(static_cast<std::int32_t>(p.size() - 1));
      }
      std::vector<MwtEdge> inner_ring;
      for (int i = 0; i < m; ++i) inner_ring.push_back({inner[i], inner[(i + 1) % m]});
      std::string what = "rings " + std::to_string(m) + (centre ? " c" : "");
      // All visibility edges: the inner ring is m edgeless points inside one face (branching
      // grows exponentially: 5 points take ~1.7e4 runs, so only the small rings).
      if (m <= 4) expect_optimal(make_setup(p), what);
      // The inner ring certain (as the LMT-skeleton would have it): an annulus face with one
      // inner component, and the inner polygon (with the centre inside).
      MwtFaceResult r = expect_optimal(make_setup(p, inner_ring), what + " ring certain");
      EXPECT_EQ(r.faces, 2u) << what;
      EXPECT_EQ(r.nonsimple_faces, centre ? 2u : 1u) << what;
    }
  }
}

TEST(MwtFaces, CollinearRuns) {
  Pts a;
  for (int i = 0; i < 6; ++i) a.push_back({double(i), 0});
  a.push_back({2.5, 1});
  a.push_back({1.5, -2});
  expect_optimal(make_setup(a), "run on hull");
  Pts b;
  for (int i = 0; i < 5; ++i) b.push_back({double(i), 0.5 * i});
  b.push_back({0, 3});
  b.push_back({4, -1});
  b.push_back({3, 3});
  expect_optimal(make_setup(b), "diagonal run");
  Pts c{{0, 0}, {4, 0}, {4, 4}, {0, 4}, {1, 2}, {2, 2}, {3, 2}};  // inner run
  expect_optimal(make_setup(c), "inner run");
}

TEST(MwtFaces, ConvexPositionAgainstPlainDp) {
  // Points on a convex curve: every chord is a candidate, Klincsek's DP in long double over all
  // chords is the reference (compared exactly on the edge sets).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 2 * M_PI);
  for (int round = 0; round < 10; ++round) {
    int n = 12 + 3 * round;
    std::vector<double> ang(n);
    for (double& a : ang) a = u(rng);
    std::sort(ang.begin(), ang.end());
    Pts p;
    for (double a : ang) p.push_back({2 * std::cos(a), std::sin(a)});
    Instance s = make_setup(p);
    MwtFaceResult r = triangulate_faces(s.g, p.data());
    std::vector<MwtEdge> ours = check_triangulation(s, r.triangles, "convex");
    std::vector<std::vector<long double>> w(n, std::vector<long double>(n, 0));
    std::vector<std::vector<int>> arg(n, std::vector<int>(n, -1));
    for (int span = 2; span < n; ++span)
      for (int i = 0; i + span < n; ++i) {
        int j = i + span;
        w[i][j] = 1e300L;
        for (int k = i + 1; k < j; ++k) {
          long double c = w[i][k] + w[k][j] + (k - i > 1 ? len(p, {i, k}) : 0) +
                          (j - k > 1 ? len(p, {k, j}) : 0);
          if (c < w[i][j]) w[i][j] = c, arg[i][j] = k;
        }
      }
    std::vector<MwtEdge> ref;
    for (int i = 0; i < n; ++i) ref.push_back({i, (i + 1) % n});
    std::vector<std::pair<int, int>> st{{0, n - 1}};
    while (!st.empty()) {
      auto [i, j] = st.back();
      st.pop_back();
      if (j - i < 2) continue;
      int k = arg[i][j];
      if (k - i > 1) ref.push_back({i, k});
      if (j - k > 1) ref.push_back({k, j});
      st.push_back({i, k});
      st.push_back({k, j});
    }
    EXPECT_LE(compare_total_length(p.data(), ours, ref), 0) << round;
    EXPECT_NEAR((double)weight(p, ours), (double)weight(p, ref), 1e-12) << round;
  }
}

TEST(MwtFaces, DisconnectedCertainGraph) {
  // A square with a triangle, a dangling edge and an edgeless point inside: the certain graph
  // has four components.
  Pts p{{0, 0},   {10, 0},  {10, 10}, {0, 10},  // hull
        {2, 2},   {4, 2.5}, {3, 4},             // inner triangle
        {7, 6},   {8, 8.5},                     // inner dangling edge
        {6.5, 2.2}};                            // edgeless point
  Instance s = make_setup(p, {{4, 5}, {5, 6}, {4, 6}, {7, 8}});
  MwtFaceResult r = expect_optimal(s, "disconnected");
  EXPECT_EQ(r.faces, 2u);  // the square minus the components, and the inner triangle
  EXPECT_EQ(r.nonsimple_faces, 1u);
  EXPECT_EQ(r.simple_faces, 1u);
  EXPECT_EQ(r.largest_face, 4u + 3u + 2u + 1u);
  // A component inside a face of another inner component (nesting).
  Pts q{{0, 0},  {20, 0}, {20, 20}, {0, 20},  // hull
        {4, 4},  {16, 4}, {10, 16},           // big inner triangle
        {9, 8},  {11, 8.5}, {10.2, 10}};      // small triangle inside it
  Instance t = make_setup(q, {{4, 5}, {5, 6}, {4, 6}, {7, 8}, {8, 9}, {7, 9}});
  MwtFaceResult rq = expect_optimal(t, "nested");
  EXPECT_EQ(rq.faces, 3u);
  EXPECT_EQ(rq.nonsimple_faces, 2u);
}

TEST(MwtFaces, RandomForcedSubsetsOfTheMwt) {
  // Certain = the hull plus a random subset of a brute-force MWT's edges (so the MWT is still the
  // answer), Impossible = edges crossing them: disconnected certain graphs of every shape.
  std::mt19937_64 rng(11);
  std::size_t nonsimple = 0;
  for (int round = 0; round < 120; ++round) {
    int n = 6 + round % 5;
    Pts p = random_points(rng, n, round % 4 == 3);
    if (collinear(p)) continue;
    Instance full = make_setup(p);
    MwtFaceResult r0 = triangulate_faces(full.g, p.data());
    std::vector<MwtEdge> mwt = check_triangulation(full, r0.triangles, "forced base");
    std::vector<MwtEdge> forced;
    std::bernoulli_distribution keep(0.3);
    for (const MwtEdge& e : mwt)
      if (keep(rng)) forced.push_back(e);
    Instance s = make_setup(p, forced);
    MwtFaceResult r = expect_optimal(s, "forced round " + std::to_string(round));
    std::vector<MwtEdge> ours = check_triangulation(s, r.triangles, "forced");
    EXPECT_EQ(compare_total_length(p.data(), ours, mwt), 0) << round;
    nonsimple += r.nonsimple_faces;
    if (HasFailure()) return;
  }
  EXPECT_GT(nonsimple, 20u);
}

TEST(MwtFaces, UnsolvedFaceDescription) {
  // Circle with centre and a cap of one DP run: the face is reported with its candidate
  // triangles, which must contain an optimal triangulation's triangles.
  Pts p{{0.05, 0.02}};
  int m = 8;
  for (int i = 0; i < m; ++i) p.push_back({std::cos(2 * M_PI * i / m), std::sin(2 * M_PI * i / m)});
  Instance s = make_setup(p);
  MwtFaceResult r = triangulate_faces(s.g, p.data(), nullptr, 1);
  ASSERT_EQ(r.unsolved.size(), 1u);
  EXPECT_TRUE(r.triangles.empty());
  const MwtUnsolvedFace& u = r.unsolved[0];
  EXPECT_EQ(u.cycle_begin, std::vector<std::uint32_t>{0});
  EXPECT_EQ(u.boundary.size(), static_cast<std::size_t>(m));
  EXPECT_EQ(u.inner_vertices, std::vector<std::int32_t>{0});
  for (std::uint32_t h : u.boundary) EXPECT_TRUE(s.g.hull[h]);
  // Candidates: CCW, empty, distinct; brute force over all empty triangles of the point set.
  std::set<std::array<std::int32_t, 3>> cand;
  for (std::size_t i = 0; i + 2 < u.triangles.size(); i += 3) {
    std::array<std::int32_t, 3> t{u.triangles[i], u.triangles[i + 1], u.triangles[i + 2]};
    EXPECT_GT(orient(p[t[0]], p[t[1]], p[t[2]]), 0);
    std::sort(t.begin(), t.end());
    EXPECT_TRUE(cand.insert(t).second);
  }
  std::size_t expected = 0;
  auto n = static_cast<std::int32_t>(p.size());
  for (std::int32_t a = 0; a < n; ++a)
    for (std::int32_t b = a + 1; b < n; ++b)
      for (std::int32_t c = b + 1; c < n; ++c) {
        int o = orient(p[a], p[b], p[c]);
        if (o == 0) continue;
        bool empty = true;
        for (std::int32_t w = 0; w < n; ++w)
          if (w != a && w != b && w != c) {
            int x = orient(p[a], p[b], p[w]) * o, y = orient(p[b], p[c], p[w]) * o,
                z = orient(p[c], p[a], p[w]) * o;
            if (x > 0 && y > 0 && z > 0) empty = false;
          }
        if (empty) {
          ++expected;
          EXPECT_TRUE(cand.count({a, b, c})) << a << " " << b << " " << c;
        }
      }
  EXPECT_EQ(cand.size(), expected);
  MwtFaceResult full = triangulate_faces(s.g, p.data());
  for (std::size_t i = 0; i + 2 < full.triangles.size(); i += 3) {
    std::array<std::int32_t, 3> t{full.triangles[i], full.triangles[i + 1], full.triangles[i + 2]};
    std::sort(t.begin(), t.end());
    EXPECT_TRUE(cand.count(t));
  }
}

// With a connected certain graph the faces are solved on the threads: the triangles (in order)
// and every count must be those of one thread, and a cancel must stop them. Inputs through the
// pipeline's own stages: uniform points, and a jittered grid (many exact ties in the dynamic
// programs).
TEST(MwtFaces, SameResultForAnyThreadCount) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pts> inputs(2);
  for (int k = 0; k < 20000; ++k) inputs[0].push_back({u(rng), u(rng)});
  for (int i = 0; i < 120; ++i)
    for (int j = 0; j < 120; ++j)
      if (u(rng) < 0.9) inputs[1].push_back({double(i), double(j) + (u(rng) < 0.2 ? 0.5 : 0.0)});
  for (Pts& raw : inputs) {
    std::vector<std::int32_t> order = hilbert_order(raw.data(), raw.size());
    Pts p;
    for (std::int32_t i : order) p.push_back(raw[i]);
    MwtGraph g = build_halfedges(p.data(), p.size(), diamond_edges(p.data(), p.size()));
    lmt_skeleton(g, p.data(), LmtPlus::kAlways);
    MwtFaceResult one = triangulate_faces(g, p.data());
    ASSERT_TRUE(one.unsolved.empty());
    ASSERT_EQ(one.nonsimple_faces, 0u);  // connected: the parallel path
    EXPECT_GT(one.dp_runs, 100u);
    if (&raw == &inputs[1]) EXPECT_GT(one.exact_decisions, 0u);
    for (unsigned threads : {2u, 3u, 8u}) {
      SCOPED_TRACE(threads);
      MwtFaceResult r = triangulate_faces(g, p.data(), nullptr, 5000, threads);
      EXPECT_TRUE(r.triangles == one.triangles);
      EXPECT_EQ(r.faces, one.faces);
      EXPECT_EQ(r.simple_faces, one.simple_faces);
      EXPECT_EQ(r.simple_polygons, one.simple_polygons);
      EXPECT_EQ(r.dp_runs, one.dp_runs);
      EXPECT_EQ(r.exact_decisions, one.exact_decisions);
      EXPECT_EQ(r.largest_face, one.largest_face);
    }
    Progress cancel([](double) { return false; }, std::chrono::milliseconds(0));
    EXPECT_THROW(triangulate_faces(g, p.data(), &cancel, 5000, 2), Canceled);
  }
}
