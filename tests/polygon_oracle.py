"""Exact, independent test oracle for optimal order-k triangulations of a POLYGON with points
inside (pure Python).

Nothing here is shared with the product (``optimal_tin`` / ``plugin`` are never imported); the
exact coordinates and predicates come from ``tests/oracle.py``, the admissible triangles of a point
set from ``tests/orderk_oracle.py``.

Contract (all combinatorial decisions exact)
--------------------------------------------
* Input: ``outer`` ring ``(m, 2)`` float64, either orientation, not closed (the first vertex is not
  repeated); ``holes``: a list of such rings (may be empty); ``inner``: ``(p, 2)`` points (may be
  empty); ``z``: one height per point of P.
* Point set P = outer ring vertices, then the hole vertices ring by ring, then the inner points,
  in that order; every index refers to it. All points distinct, rings simple and pairwise
  disjoint, holes strictly inside the outer ring and not nested, inner points strictly inside the
  region (inside the outer ring, outside every hole). Violations raise ValueError.
* Region: the closed outer polygon minus the open holes. Boundary edges: consecutive ring
  vertices, directed with the region on their LEFT (outer ring counter-clockwise, holes clockwise,
  decided by the exact sign of the ring's area; the input order of P is never changed).
* Order of a triangle: number of points of P STRICTLY inside its circumcircle -- all of P, also
  points outside the region (e.g. a vertex across a bay).
* Admissible triangle: three non-collinear points of P, no other point of P in the closed
  triangle, order <= k, and the triangle lies inside the region.
* Triangulation: admissible triangles with disjoint interiors whose union is the region (then each
  point is a vertex: it lies in some closed triangle, which is empty). It has
  2 n - b + 2 h - 2 triangles (n = |P|, b ring vertices, h holes).
* Objectives (all minimised):
  ``"minima"``: number of local minima, vertices whose every neighbour is higher in the strict
  order (z, index); boundary vertices (outer and hole rings) count only with
  ``boundary_minima=True``. ``"length"``: ``math.fsum`` of ``math.hypot`` over the undirected
  edges, boundary edges included. Bottlenecks, decided on exact per-triangle keys (smaller key =
  better triangle; the triangulation's key is the largest):
  ``"max_area"`` the largest triangle area (key: twice the area as an exact integer);
  ``"max_edge"`` the longest edge (key: exact squared length);
  ``"min_angle"`` the smallest interior angle, to be MAXIMISED: the key is ``-tan^2`` of each
  triangle's smallest angle as an exact Fraction (the smallest angle is < 60 degrees, so it is
  acute, and for acute angles ``tan^2 = cross^2 / dot^2`` orders exactly like ``1 / cos^2``; the
  negation turns maximising into minimising). The VALUE returned for ``"min_angle"`` is that
  smallest angle in DEGREES (a positive float; larger is better); for ``"max_area"`` the area,
  for ``"max_edge"`` the length (floats). Each value is one correctly rounded conversion of the
  exact key, so equal keys give equal floats.
  ``"max_degree"``: the largest vertex degree (triangulation edges at a vertex, boundary edges
  included); key and value the int. Pair objectives, over the interior edges x-y shared by the
  CCW triangles (x, y, w) and (y, x, a): ``"convex_edges"``, the number of CONVEX interior edges,
  to be MAXIMISED: convex when a is strictly above the plane through x, y, w (exact sign of the
  3x3 determinant with rows p - x, p in (y, w, a), columns (dx, dy, dz), z as exact Fractions;
  it is symmetric in the two triangles); key minus the count, value the count (int).
  ``"area_ratio"``: the largest max(A, A') / min(A, A') of the two triangles' areas; key the
  exact Fraction (1 without interior edges), value its float. Only ``"minima"`` and
  ``"convex_edges"`` use z.

Public functions
----------------
polygon_points(outer, holes=(), inner=()) -> (xy (n, 2) float64, boundary_edges (b, 2) int64,
    ring_of_vertex (n,) int64: 0 outer ring, 1.. hole number, -1 inner point)
admissible_polygon_triangles(outer, holes, inner, k) -> (triangles (m, 3) CCW int64, orders (m,))
naive_admissible_polygon_triangles(outer, holes, inner, k) -> the same, by other tests
polygon_ilp_optimum(outer, holes, inner, z, k, objective, boundary_minima=False, time_limit=60)
    -> (value, triangles) or (None, None) when no order-k triangulation exists
enumerate_polygon_triangulations(outer, holes, inner, k, max_n=12) -> iterator of lists of triples
enumerate_polygon_optimum(outer, holes, inner, z, k, objective, boundary_minima=False, max_n=12)
    -> (value, triangles) or (None, None)
polygon_objective_value(xy, z, triangles, objective, boundary_mask, boundary_minima=False)
polygon_objective_key(...) -> the exact comparable key behind the value (same arguments)
check_polygon_triangulation(xy, boundary_edges, triangles, k=None) -> raises AssertionError
smallest_order(outer, holes, inner) -> smallest k with an order-k triangulation
random_simple_polygon(rng, m), comb_polygon(rng, teeth), collinear_run_polygon(rng),
bay_polygon(rng=None, ...),
convex_polygon(rng, m), polygon_with_hole(rng), points_inside(rng, outer, holes, count),
terrain_polygon(path, rng, n_inner)
"""
import itertools
import math
import os
import sys
import time
from fractions import Fraction

import numpy as np
import scipy.optimize
import scipy.sparse

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
if TESTS_DIR not in sys.path:  # usable outside pytest too
    sys.path.insert(0, TESTS_DIR)
import oracle  # noqa: E402
import orderk_oracle as ko  # noqa: E402

BOTTLENECKS = ("max_area", "min_angle", "max_edge")
PAIR_OBJECTIVES = ("convex_edges", "area_ratio")  # measured on pairs of adjacent triangles
OBJECTIVES = ("minima", "length") + BOTTLENECKS + ("max_degree",) + PAIR_OBJECTIVES

_orient = oracle._orient_exact  # sign of the turn on exact numbers (ints or Fractions)


# ----------------------------------------------------------------------------------------------
# Input: the point set, its rings and the directed boundary
# ----------------------------------------------------------------------------------------------
def _ring_array(ring, what):
    r = np.ascontiguousarray(ring, dtype=np.float64)
    if r.ndim != 2 or r.shape[1] != 2 or len(r) < 3:
        raise ValueError(f"{what} must have shape (m, 2) with m >= 3, got {r.shape}")
    return r


def _on_segment(a, b, p):
    """p (collinear with a, b) lies on the closed segment ab."""
    return (min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= p[1] <= max(a[1], b[1]))


def _closed_segments_meet(a, b, c, d):
    """The closed segments ab and cd have a point in common (exact)."""
    o1, o2 = _orient(a, b, c), _orient(a, b, d)
    o3, o4 = _orient(c, d, a), _orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return ((o1 == 0 and _on_segment(a, b, c)) or (o2 == 0 and _on_segment(a, b, d))
            or (o3 == 0 and _on_segment(c, d, a)) or (o4 == 0 and _on_segment(c, d, b)))


def _crossings_right(q, segments):
    """Number of segments (pairs of exact points) crossed by the ray from q towards +x; q must lie
    on none of them. Half-open rule on y, so a ray through a vertex counts once."""
    count = 0
    for p1, p2 in segments:
        if (p1[1] > q[1]) != (p2[1] > q[1]):
            if p1[1] > p2[1]:
                p1, p2 = p2, p1
            if _orient(p1, p2, q) > 0:  # q left of the upward segment: it is to q's right
                count += 1
    return count


class PolygonGeometry:
    """The validated input: ``xy``, exact points ``pts``, ``rings`` (index lists as given),
    ``edges`` (directed, region on the left), ``ring_of`` and ``prev``/``nxt`` along the
    directed boundary."""

    def __init__(self, outer, holes=(), inner=()):
        rings_xy = [_ring_array(outer, "outer")] + [_ring_array(h, f"hole {q}")
                                                    for q, h in enumerate(holes)]
        inner = np.ascontiguousarray(inner, dtype=np.float64).reshape(-1, 2)
        self.xy = np.concatenate(rings_xy + [inner])
        if not np.isfinite(self.xy).all():
            raise ValueError("coordinates must be finite")
        n = self.n = len(self.xy)
        if len(np.unique(self.xy, axis=0)) != n:  # float equality is exact equality
            raise ValueError("points are not distinct")
        self.pts = pts = oracle.exact_points(self.xy)
        self.P = [pts[i] for i in range(n)]
        self.n_holes = len(rings_xy) - 1
        self.rings, self.ring_of, start = [], np.full(n, -1, dtype=np.int64), 0
        for q, r in enumerate(rings_xy):
            self.rings.append(list(range(start, start + len(r))))
            self.ring_of[start:start + len(r)] = q
            start += len(r)
        self.inner = list(range(start, n))

        # Direct every ring so that the region is on the left: outer CCW, holes CW.
        self.edges = []
        for q, ring in enumerate(self.rings):
            area2 = sum(self.P[u][0] * self.P[v][1] - self.P[v][0] * self.P[u][1]
                        for u, v in zip(ring, ring[1:] + ring[:1]))
            if area2 == 0:
                raise ValueError(f"ring {q} has zero area")
            if (area2 > 0) != (q == 0):
                ring = ring[::-1]
            self.edges += list(zip(ring, ring[1:] + ring[:1]))
        self.edge_set = set(self.edges)
        self.nxt = {u: v for u, v in self.edges}
        self.prev = {v: u for u, v in self.edges}
        self.boundary_mask = self.ring_of >= 0
        self._validate()

    def segments(self, scale=1):
        P = self.P
        return [((P[u][0] * scale, P[u][1] * scale), (P[v][0] * scale, P[v][1] * scale))
                for u, v in self.edges]

    def on_boundary(self, p):
        P = self.P
        return any(_orient(P[u], P[v], p) == 0 and _on_segment(P[u], P[v], p)
                   for u, v in self.edges)

    def in_region(self, p, scale=1):
        """p (exact, coordinates multiplied by ``scale``) strictly inside the region; p must not
        be on the boundary. Odd crossing parity over all rings = inside the outer ring and
        outside every hole (the holes are disjoint and inside the outer ring)."""
        return _crossings_right(p, self.segments(scale)) % 2 == 1

    def _validate(self):
        P, E = self.P, self.edges
        # Simple, pairwise disjoint rings: edges meet only at a shared endpoint, and two edges
        # sharing an endpoint do not fold back onto each other.
        for (a, b), (c, d) in itertools.combinations(E, 2):
            shared = {a, b} & {c, d}
            if not shared:
                if _closed_segments_meet(P[a], P[b], P[c], P[d]):
                    raise ValueError(f"boundary edges {(a, b)} and {(c, d)} intersect")
            else:
                (s,) = shared  # rings have >= 3 vertices, so two edges share <= 1 endpoint
                x, y = (b if a == s else a), (d if c == s else c)
                if (_orient(P[s], P[x], P[y]) == 0
                        and (_on_segment(P[s], P[x], P[y]) or _on_segment(P[s], P[y], P[x]))):
                    raise ValueError(f"boundary edges {(a, b)} and {(c, d)} overlap")
        outer = [(P[u], P[v]) for u, v in E if self.ring_of[u] == 0]
        for q, ring in enumerate(self.rings[1:], start=1):
            if _crossings_right(P[ring[0]], outer) % 2 == 0:
                raise ValueError(f"hole {q} is not inside the outer ring")
            for r in range(1, len(self.rings)):
                segs = [(P[u], P[v]) for u, v in E if self.ring_of[u] == r]
                if r != q and _crossings_right(P[ring[0]], segs) % 2 == 1:
                    raise ValueError(f"hole {q} is inside hole {r}")
        for i in self.inner:
            if self.on_boundary(P[i]) or not self.in_region(P[i]):
                raise ValueError(f"inner point {i} is not strictly inside the region")


def polygon_points(outer, holes=(), inner=()):
    """``(xy, boundary_edges, ring_of_vertex)``: the points of P in the documented order, the
    boundary edges directed with the region on their left (int64 ``(b, 2)``, ring by ring), and
    for each point its ring (0 outer, q >= 1 hole q) or -1 for an inner point."""
    g = PolygonGeometry(outer, holes, inner)
    return g.xy, np.array(g.edges, dtype=np.int64).reshape(-1, 2), g.ring_of.copy()


# ----------------------------------------------------------------------------------------------
# Admissible triangles
# ----------------------------------------------------------------------------------------------
def _admissible(g, k):
    """Fast exact admissible set: orderk_oracle's triangles of the point set P (empty, order <= k,
    counting all of P), then those inside the region: no side properly crosses a boundary edge
    (on the exact orientation table) and the centroid is inside the region (exact ray parity on
    coordinates times 3). That suffices: a boundary edge meeting the open triangle must properly
    cross a side, as its endpoints are points of P, which are not in the closed triangle unless
    they are its vertices; so the open triangle is either inside or outside the region."""
    tris, orders, geo = ko.admissible_triangles(g.xy, k, _geometry=True)
    if len(tris) == 0:
        return tris, orders
    S = geo["S"].astype(np.int16)
    E = np.array(g.edges, dtype=np.int64)
    p, q = E[None, :, 0], E[None, :, 1]
    keep = np.ones(len(tris), dtype=bool)
    for s0, s1 in ((0, 1), (1, 2), (2, 0)):
        u, v = tris[:, s0][:, None], tris[:, s1][:, None]
        crosses = (S[u, v, p] * S[u, v, q] < 0) & (S[p, q, u] * S[p, q, v] < 0)
        keep &= ~crosses.any(axis=1)
    segs3 = g.segments(3)
    for t in np.flatnonzero(keep).tolist():
        a, b, c = (g.P[i] for i in tris[t])
        centroid3 = (a[0] + b[0] + c[0], a[1] + b[1] + c[1])
        keep[t] = _crossings_right(centroid3, segs3) % 2 == 1
    return tris[keep], orders[keep]


def admissible_polygon_triangles(outer, holes, inner, k):
    """All admissible order-<=k triangles of the polygon and their orders (exact).

    Returns ``(triangles, orders)``: int64 ``(m, 3)`` counter-clockwise triples starting at their
    smallest index, sorted lexicographically, and int64 orders (over all of P)."""
    k = int(k)
    if k < 0:
        raise ValueError("k must be >= 0")
    return _admissible(PolygonGeometry(outer, holes, inner), k)


def _angle_before(r, a, b):
    """Counter-clockwise angle from direction r to a is smaller than to b (in [0, 2 pi))."""
    def half(d):
        cr = r[0] * d[1] - r[1] * d[0]
        dot = r[0] * d[0] + r[1] * d[1]
        return 0 if cr > 0 or (cr == 0 and dot > 0) else 1
    ha, hb = half(a), half(b)
    if ha != hb:
        return ha < hb
    return a[0] * b[1] - a[1] * b[0] > 0


def _corner_in_region(g, F, v, p, q):
    """The corner of the CCW triangle (v, p, q) at the boundary vertex v lies in the region's
    cone at v: sweeping counter-clockwise from the outgoing boundary edge v -> w, p comes strictly
    before q and q no later than the incoming edge u -> v (seen from v as direction u)."""
    u, w = g.prev[v], g.nxt[v]

    def d(x):
        return (F[x][0] - F[v][0], F[x][1] - F[v][1])

    r = d(w)
    return (_angle_before(r, d(p), d(q))
            and (q == u or _angle_before(r, d(q), d(u))))


def _naive_in_region(g, F, tri):
    """Triangle inside the region, decided differently from :func:`_admissible`: no side properly
    crosses a boundary edge, and at each boundary vertex the corner is inside the region's cone
    (an all-inner triangle with no crossing is inside: its vertices are)."""
    a, b, c = tri
    for x, y in ((a, b), (b, c), (c, a)):
        for u, v in g.edges:
            if len({x, y, u, v}) == 4 and oracle.segments_cross(F[x], F[y], F[u], F[v]):
                return False
    for v, p, q in ((a, b, c), (b, c, a), (c, a, b)):
        if g.boundary_mask[v] and not _corner_in_region(g, F, v, p, q):
            return False
    return True


def _naive_admissible(g, k):
    F = g.P  # exact integers (common power-of-two scale): every sign is scale-free
    return [(t, o) for t, o in ko._naive_admissible(F, k) if _naive_in_region(g, F, t)]


def naive_admissible_polygon_triangles(outer, holes, inner, k):
    """Same result as :func:`admissible_polygon_triangles`, straight from the definitions
    (``orderk_oracle``'s naive point-set test, one predicate call at a time) with the corner-cone
    containment test instead of the centroid (small n)."""
    found = sorted(_naive_admissible(PolygonGeometry(outer, holes, inner), int(k)))
    return (np.array([t for t, _ in found], dtype=np.int64).reshape(-1, 3),
            np.array([o for _, o in found], dtype=np.int64))


# ----------------------------------------------------------------------------------------------
# Objectives
# ----------------------------------------------------------------------------------------------
def _check_objective(objective):
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


def _triangle_key(P, tri, objective):
    """Exact key of one triangle for a bottleneck objective (smaller is better)."""
    a, b, c = (P[i] for i in tri)
    if objective == "max_area":
        return abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    if objective == "max_edge":
        return max((x[0] - y[0]) ** 2 + (x[1] - y[1]) ** 2 for x, y in ((a, b), (b, c), (c, a)))
    # min_angle: -tan^2 of the smallest angle = -min over acute corners of cross^2 / dot^2.
    best = None
    for v, p, q in ((a, b, c), (b, c, a), (c, a, b)):
        ux, uy, wx, wy = p[0] - v[0], p[1] - v[1], q[0] - v[0], q[1] - v[1]
        dot = ux * wx + uy * wy
        if dot > 0:
            tan2 = Fraction((ux * wy - uy * wx) ** 2, dot * dot)
            best = tan2 if best is None or tan2 < best else best
    return -best


def _key_to_value(key, objective, D):
    if objective == "max_area":
        return float(Fraction(key, 2 * D * D))
    if objective == "max_edge":
        return math.sqrt(Fraction(key, D * D))
    return math.degrees(math.atan(math.sqrt(-key)))


def _area2(P, tri):
    """Twice the area of a triangle on exact integer points (positive for CCW)."""
    a, b, c = (P[i] for i in tri)
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _exact_heights(z):
    """z as exact Fractions; a height that is not finite cannot be decided exactly."""
    z = np.asarray(z, dtype=np.float64)
    if not np.isfinite(z).all():
        raise ValueError("convex_edges needs finite heights")
    return [Fraction(float(v)) for v in z]


def _is_convex(P, Z, x, y, w, a):
    """a strictly above the plane through x, y, w ((x, y, w) CCW): exact sign of the 3x3
    determinant with rows p - x, p in (y, w, a). The x and y columns are scaled by the common D
    of the exact points, which multiplies the determinant by D^2 > 0 and keeps the sign."""
    (r0, r1, r2) = [(P[p][0] - P[x][0], P[p][1] - P[x][1], Z[p] - Z[x]) for p in (y, w, a)]
    det = (r0[0] * (r1[1] * r2[2] - r1[2] * r2[1]) - r0[1] * (r1[0] * r2[2] - r1[2] * r2[0])
           + r0[2] * (r1[0] * r2[1] - r1[1] * r2[0]))
    return det > 0


def _area_ratio(P, t, u):
    """max(A, A') / min(A, A') of two non-degenerate triangles, as an exact Fraction."""
    s, r = abs(_area2(P, t)), abs(_area2(P, u))
    return Fraction(max(s, r), min(s, r))


def _adjacent_pairs(tris):
    """``(x, y, w, a)`` for every interior edge x < y: the triangles (x, y, w) and (y, x, a)
    (CCW) share it. Not validated: a repeated directed edge keeps its last triangle."""
    third = {}
    for a, b, c in tris:
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            third[(u, v)] = w
    return [(x, y, w, third[(y, x)]) for (x, y), w in third.items()
            if x < y and (y, x) in third]


def _key(xy, pts, z, triangles, objective, countable):
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3).tolist()
    P = [pts[i] for i in range(len(xy))]
    if objective in BOTTLENECKS:
        return max(_triangle_key(P, t, objective) for t in tris)
    if objective == "max_degree":
        degree = [0] * len(xy)
        for u, v in ko._edges_of(tris):
            degree[u] += 1
            degree[v] += 1
        return max(degree)
    if objective == "convex_edges":  # minus the count: smaller key = more convex edges
        Z = _exact_heights(z)
        return -sum(_is_convex(P, Z, *pair) for pair in _adjacent_pairs(tris))
    if objective == "area_ratio":
        return max((_area_ratio(P, (x, y, w), (y, x, a)) for x, y, w, a in _adjacent_pairs(tris)),
                   default=Fraction(1))
    return ko._objective_from_edges(xy, [float(v) for v in z], ko._edges_of(tris), objective,
                                    countable)


def _value(key, objective, D):
    """The documented value of an exact key (D: the exact points' common scale)."""
    if objective in BOTTLENECKS:
        return _key_to_value(key, objective, D)
    if objective == "convex_edges":
        return -key
    if objective == "area_ratio":
        return float(key)  # Fraction -> float is correctly rounded
    return key


def _countable(boundary_mask, boundary_minima):
    mask = np.asarray(boundary_mask, dtype=bool)
    return np.ones(len(mask), dtype=bool) if boundary_minima else ~mask


def polygon_objective_key(xy, z, triangles, objective, boundary_mask, boundary_minima=False):
    """Exact comparable key of a triangulation (smaller is better): minima int, length float,
    bottlenecks the exact largest per-triangle key (int or Fraction), max_degree int,
    convex_edges minus the convex count (int), area_ratio the largest ratio (Fraction)."""
    _check_objective(objective)
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    return _key(xy, oracle.exact_points(xy), np.asarray(z, dtype=np.float64), triangles,
                objective, _countable(boundary_mask, boundary_minima))


def polygon_objective_value(xy, z, triangles, objective, boundary_mask, boundary_minima=False):
    """Objective of a triangulation recomputed from its triangles: ``"minima"``,
    ``"max_degree"`` and ``"convex_edges"`` (the convex count) int, the others float
    (``"min_angle"``: the smallest angle in degrees, see the module docstring).
    ``boundary_mask``: True for ring vertices (``ring_of_vertex >= 0``). Not validated here."""
    key = polygon_objective_key(xy, z, triangles, objective, boundary_mask, boundary_minima)
    return _value(key, objective, oracle.exact_points(np.asarray(xy, dtype=np.float64)).D)


# ----------------------------------------------------------------------------------------------
# Exact check of a triangulation of the polygon
# ----------------------------------------------------------------------------------------------
def check_polygon_triangulation(xy, boundary_edges, triangles, k=None):
    """Assert that ``triangles`` triangulates the polygon given by ``xy`` and its directed
    ``boundary_edges`` (as from :func:`polygon_points`); with ``k`` also that every order is
    <= k. All exact:

    - shape, index range, CCW non-degenerate triangles, every closed triangle empty;
    - no directed edge twice; the directed edges without their reverse are exactly the boundary
      edges. With empty triangles (no point inside a side, so sides never overlap) this makes the
      winding number of the triangles 0 outside the outer ring and in the holes and 1 in the
      region: the triangles tile the region. Checked besides: each centroid inside the region,
      total area = region area, every point a vertex, and the count 2 n - b + 2 h - 2
      (b ring vertices, h holes = number of boundary cycles - 1).
    """
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    pts = oracle.exact_points(xy)
    n = len(xy)
    P = [pts[i] for i in range(n)]
    tris = np.asarray(triangles)
    assert tris.ndim == 2 and tris.shape[1] == 3 and len(tris), f"bad triangles {tris.shape}"
    assert np.issubdtype(tris.dtype, np.integer), f"triangles dtype {tris.dtype}"
    assert tris.min() >= 0 and tris.max() < n, "vertex index out of range"
    tris = tris.astype(np.int64).tolist()
    bset = {(int(u), int(v)) for u, v in np.asarray(boundary_edges).reshape(-1, 2).tolist()}
    directed, area2 = {}, 0
    for t, (a, b, c) in enumerate(tris):
        assert len({a, b, c}) == 3, f"triangle {t} repeats a vertex"
        cross = ((P[b][0] - P[a][0]) * (P[c][1] - P[a][1])
                 - (P[b][1] - P[a][1]) * (P[c][0] - P[a][0]))
        assert cross > 0, f"triangle {t} {(a, b, c)} is {'degenerate' if cross == 0 else 'CW'}"
        area2 += cross
        for p in range(n):
            if p not in (a, b, c):
                assert not (_orient(P[a], P[b], P[p]) >= 0 and _orient(P[b], P[c], P[p]) >= 0
                            and _orient(P[c], P[a], P[p]) >= 0), \
                    f"point {p} is in the closed triangle {t} {(a, b, c)}"
        for e in ((a, b), (b, c), (c, a)):
            assert e not in directed, f"directed edge {e} in triangles {directed[e]} and {t}"
            directed[e] = t
    unmatched = {e for e in directed if (e[1], e[0]) not in directed}
    assert unmatched == bset, (f"unmatched edges differ from the boundary: missing "
                               f"{sorted(bset - unmatched)[:4]}, extra "
                               f"{sorted(unmatched - bset)[:4]}")
    segs3 = [((3 * P[u][0], 3 * P[u][1]), (3 * P[v][0], 3 * P[v][1])) for u, v in bset]
    for t, (a, b, c) in enumerate(tris):
        centroid3 = (P[a][0] + P[b][0] + P[c][0], P[a][1] + P[b][1] + P[c][1])
        assert _crossings_right(centroid3, segs3) % 2 == 1, f"triangle {t} is outside the region"
    region2 = sum(P[u][0] * P[v][1] - P[v][0] * P[u][1] for u, v in bset)
    assert area2 == region2, "total triangle area differs from the region area"
    used = set(itertools.chain.from_iterable(tris))
    assert used == set(range(n)), f"points not used: {sorted(set(range(n)) - used)[:5]}"
    nxt = dict(bset)
    assert len(nxt) == len(bset), "a ring vertex has two outgoing boundary edges"
    cycles, seen = 0, set()
    for start in nxt:
        if start not in seen:
            cycles += 1
            v = start
            while v not in seen:
                seen.add(v)
                v = nxt[v]
    expected = 2 * n - len(nxt) + 2 * (cycles - 1) - 2
    assert len(tris) == expected, f"{len(tris)} triangles, Euler says {expected}"
    if k is not None:
        orders = oracle.brute_force_orders(xy, np.array(tris), pts=pts)
        assert orders.max() <= k, f"a triangle has order {orders.max()} > {k}"


# ----------------------------------------------------------------------------------------------
# Integer linear program
# ----------------------------------------------------------------------------------------------
def _solve(g, z, k, objective, boundary_minima, time_limit, info=None):
    """The 0/1 program (see :func:`polygon_ilp_optimum`). ``objective=None``: feasibility only.
    Returns ``(key, triangles)`` or ``(None, None)``."""
    t0 = time.perf_counter()
    tris, orders = _admissible(g, k)
    m, n = len(tris), g.n
    bset = g.edge_set

    # Candidate edges u < v with their incident triangles (t, +1 left of u -> v / -1 right).
    edge_id, incid = {}, []
    for t, (a, b, c) in enumerate(tris.tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            if (v, u) in bset:
                raise AssertionError(f"admissible triangle {t} lies outside boundary edge {(v, u)}")
            key = (u, v) if u < v else (v, u)
            if key not in edge_id:
                edge_id[key] = len(incid)
                incid.append([])
            incid[edge_id[key]].append((t, 1 if u < v else -1))
    edges = list(edge_id)
    is_boundary = [(u, v) in bset or (v, u) in bset for u, v in edges]
    if any((min(d), max(d)) not in edge_id for d in g.edges):
        return None, None  # some boundary edge has no admissible triangle on its inner side

    def presence(e):
        """Triangles whose sum is X_e in {0, 1}: all of them for a boundary edge (they are all on
        its inner side), else those on the left of u -> v."""
        return [t for t, side in incid[e] if is_boundary[e] or side > 0]

    rows, cols, vals, lo, hi = [], [], [], [], []

    def add_row(entries, lower, upper):
        for col, val in entries:
            rows.append(len(lo))
            cols.append(col)
            vals.append(val)
        lo.append(lower)
        hi.append(upper)

    for e in range(len(edges)):
        if is_boundary[e]:
            add_row([(t, 1.0) for t, _ in incid[e]], 1.0, 1.0)
        else:
            add_row([(t, float(side)) for t, side in incid[e]], 0.0, 0.0)

    zl = [float(v) for v in z]
    countable = _countable(g.boundary_mask, boundary_minima)
    integrality = np.ones(m)
    upper = np.ones(m)
    cost = np.zeros(m)
    scale = 1.0
    ranks = None
    if objective == "minima":
        counted = [v for v in range(n) if countable[v]]
        lower_edges = {v: [] for v in counted}
        for e, (u, v) in enumerate(edges):
            high = v if (zl[u], u) < (zl[v], v) else u  # the higher end has a lower neighbour
            if high in lower_edges:
                lower_edges[high].append(e)
        for q, v in enumerate(counted):
            entries = [(m + q, 1.0)]
            for e in lower_edges[v]:
                entries += [(t, 1.0) for t in presence(e)]
            add_row(entries, 1.0, np.inf)  # y_v >= 1 - sum of X_e over edges to lower vertices
        cost = np.concatenate([cost, np.ones(len(counted))])
        integrality = np.concatenate([integrality, np.ones(len(counted))])
        upper = np.concatenate([upper, np.ones(len(counted))])
    elif objective == "length":
        xy = g.xy
        length = [math.hypot(xy[u, 0] - xy[v, 0], xy[u, 1] - xy[v, 1]) for u, v in edges]
        perimeter = math.fsum(length[e] for e in range(len(edges)) if is_boundary[e])
        scale = 1e3 / perimeter  # keeps HiGHS' absolute gap (1e-6) far below 1e-9 relative
        for e in range(len(edges)):
            w = length[e] * scale * (1.0 if is_boundary[e] else 0.5)  # interior: 2 triangles
            for t, _ in incid[e]:
                cost[t] += w
    elif objective in BOTTLENECKS:
        keys = [_triangle_key(g.P, t, objective) for t in tris.tolist()]
        distinct = sorted(set(keys))
        rank_of = {key: r for r, key in enumerate(distinct)}
        ranks = np.array([rank_of[key] for key in keys], dtype=np.int64)
        for t in range(m):  # bottleneck T >= rank_t x_t
            add_row([(m, 1.0), (t, -float(ranks[t]))], 0.0, np.inf)
        cost = np.concatenate([cost, [1.0]])
        integrality = np.concatenate([integrality, [1.0]])
        upper = np.concatenate([upper, [float(max(len(distinct) - 1, 0))]])
    elif objective == "max_degree":
        at = {v: {} for v in range(n)}  # vertex -> {triangle: its coefficient in the degree}
        for e, (u, v) in enumerate(edges):
            for t in presence(e):
                for w in (u, v):
                    at[w][t] = at[w].get(t, 0) + 1  # a triangle can be left of both sides at w
        for v in range(n):  # T >= sum of X_e over the candidate edges e at v
            add_row([(m, 1.0)] + [(t, -float(c)) for t, c in at[v].items()], 0.0, np.inf)
        cost = np.concatenate([cost, [1.0]])
        integrality = np.concatenate([integrality, [1.0]])
        upper = np.concatenate([upper, [float(n - 1)]])
    elif objective in PAIR_OBJECTIVES:
        # Pairs (t left, t' right) of every non-boundary candidate edge u < v: t = (u, v, w) and
        # t' = (v, u, a) (CCW); both chosen exactly when u-v is an interior edge between them.
        pairs, tri_list = [], tris.tolist()
        for e, (u, v) in enumerate(edges):
            if is_boundary[e]:
                continue
            left = [t for t, side in incid[e] if side > 0]
            right = [t for t, side in incid[e] if side < 0]
            for t in left:
                (w,) = [c for c in tri_list[t] if c not in (u, v)]
                for r in right:
                    (a,) = [c for c in tri_list[r] if c not in (u, v)]
                    pairs.append((t, r, u, v, w, a))
        if objective == "convex_edges":
            # Continuous w_p in [0, 1] with w_p >= x_t + x_t' - 1 for the NON-convex pairs only
            # (a convex pair would cost nothing), sum of w_p minimised: at 0/1 x each w_p is
            # pushed down to x_t x_t', so the sum is the number of non-convex interior edges.
            Z = _exact_heights(z)
            bad = [p for p in pairs if not _is_convex(g.P, Z, *p[2:])]
            for q, (t, r, *_) in enumerate(bad):
                add_row([(m + q, 1.0), (t, -1.0), (r, -1.0)], -1.0, np.inf)
            cost = np.concatenate([cost, np.ones(len(bad))])
            integrality = np.concatenate([integrality, np.zeros(len(bad))])
            upper = np.concatenate([upper, np.ones(len(bad))])
        else:
            # Pairs ranked by their exact ratio (equal ratio, equal rank; rank 0 is ratio 1,
            # also the key without interior edges); integer T >= rank (x_t + x_t' - 1).
            ratios = [_area_ratio(g.P, (u, v, w), (v, u, a)) for _, _, u, v, w, a in pairs]
            distinct = sorted(set(ratios) | {Fraction(1)})
            rank_of = {key: r for r, key in enumerate(distinct)}
            for (t, r, *_), ratio in zip(pairs, ratios):
                rank = float(rank_of[ratio])
                if rank > 0:
                    add_row([(m, 1.0), (t, -rank), (r, -rank)], -rank, np.inf)
            cost = np.concatenate([cost, [1.0]])
            integrality = np.concatenate([integrality, [1.0]])
            upper = np.concatenate([upper, [float(len(distinct) - 1)]])
    nvar = len(cost)

    A = scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(len(lo), nvar))
    res = scipy.optimize.milp(
        cost, integrality=integrality, bounds=scipy.optimize.Bounds(np.zeros(nvar), upper),
        constraints=[scipy.optimize.LinearConstraint(A, np.array(lo), np.array(hi))],
        options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    if res.status == 2:
        return None, None
    if res.status != 0 or res.x is None:
        raise RuntimeError(f"MILP did not prove optimality: status {res.status}: {res.message}")
    x = res.x
    # As in orderk_oracle: presolve is off (scipy 1.10 was seen to return points off the 0/1
    # bounds with it) and the point is checked before it is trusted.
    if (np.abs(x - np.round(x)) > 1e-6).any() or x.min() < -1e-6 or (x - upper).max() > 1e-6:
        raise RuntimeError("MILP returned a point outside its integer bounds")
    chosen = tris[x[:m] > 0.5]
    check_polygon_triangulation(g.xy, g.edges, chosen)
    if objective is None:
        return 0, chosen
    key = _key(g.xy, g.pts, z, chosen, objective, countable)
    if objective in ("minima", "max_degree"):
        assert key == round(res.fun), (key, res.fun)
    elif objective == "length":
        assert abs(key - res.fun / scale) <= 1e-7 * max(1.0, key), (key, res.fun / scale)
    elif objective == "convex_edges":
        # Interior edges of every triangulation: (3 (2 n - b + 2 h - 2) - b) / 2.
        interior = (3 * (2 * n - len(g.edges) + 2 * g.n_holes - 2) - len(g.edges)) // 2
        assert -key == interior - round(res.fun), (-key, interior, res.fun)
    else:
        assert rank_of[key] == round(res.fun), (rank_of[key], res.fun)
    if info is not None:
        info.update(n=n, k=k, triangles=m, edges=len(edges), rows=len(lo), variables=nvar,
                    seconds=time.perf_counter() - t0,
                    orders=orders[x[:m] > 0.5] if m else orders)
    return key, chosen


def _heights(z, n):
    z = np.ascontiguousarray(z, dtype=np.float64).reshape(-1)
    if len(z) != n:
        raise ValueError(f"z has {len(z)} values for {n} points")
    if np.isnan(z).any():
        raise ValueError("z must not be NaN")
    return z


def polygon_ilp_optimum(outer, holes, inner, z, k, objective, boundary_minima=False,
                        time_limit=60, info=None):
    """Optimal order-k triangulation of the polygon by a 0/1 program over its admissible
    triangles (HiGHS via ``scipy.optimize.milp``, no presolve, relative gap 0).

    Variables ``x_t`` per admissible triangle (CCW). Constraints: every boundary edge (region on
    its left) has its triangles -- all on the region side -- sum to 1; every other candidate edge
    u < v has (triangles on its left) = (triangles on its right). Exact by the winding argument
    of ``orderk_oracle.ilp_optimum``: candidate edges are sides of empty triangles, so they never
    overlap; the number of chosen triangles covering a point changes across an edge by (left
    sum - right sum): 0 across a non-boundary edge and 1 when entering the region across a
    boundary edge (no admissible triangle is outside the region), and the region's interior is
    connected, so every point of the region is covered exactly once.

    Objectives: ``"minima"``: binary ``y_v`` per counted vertex with ``y_v + sum X_e >= 1`` over
    candidate edges from v to a lower vertex (``X_e`` = presence of e). ``"length"``: each
    triangle costs its side lengths, halved for non-boundary sides. Bottlenecks: the admissible
    triangles are ranked by their exact key (equal keys, equal rank) and ``T >= rank_t x_t``
    with ``T`` minimised; the optimum's measure is then recomputed from its triangles.
    ``"max_degree"``: integer ``T >= sum X_e`` over the candidate edges e at each vertex.
    Pair objectives, over the pairs (t left, t' right) of each non-boundary candidate edge:
    ``"convex_edges"`` minimises the sum of continuous ``w_tt' >= x_t + x_t' - 1`` (in [0, 1])
    over the non-convex pairs, i.e. the non-convex interior edges (the number of interior edges
    is fixed); ``"area_ratio"`` ranks the pairs by their exact ratio (rank 0 = ratio 1) and
    minimises an integer ``T >= rank_tt' (x_t + x_t' - 1)``. Each optimum is recomputed exactly
    from the chosen triangles and compared with the solver's.

    Returns ``(value, triangles)`` (value as in :func:`polygon_objective_value`), or
    ``(None, None)`` when no order-k triangulation exists. The triangulation is checked exactly
    (:func:`check_polygon_triangulation`) and its value recomputed before it is returned.
    Raises RuntimeError when HiGHS does not prove optimality (e.g. the time limit).
    """
    _check_objective(objective)
    g = PolygonGeometry(outer, holes, inner)
    z = _heights(z, g.n)
    if int(k) < 0:
        raise ValueError("k must be >= 0")
    key, chosen = _solve(g, z, int(k), objective, boundary_minima, time_limit, info)
    if key is None:
        return None, None
    return _value(key, objective, g.pts.D), chosen


def smallest_order(outer, holes, inner, time_limit=60):
    """Smallest k for which the polygon has an order-k triangulation (k = 0, 1, 2, ... by ILP
    feasibility; some k <= n - 3 always works, as every order is at most n - 3)."""
    g = PolygonGeometry(outer, holes, inner)
    for k in range(max(g.n - 2, 1)):
        if _solve(g, np.zeros(g.n), k, None, False, time_limit)[0] is not None:
            return k
    raise AssertionError("no triangulation at k = n - 3: the polygon must be invalid")


# ----------------------------------------------------------------------------------------------
# Exhaustive enumeration (independent of the ILP and of _admissible)
# ----------------------------------------------------------------------------------------------
def _enumerate(g, k):
    adm = _naive_admissible(g, k)
    # g.P: exact integers (common power-of-two scale): every sign is scale-free
    yield from ko.enumerate_tilings(adm, g.P, g.edges, 2 * g.n - len(g.edges) + 2 * g.n_holes - 2)


def enumerate_polygon_triangulations(outer, holes, inner, k, max_n=12):
    """Yield every order-k triangulation of the polygon exactly once (lists of CCW triples).

    Search: ``open`` holds directed edges whose left side still needs a triangle, initially the
    boundary edges. The smallest open edge is closed by each admissible triangle on its left in
    turn (admissible from the definitions, containment by the corner-cone test); its
    other sides close open edges or open their reverses. A candidate is pruned when it reuses a
    directed edge or a side properly crosses a chosen side. A finished set (nothing open) has
    every side matched by its reverse or a boundary edge, so it tiles the region by the winding
    argument; the triangle count is checked against 2 n - b + 2 h - 2.
    """
    g = PolygonGeometry(outer, holes, inner)
    if g.n > max_n:
        raise ValueError(f"enumeration is for small inputs (n={g.n} > max_n={max_n})")
    yield from _enumerate(g, int(k))


def enumerate_polygon_optimum(outer, holes, inner, z, k, objective, boundary_minima=False,
                              max_n=12):
    """Optimum over all order-k triangulations by exhaustive enumeration: ``(value, triangles)``
    (the first triangulation found among equal keys) or ``(None, None)`` when there is none."""
    _check_objective(objective)
    g = PolygonGeometry(outer, holes, inner)
    if g.n > max_n:
        raise ValueError(f"enumeration is for small inputs (n={g.n} > max_n={max_n})")
    z = _heights(z, g.n)
    countable = _countable(g.boundary_mask, boundary_minima)
    best, best_tris = None, None
    for tris in _enumerate(g, int(k)):
        key = _key(g.xy, g.pts, z, tris, objective, countable)
        if best is None or key < best:
            best, best_tris = key, tris
    if best is None:
        return None, None
    best_tris = np.array(best_tris, dtype=np.int64)
    check_polygon_triangulation(g.xy, g.edges, best_tris)
    return _value(best, objective, g.pts.D), best_tris


# ----------------------------------------------------------------------------------------------
# Generators for tests (numpy Generator rng; every result passes PolygonGeometry's validation)
# ----------------------------------------------------------------------------------------------
def _valid(outer, holes=(), inner=()):
    try:
        PolygonGeometry(outer, holes, inner)
        return True
    except ValueError:
        return False


def _sorted_angles(rng, m, max_gap=0.8 * math.pi, min_gap=0.15):
    while True:
        gaps = rng.dirichlet(np.ones(m)) * 2 * math.pi
        if gaps.max() < max_gap and gaps.min() > min_gap:
            return rng.random() * 2 * math.pi + np.cumsum(gaps)


def random_simple_polygon(rng, m, radius=(0.35, 1.0), centre=(0.0, 0.0)):
    """Star-shaped polygon around ``centre``: m vertices at increasing angles (gaps below pi,
    so the ring is simple) with random radii; counter-clockwise."""
    while True:
        th = _sorted_angles(rng, m)
        r = rng.uniform(radius[0], radius[1], size=m)
        ring = np.asarray(centre) + np.stack([r * np.cos(th), r * np.sin(th)], axis=1)
        if _valid(ring):
            return ring


def convex_polygon(rng, m, centre=(0.0, 0.0)):
    """Strictly convex m-gon: points at random angles on a random rotated ellipse (not a
    circle, so not all cocircular), counter-clockwise."""
    while True:
        th = _sorted_angles(rng, m)
        b, phi = rng.uniform(0.5, 0.9), rng.random() * math.pi
        e = np.stack([np.cos(th), b * np.sin(th)], axis=1)
        rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        ring = np.asarray(centre) + e @ rot.T
        P = oracle.exact_points(ring)
        if all(_orient(P[q], P[(q + 1) % m], P[(q + 2) % m]) > 0 for q in range(m)) \
                and _valid(ring):
            return ring


def comb_polygon(rng, teeth=2):
    """Very non-convex comb: a bar at the bottom with ``teeth`` teeth of width 1 pointing up,
    separated by bays of width 1 (4 * teeth vertices in all); every vertex is jittered a little
    so that nothing is exactly collinear or cocircular."""
    while True:
        ring = [(0.0, 0.0), (2.0 * teeth - 1, 0.0)]
        heights = rng.uniform(2.0, 4.0, size=teeth)
        for i in range(teeth - 1, -1, -1):  # right to left along the top
            ring += [(2.0 * i + 1, heights[i]), (2.0 * i, heights[i])]
            if i > 0:
                ring += [(2.0 * i, 1.0), (2.0 * i - 1, 1.0)]
        ring = np.array(ring) + rng.uniform(-0.15, 0.15, size=(len(ring), 2))
        if _valid(ring):
            return ring


def collinear_run_polygon(rng, variant=None):
    """Polygon whose boundary has runs of >= 3 exactly collinear vertices.

    Variant 0: rectangle with extra vertices on its sides (axis-parallel sides stay exactly
    collinear under the common scale and offset applied afterwards). Variant 1: L shape with
    extra vertices on its long sides (likewise). Variant 2: a trapezoid on small integers with
    a slanted side through lattice points."""
    variant = int(rng.integers(3)) if variant is None else variant
    if variant == 2:
        s = int(rng.integers(1, 3))
        ring = np.array([(0, 0), (6, 0), (6, 1), (4, 2), (2, 3), (0, 4)], dtype=np.float64)
        ring[:, 0] *= s
        return ring
    while True:
        w, h = int(rng.integers(3, 7)), int(rng.integers(2, 5))
        if variant == 0:
            bottom = sorted(rng.choice(np.arange(1, w), size=int(rng.integers(1, 3)),
                                       replace=False).tolist()) if w > 2 else []
            right = sorted(rng.choice(np.arange(1, h), size=1).tolist())
            top = sorted(rng.choice(np.arange(1, w), size=int(rng.integers(0, 2)),
                                    replace=False).tolist(), reverse=True)
            ring = ([(0, 0)] + [(x, 0) for x in bottom] + [(w, 0)] + [(w, y) for y in right]
                    + [(w, h)] + [(x, h) for x in top] + [(0, h)])
        else:
            # L: bar of height 1 along the bottom, column of width 1 on the left.
            bottom = sorted(rng.choice(np.arange(1, w), size=int(rng.integers(1, min(w, 4))),
                                       replace=False).tolist())
            left = sorted(rng.choice(np.arange(1, h), size=int(rng.integers(1, min(h, 3))),
                                     replace=False).tolist(), reverse=True)
            ring = ([(0, 0)] + [(x, 0) for x in bottom]
                    + [(w, 0), (w, 1), (1, 1), (1, h), (0, h)] + [(0, y) for y in left])
        ring = np.array(ring, dtype=np.float64)
        ring = ring * rng.uniform(0.5, 2.0) + rng.uniform(-10, 10, size=2)
        if _valid(ring):
            return ring


def bay_polygon(rng=None, length=8.0, width=1.0, gap=1.0, middle=0.5, jitter=0.0):
    """A "C" hook: two horizontal arms of ``width`` and ``length`` joined by a column on the left,
    with a bay of height ``gap`` between them that opens to the right; the upper arm's lower
    side has an extra vertex at ``middle * length``. That vertex is across the bay from the lower
    arm, yet inside the circumcircle of both triangles on the lower arm's far end, so there is no
    order-0 triangulation. With ``rng``, the sizes are drawn at random (around the defaults) and
    every vertex is jittered by up to ``jitter`` (default 0.05). Counter-clockwise, 9 vertices."""
    if rng is not None:
        length, width = rng.uniform(6.0, 9.0), rng.uniform(0.6, 1.2)
        gap, middle = rng.uniform(0.5, 1.5), rng.uniform(0.35, 0.65)
        jitter = jitter or 0.05
    L, w, g = float(length), float(width), float(width + gap)
    ring = np.array([(0, 0), (L, 0), (L, w), (w, w), (w, g), (middle * L, g), (L, g),
                     (L, g + w), (0, g + w)], dtype=np.float64)
    if jitter:
        if rng is None:
            raise ValueError("jitter needs rng")
        ring = ring + rng.uniform(-jitter, jitter, size=ring.shape)
    if not _valid(ring):
        raise ValueError("invalid bay polygon (jitter too large?)")
    return ring


def polygon_with_hole(rng, m_outer=None, m_hole=None):
    """Star-shaped or convex outer ring (radius about 1 around the origin) and one small convex
    hole ring near the centre."""
    m_outer = int(rng.integers(4, 6)) if m_outer is None else m_outer
    m_hole = int(rng.integers(3, 5)) if m_hole is None else m_hole
    while True:
        outer = (random_simple_polygon(rng, m_outer, radius=(0.7, 1.0)) if rng.random() < 0.5
                 else convex_polygon(rng, m_outer))
        hole = 0.25 * convex_polygon(rng, m_hole) + rng.uniform(-0.05, 0.05, size=2)
        if _valid(outer, [hole]):
            return outer, [hole]


def points_inside(rng, outer, holes=(), count=1, margin=0.05):
    """``count`` random points strictly inside the region, at least ``margin`` times the
    bounding-box diagonal away from the boundary (shapely float test with that margin, then the
    exact test), distinct from each other and from the vertices."""
    from shapely.geometry import Point, Polygon
    outer = np.asarray(outer, dtype=np.float64)
    holes = [np.asarray(h, dtype=np.float64) for h in holes]
    lo, hi = outer.min(axis=0), outer.max(axis=0)
    shrunk = Polygon(outer, holes).buffer(-margin * float(np.hypot(*(hi - lo))))
    pts = []
    for _ in range(100000):
        if len(pts) == count:
            break
        p = lo + rng.random(2) * (hi - lo)
        if shrunk.contains(Point(p)) and all((p != q).any() for q in pts) \
                and _valid(outer, holes, pts + [p]):
            pts.append(p)
    else:
        raise ValueError("could not place the points (region too thin for the margin?)")
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def terrain_polygon(path, rng, n_inner, n_window=None):
    """A small polygon cut from real terrain: the window of ``n_window`` nearest points around a
    random data point (``orderk_oracle.terrain_window``; by default the smallest window from
    ``n_inner + 6`` up that works); the outer ring is the window's convex
    hull (collinear hull points included) with one hull edge a-b dented inwards through the
    nearest window point p with an empty triangle a-p-b, so the ring is simple and non-convex;
    ``n_inner`` of the window points strictly inside become the inner points. Every vertex is a
    data point, so z is real. Returns ``(outer, holes=[], inner, z)``."""
    for attempt in range(200):
        # Without n_window: start small and widen every 20 failed attempts (on grids a small
        # window is mostly hull).
        size = n_window if n_window is not None else n_inner + 6 + 2 * (attempt // 20)
        xy, zw = ko.terrain_window(path, size, rng)
        pts = oracle.exact_points(xy)
        P = [pts[i] for i in range(len(xy))]
        hull = oracle.convex_hull(xy, pts)
        rest = [i for i in range(len(xy)) if i not in set(hull)]
        q = int(rng.integers(len(hull)))
        a, b = hull[q], hull[(q + 1) % len(hull)]
        mid = (xy[a] + xy[b]) / 2
        ring = list(hull)
        for p in sorted(rest, key=lambda i: float(np.hypot(*(xy[i] - mid)))):
            def in_closed_apb(r):  # r in the closed triangle a, b, p (CCW: a -> b -> p)
                return (_orient(P[a], P[b], P[r]) >= 0 and _orient(P[b], P[p], P[r]) >= 0
                        and _orient(P[p], P[a], P[r]) >= 0)

            if _orient(P[a], P[b], P[p]) > 0 and not any(
                    in_closed_apb(r) for r in range(len(xy)) if r not in (a, b, p)):
                ring.insert(q + 1, p)
                break
        else:
            continue
        try:
            g = PolygonGeometry(xy[ring])
        except ValueError:
            continue
        candidates = [i for i in range(len(xy)) if i not in set(ring)
                      and not g.on_boundary(P[i]) and g.in_region(P[i])]
        if len(candidates) < n_inner:
            continue
        inner = sorted(rng.choice(candidates, size=n_inner, replace=False).tolist())
        return xy[ring], [], xy[inner], np.concatenate([zw[ring], zw[inner]])
    raise ValueError(f"{path}: no terrain polygon found")
