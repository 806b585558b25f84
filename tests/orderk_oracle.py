"""Exact, independent test oracle for optimal order-k Delaunay triangulations (pure Python).

Nothing here is shared with the product (``optimal_tin`` is never imported); the exact predicates,
exact coordinates and the triangulation check come from ``tests/oracle.py``.

Contract (all geometric decisions exact)
----------------------------------------
* ``xy``: float64 ``(n, 2)``, distinct points, not all collinear. Coordinates are turned into
  Python integers by one common power-of-two scale (``oracle.exact_points``), so every orientation
  and in-circle sign is the sign of the exact rational determinant.
* Order of a triangle: number of input points STRICTLY inside its circumcircle.
* Admissible triangle: three non-collinear input points, no other input point in the closed
  triangle, order <= k.
* Triangulation: admissible triangles with disjoint interiors covering the convex hull (then every
  input point is a vertex, since every point lies in some closed triangle, which is empty).
* Local minimum: vertex v whose every neighbour u is higher in the strict order (z, index). Hull
  vertices (every point on the hull boundary, also in the middle of a hull edge) only count with
  ``hull_minima=True``.
* Objectives: ``"minima"`` (number of local minima) and ``"length"`` (``math.fsum`` of
  ``math.hypot`` over the undirected edges); both are minimised.

Public functions
----------------
admissible_triangles(xy, k) -> (triangles (m, 3) CCW int64, orders (m,) int64)
ilp_optimum(xy, z, k, objective, hull_minima=False, time_limit=60, *, crossing_constraints=False,
            info=None) -> (value, triangles)
enumerate_triangulations(xy, k, max_n=12) -> iterator over triangulations (lists of CCW triples)
enumerate_optimum(xy, z, k, objective, hull_minima=False, max_n=12) -> (value, triangles)
objective_value(xy, z, triangles, objective, hull_minima=False) -> value
random_points(rng, n), grid_points(nx, ny, holes=()), cocircular_points(...),
clustered_points(rng, n), terrain_window(path, n, rng)
"""
import glob
import itertools
import math
import os
import sys
import time

import numpy as np
import scipy.optimize
import scipy.sparse
from scipy.spatial import cKDTree

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
if TESTS_DIR not in sys.path:  # usable outside pytest too
    sys.path.insert(0, TESTS_DIR)
import oracle  # noqa: E402

OBJECTIVES = ("minima", "length")
TERRAIN = os.path.normpath(os.path.join(TESTS_DIR, "..", "..", "shared", "data", "terrain"))


# ----------------------------------------------------------------------------------------------
# Input checks and exact geometry of one point set
# ----------------------------------------------------------------------------------------------
def _as_points(xy):
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy must have shape (n, 2), got {xy.shape}")
    if not np.isfinite(xy).all():
        raise ValueError("xy must be finite")
    return xy


def _as_heights(z, n):
    z = np.ascontiguousarray(z, dtype=np.float64).reshape(-1)
    if len(z) != n:
        raise ValueError(f"z has {len(z)} values for {n} points")
    if np.isnan(z).any():
        raise ValueError("z must not be NaN")
    return z


def _check_objective(objective):
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


def _hull_edges(hull):
    """Directed CCW edges between consecutive hull points (collinear ones included)."""
    h = len(hull)
    return [(int(hull[q]), int(hull[(q + 1) % h])) for q in range(h)]


def _orientation_table(pts):
    """Exact orientation sign of every ordered triple as an int8 array ``S[i, j, l]``.

    All C(n, 3) determinants are evaluated on the exact Python integers (numpy object arrays,
    no floating point at all); the other five permutations follow by antisymmetry.
    """
    n = len(pts)
    X = np.array([pts[i][0] for i in range(n)], dtype=object)
    Y = np.array([pts[i][1] for i in range(n)], dtype=object)
    trip = np.array(list(itertools.combinations(range(n), 3)), dtype=np.int64).reshape(-1, 3)
    I, J, L = trip[:, 0], trip[:, 1], trip[:, 2]
    det = (X[J] - X[I]) * (Y[L] - Y[I]) - (Y[J] - Y[I]) * (X[L] - X[I])
    s = (det > 0).astype(np.int8) - (det < 0).astype(np.int8)
    S = np.zeros((n, n, n), dtype=np.int8)
    for a, b, c, sign in ((I, J, L, s), (J, L, I, s), (L, I, J, s),
                          (J, I, L, -s), (I, L, J, -s), (L, J, I, -s)):
        S[a, b, c] = sign
    return S, trip, s


def _incircle_int(a, b, c, d):
    """Exact in-circle sign on integer points (+1: d inside the circle of CCW a, b, c)."""
    adx, ady = a[0] - d[0], a[1] - d[1]
    bdx, bdy = b[0] - d[0], b[1] - d[1]
    cdx, cdy = c[0] - d[0], c[1] - d[1]
    det = ((adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
           + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
           + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady))
    return (det > 0) - (det < 0)


def _incircle_float_classes(xy, tris):
    """Float in-circle determinants of every (CCW triangle, point) pair with a certified sign.

    Returns ``(inside, unsure)`` boolean arrays ``(m, n)``. ``inside`` is True only where the
    float determinant exceeds 1e-12 times its permanent; Shewchuk's static error bound for this
    very expression (differences rounded first) is (10 + 96 eps) eps ~ 1.1e-15 times the
    permanent (eps = 2^-53), so the sign is then certainly positive. Symmetrically a value below -1e-12 * permanent is certainly
    outside. Everything else -- near zero, overflow, values near underflow, the triangle's own
    vertices -- is ``unsure`` and is decided exactly by the caller.
    """
    a, b, c = xy[tris[:, 0]][:, None, :], xy[tris[:, 1]][:, None, :], xy[tris[:, 2]][:, None, :]
    det, permanent = oracle.float_incircle(a, b, c, xy[None, :, :])
    with np.errstate(all="ignore"):
        safe = np.isfinite(det) & np.isfinite(permanent) & (permanent > 1e-250)
        bound = 1e-12 * permanent
        inside = safe & (det > bound)
        outside = safe & (det < -bound)
    return inside, ~(inside | outside)


def admissible_triangles(xy, k, _geometry=False):
    """All admissible order-<=k triangles of ``xy`` and their orders (exact).

    Brute force over all triples: the orientation of every triple is computed exactly in
    integers; emptiness of the closed triangle is then pure sign logic on that table. Orders use a
    float in-circle filter whose sign is only trusted when certified (see
    :func:`_incircle_float_classes`); every uncertain pair is decided in exact integers. A triangle
    is dropped early only when more than ``k`` points are *certainly* strictly inside.

    Returns ``(triangles, orders)``: int64 ``(m, 3)`` counter-clockwise triples starting at the
    smallest index, sorted lexicographically, and their int64 orders.
    """
    xy = _as_points(xy)
    k = int(k)
    if k < 0:
        raise ValueError("k must be >= 0")
    pts = oracle.exact_points(xy)
    hull = oracle.convex_hull(xy, pts)  # raises on duplicates / all collinear
    n = len(xy)
    S, trip, s = _orientation_table(pts)

    keep = s != 0
    trip, s = trip[keep], s[keep]
    # Counter-clockwise with the smallest index first: (i, j, l) or (i, l, j).
    A = trip[:, 0]
    B = np.where(s > 0, trip[:, 1], trip[:, 2])
    C = np.where(s > 0, trip[:, 2], trip[:, 1])

    # Closed-triangle emptiness: p is in the closed CCW triangle abc iff it is on the left of or
    # on all three edge lines. The vertices themselves satisfy that and are masked out.
    empty = np.empty(len(A), dtype=bool)
    rows = np.arange(len(A))
    for lo in range(0, len(A), 20000):
        sl = slice(lo, lo + 20000)
        a, b, c = A[sl], B[sl], C[sl]
        inside = (S[a, b, :] >= 0) & (S[b, c, :] >= 0) & (S[c, a, :] >= 0)
        r = rows[sl] - lo
        inside[r, a] = inside[r, b] = inside[r, c] = False
        empty[sl] = ~inside.any(axis=1)
    tris = np.stack([A[empty], B[empty], C[empty]], axis=1)

    orders = np.zeros(len(tris), dtype=np.int64)
    ok = np.zeros(len(tris), dtype=bool)
    for lo in range(0, len(tris), 4000):
        chunk = tris[lo:lo + 4000]
        inside, unsure = _incircle_float_classes(xy, chunk)
        certain = inside.sum(axis=1)
        for r, t in enumerate(chunk.tolist()):
            if certain[r] > k:  # already too many points surely inside: not admissible
                continue
            count = int(certain[r])
            pa, pb, pc = pts[t[0]], pts[t[1]], pts[t[2]]
            for p in np.flatnonzero(unsure[r]).tolist():
                if p in t:
                    continue
                if _incircle_int(pa, pb, pc, pts[p]) > 0:
                    count += 1
                    if count > k:
                        break
            if count <= k:
                ok[lo + r] = True
                orders[lo + r] = count
    tris, orders = tris[ok], orders[ok]
    order = np.lexsort((tris[:, 2], tris[:, 1], tris[:, 0]))
    tris, orders = tris[order].astype(np.int64), orders[order]
    if _geometry:
        return tris, orders, {"pts": pts, "hull": hull, "S": S, "n": n}
    return tris, orders


# ----------------------------------------------------------------------------------------------
# Objective
# ----------------------------------------------------------------------------------------------
def _edges_of(triangles):
    edges = set()
    for a, b, c in np.asarray(triangles, dtype=np.int64).reshape(-1, 3).tolist():
        for u, v in ((a, b), (b, c), (c, a)):
            edges.add((u, v) if u < v else (v, u))
    return edges


def _objective_from_edges(xy, z, edges, objective, countable):
    if objective == "length":
        return math.fsum(math.hypot(float(xy[u, 0]) - float(xy[v, 0]),
                                    float(xy[u, 1]) - float(xy[v, 1])) for u, v in edges)
    # Minima: v is a local minimum when no neighbour is lower in (z, index).
    has_lower = set()
    seen = set()
    for u, v in edges:
        seen.add(u)
        seen.add(v)
        lo = u if (z[u], u) < (z[v], v) else v
        hi = v if lo == u else u
        has_lower.add(hi)
    return sum(1 for v in seen if countable[v] and v not in has_lower)


def objective_value(xy, z, triangles, objective, hull_minima=False):
    """Objective of a triangulation given as triangles (``"minima"``: int, ``"length"``: float).

    Hull membership is exact (collinear boundary points are hull vertices). The triangulation is
    not validated here; use ``oracle.check_triangulation`` for that.
    """
    _check_objective(objective)
    xy = _as_points(xy)
    z = _as_heights(z, len(xy))
    countable = np.ones(len(xy), dtype=bool) if hull_minima else ~oracle.hull_mask(xy)
    return _objective_from_edges(xy, [float(v) for v in z], _edges_of(triangles), objective,
                                 countable)


# ----------------------------------------------------------------------------------------------
# Integer linear program
# ----------------------------------------------------------------------------------------------
def ilp_optimum(xy, z, k, objective, hull_minima=False, time_limit=60, *,
                crossing_constraints=False, info=None):
    """Optimal order-k triangulation by a 0/1 program over all admissible triangles (HiGHS).

    Variables: ``x_t`` in {0, 1} per admissible triangle t (all counter-clockwise); for
    ``"minima"`` also ``y_v`` in {0, 1} per countable vertex.

    Constraints:
    * hull edge (u, v) (consecutive hull points, CCW, collinear points included): the triangles
      having the directed edge (u, v), i.e. lying on its inner side, sum to 1;
    * every other candidate edge {u, v}, u < v: (triangles on its left) - (on its right) = 0;
    * optionally (``crossing_constraints``) left-sum <= 1 and X_e + X_f <= 1 for properly crossing
      candidate edges -- redundant, see below; offered only to cross-check that claim.

    Why this is exact. Take any x >= 0 satisfying the edge constraints and let
    ``m(p) = sum_t x_t [p in interior(t)]`` for points p on no candidate edge. Candidate edges
    contain no input point in their relative interior (they are sides of empty triangles), so two
    distinct candidate edges never overlap and a generic point q of a candidate edge e lies on the
    boundary of exactly the triangles having e as a side. Crossing e at q from its right to its
    left therefore changes m by (left sum - right sum) of e: 0 for a non-hull edge, while across a
    hull edge m jumps from 0 (outside the hull, where no triangle is) to the inner sum 1. As every
    triangle is counter-clockwise (counts +1) and generic paths avoid vertices, m = 1 on the whole
    hull interior: the chosen triangles cover the hull exactly once, i.e. have disjoint interiors
    and union equal to the hull -- a triangulation (each input point lies in some closed, empty
    chosen triangle, hence is a vertex). Conversely every triangulation by admissible triangles
    satisfies the constraints (interior edges have one triangle on each side, hull edges one
    inside). The same argument shows m(p) >= X_e + X_f near a crossing of e and f, so the crossing
    and <= 1 constraints are implied even for the LP relaxation.

    Minima: y_v >= 1 - sum over candidate edges e = {v, u} with u lower than v of X_e, where
    X_e in {0, 1} is the presence of e (inner-side sum for hull edges, left sum otherwise). If v
    has a lower neighbour the right side is <= 0 and minimisation sets y_v = 0; otherwise y_v = 1
    is forced. So sum y_v equals the number of countable local minima. Length: each triangle costs
    the sum of its side lengths, halved for non-hull sides (those have two triangles), so the sum
    of costs is the total edge length. Lengths are scaled so the hull perimeter is 1e3 and the MIP
    relative gap is 0: HiGHS' absolute gap (1e-6) is then far below 1e-9 of the objective.

    The solution is rounded, verified exactly (``oracle.check_triangulation`` plus admissibility
    by construction), and the objective is recomputed from the triangles; that value is returned.
    Raises RuntimeError when HiGHS does not prove optimality (e.g. time limit).
    """
    _check_objective(objective)
    t0 = time.perf_counter()
    xy = _as_points(xy)
    n = len(xy)
    z = _as_heights(z, n)
    zl = [float(v) for v in z]
    tris, orders, geo = admissible_triangles(xy, k, _geometry=True)
    t_adm = time.perf_counter() - t0
    pts, hull = geo["pts"], geo["hull"]
    m = len(tris)
    hull_directed = _hull_edges(hull)
    hull_set = set(hull_directed)
    on_hull = np.zeros(n, dtype=bool)
    on_hull[hull] = True

    # Candidate edges; for each: list of (triangle, +1 left of (u, v) / -1 right), u < v.
    edge_id = {}
    incid = []
    for t, (a, b, c) in enumerate(tris.tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            if (v, u) in hull_set:
                raise AssertionError(f"triangle {t} lies outside the hull edge {(v, u)}")
            key = (u, v) if u < v else (v, u)
            e = edge_id.setdefault(key, len(edge_id))
            if e == len(incid):
                incid.append([])
            incid[e].append((t, 1 if u < v else -1))
    edges = list(edge_id)
    is_hull_edge = [(u, v) in hull_set or (v, u) in hull_set for u, v in edges]
    for d in hull_directed:
        if (min(d), max(d)) not in edge_id:
            raise AssertionError(f"no admissible triangle on hull edge {d}")

    def presence(e):
        """Triangles whose sum is X_e (presence of e): the inner side of a hull edge (the only
        side it has), else the left side of (u, v)."""
        if is_hull_edge[e]:
            return [t for t, _ in incid[e]]
        return [t for t, side in incid[e] if side > 0]

    rows, cols, vals, lo, hi = [], [], [], [], []

    def add_row(entries, lower, upper):
        r = len(lo)
        for col, val in entries:
            rows.append(r)
            cols.append(col)
            vals.append(val)
        lo.append(lower)
        hi.append(upper)

    for e in range(len(edges)):
        if is_hull_edge[e]:
            add_row([(t, 1.0) for t, _ in incid[e]], 1.0, 1.0)
        else:
            add_row([(t, float(side)) for t, side in incid[e]], 0.0, 0.0)
            if crossing_constraints:
                add_row([(t, 1.0) for t in presence(e)], -np.inf, 1.0)
    n_cross = 0
    if crossing_constraints:
        S = geo["S"]
        E = np.array(edges, dtype=np.int64).reshape(-1, 2)
        for p in range(len(E)):
            a, b = E[p]
            c, d = E[p + 1:, 0], E[p + 1:, 1]
            cross = ((S[a, b, c].astype(np.int16) * S[a, b, d] < 0)
                     & (S[c, d, a].astype(np.int16) * S[c, d, b] < 0))
            for q in (np.flatnonzero(cross) + p + 1).tolist():
                add_row([(t, 1.0) for t in presence(p)] + [(t, 1.0) for t in presence(q)],
                        -np.inf, 1.0)
                n_cross += 1

    if objective == "minima":
        countable = [v for v in range(n) if hull_minima or not on_hull[v]]
        nvar = m + len(countable)
        lower_edges = {v: [] for v in countable}
        for e, (u, v) in enumerate(edges):
            hi_v = v if (zl[u], u) < (zl[v], v) else u  # the higher endpoint has a lower neighbour
            if hi_v in lower_edges:
                lower_edges[hi_v].append(e)
        for q, v in enumerate(countable):
            entries = [(m + q, 1.0)]
            for e in lower_edges[v]:
                entries += [(t, 1.0) for t in presence(e)]
            add_row(entries, 1.0, np.inf)
        cost = np.concatenate([np.zeros(m), np.ones(len(countable))])
        scale = 1.0
    else:
        nvar = m
        length = [math.hypot(float(xy[u, 0]) - float(xy[v, 0]), float(xy[u, 1]) - float(xy[v, 1]))
                  for u, v in edges]
        perimeter = math.fsum(length[e] for e in range(len(edges)) if is_hull_edge[e])
        scale = 1e3 / perimeter
        cost = np.zeros(m)
        for e in range(len(edges)):
            w = length[e] * scale * (1.0 if is_hull_edge[e] else 0.5)
            for t, _ in incid[e]:
                cost[t] += w

    A = scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(len(lo), nvar))
    t1 = time.perf_counter()
    res = scipy.optimize.milp(
        cost, integrality=np.ones(nvar), bounds=scipy.optimize.Bounds(0, 1),
        constraints=[scipy.optimize.LinearConstraint(A, np.array(lo), np.array(hi))],
        options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    t_solve = time.perf_counter() - t1
    if res.status != 0 or res.x is None:
        raise RuntimeError(f"MILP did not prove optimality: status {res.status}: {res.message}")
    # HiGHS presolve (scipy 1.10) was seen to return an "optimal" point with x = -1 and 2, so
    # presolve is off and the point is checked against the bounds before it is trusted.
    if np.any(np.abs(res.x - np.round(res.x)) > 1e-6) or res.x.min() < -1e-6 or res.x.max() > 1 + 1e-6:
        raise RuntimeError("MILP returned a point outside the 0/1 bounds")

    chosen = tris[res.x[:m] > 0.5]
    oracle.check_triangulation(xy, chosen, require_delaunay=False, pts=pts)
    value = objective_value(xy, z, chosen, objective, hull_minima)
    solver_value = res.fun / scale
    if objective == "minima":
        if value != round(solver_value):
            raise AssertionError(f"recomputed minima {value} != solver objective {res.fun}")
    elif abs(value - solver_value) > 1e-7 * max(1.0, abs(value)):
        raise AssertionError(f"recomputed length {value!r} != solver objective {solver_value!r}")
    if info is not None:
        info.update(n=n, k=k, triangles=m, edges=len(edges), crossing_rows=n_cross,
                    rows=len(lo), variables=nvar, admissible_seconds=t_adm,
                    solve_seconds=t_solve, total_seconds=time.perf_counter() - t0,
                    mip_gap=getattr(res, "mip_gap", None), orders=orders[res.x[:m] > 0.5])
    return value, chosen


# ----------------------------------------------------------------------------------------------
# Exhaustive enumeration (independent of the ILP and of admissible_triangles)
# ----------------------------------------------------------------------------------------------
def _naive_admissible(F, k):
    """Admissible triangles straight from the definition on Fractions (slow; small n only)."""
    n = len(F)
    out = []
    for i, j, l in itertools.combinations(range(n), 3):
        o = oracle.orient(F[i], F[j], F[l])
        if o == 0:
            continue
        a, b, c = (i, j, l) if o > 0 else (i, l, j)
        others = [p for p in range(n) if p not in (a, b, c)]
        if any(oracle.orient(F[a], F[b], F[p]) >= 0 and oracle.orient(F[b], F[c], F[p]) >= 0
               and oracle.orient(F[c], F[a], F[p]) >= 0 for p in others):
            continue  # a point inside or on the boundary: not empty
        order = sum(oracle.in_circumcircle(F[a], F[b], F[c], F[p]) for p in others)
        if order <= k:
            out.append(((a, b, c), order))
    return out


def _naive_hull_edges(F):
    """Directed CCW hull edges (a, b): every point left of or on line ab, none strictly inside
    the segment ab (so a and b are consecutive hull points)."""
    n = len(F)
    out = []
    for a in range(n):
        for b in range(n):
            if a == b:
                continue
            ok = True
            for p in range(n):
                if p in (a, b):
                    continue
                o = oracle.orient(F[a], F[b], F[p])
                if o < 0:
                    ok = False
                    break
                if o == 0:
                    # p on the line: forbidden when strictly between a and b
                    dot = ((F[p][0] - F[a][0]) * (F[b][0] - F[a][0])
                           + (F[p][1] - F[a][1]) * (F[b][1] - F[a][1]))
                    if 0 < dot < ((F[b][0] - F[a][0]) ** 2 + (F[b][1] - F[a][1]) ** 2):
                        ok = False
                        break
            if ok:
                out.append((a, b))
    return out


def naive_admissible_triangles(xy, k):
    """Same result as :func:`admissible_triangles`, computed from the definition (small n)."""
    xy = _as_points(xy)
    pts = oracle.exact_points(xy)
    F = [pts.fraction(i) for i in range(len(xy))]
    found = sorted(_naive_admissible(F, k))
    tris = np.array([t for t, _ in found], dtype=np.int64).reshape(-1, 3)
    return tris, np.array([o for _, o in found], dtype=np.int64)


def enumerate_triangulations(xy, k, max_n=12):
    """Yield every triangulation of ``xy`` by admissible order-<=k triangles exactly once (each a
    list of CCW index triples).

    Search: ``open`` holds directed edges whose left side still needs a triangle (initially the CCW
    hull edges). The smallest open edge is closed by each admissible triangle on its left in turn;
    the new triangle's other sides are either open already (then closed) or their reverses become
    open. Every triangulation is reached by exactly one sequence of choices. A candidate is pruned
    when it reuses a directed edge or one of its sides properly crosses a chosen side (for empty
    triangles these are the only ways to overlap). Whatever the pruning, a finished set is a
    triangulation by the winding argument of :func:`ilp_optimum` (CCW triangles whose boundary
    chain is the hull boundary cover the hull once); each one's triangle count is checked against
    Euler (2n - h - 2) and :func:`enumerate_optimum` checks its optimum fully.
    """
    xy = _as_points(xy)
    n = len(xy)
    if n > max_n:
        raise ValueError(f"enumeration is for small inputs (n={n} > max_n={max_n})")
    pts = oracle.exact_points(xy)
    F = [pts.fraction(i) for i in range(n)]
    adm = _naive_admissible(F, k)
    hull_edges = _naive_hull_edges(F)
    if len(hull_edges) < 3:
        raise ValueError("all points are collinear")

    yield from enumerate_tilings(adm, F, hull_edges, 2 * n - len(hull_edges) - 2)


def enumerate_tilings(adm, F, start_edges, expected):
    """Yield every set of admissible triangles (``adm``: (CCW triple, order) pairs over the exact
    points ``F``) that closes the directed ``start_edges`` (region on their left), exactly once.

    The smallest open edge (left side still needing a triangle) is closed by each triangle on its
    left in turn; the triangle's other sides close open edges or open their reverses. A candidate
    is pruned when it reuses a directed edge or a side properly crosses a chosen side (for empty
    triangles the only ways to overlap). Each finished set's size is checked against
    ``expected`` (Euler)."""
    on_left = {}  # directed edge -> admissible triangles having it
    und = {}  # undirected edge -> id
    for tri, _ in adm:
        a, b, c = tri
        for d in ((a, b), (b, c), (c, a)):
            on_left.setdefault(d, []).append(tri)
            und.setdefault((min(d), max(d)), len(und))
    keys = list(und)
    crosses = [[] for _ in keys]
    for p, q in itertools.combinations(range(len(keys)), 2):
        (a, b), (c, d) = keys[p], keys[q]
        if len({a, b, c, d}) == 4 and oracle.segments_cross(F[a], F[b], F[c], F[d]):
            crosses[p].append(q)
            crosses[q].append(p)

    blocked = [0] * len(keys)  # number of chosen sides crossing this edge
    open_edges = set(start_edges)
    used, chosen = set(), []

    def search():
        if not open_edges:
            if len(chosen) != expected:
                raise AssertionError(f"closed set of {len(chosen)} triangles, expected {expected}")
            yield list(chosen)
            return
        d0 = min(open_edges)  # deterministic: each tiling is reached exactly once
        for tri in on_left.get(d0, ()):
            a, b, c = tri
            ds = ((a, b), (b, c), (c, a))
            if any(d in used for d in ds):
                continue
            ids = [und[(min(d), max(d))] for d in ds]
            if any(blocked[e] for e in ids):
                continue
            added, removed = [], []
            for d in ds:
                used.add(d)
                if d in open_edges:
                    open_edges.remove(d)
                    removed.append(d)
                else:
                    open_edges.add((d[1], d[0]))
                    added.append((d[1], d[0]))
            new_ids = [e for e, d in zip(ids, ds) if d not in removed]  # sides not seen before
            for e in new_ids:
                for f in crosses[e]:
                    blocked[f] += 1
            chosen.append(tri)
            yield from search()
            chosen.pop()
            for e in new_ids:
                for f in crosses[e]:
                    blocked[f] -= 1
            used.difference_update(ds)
            open_edges.difference_update(added)
            open_edges.update(removed)

    yield from search()


def enumerate_optimum(xy, z, k, objective, hull_minima=False, max_n=12):
    """Optimum over ALL triangulations by admissible triangles, by exhaustive enumeration.

    Independent of the ILP and of :func:`admissible_triangles` (own admissibility and hull from
    the definitions on Fractions). Meant for n <= 9 (allowed up to ``max_n``). Returns
    ``(value, triangles)``; among equal values the first triangulation found is returned.
    """
    _check_objective(objective)
    xy = _as_points(xy)
    n = len(xy)
    zl = [float(v) for v in _as_heights(z, n)]
    pts = oracle.exact_points(xy)
    F = [pts.fraction(i) for i in range(n)]
    countable = np.ones(n, dtype=bool)
    if not hull_minima:
        for a, b in _naive_hull_edges(F):
            countable[a] = countable[b] = False
    best, best_tris, count = None, None, 0
    for tris in enumerate_triangulations(xy, k, max_n=max_n):
        count += 1
        value = _objective_from_edges(xy, zl, _edges_of(tris), objective, countable)
        if best is None or value < best:
            best, best_tris = value, tris
    if best is None:
        raise AssertionError("no triangulation found (there is always the Delaunay one)")
    best_tris = np.array(best_tris, dtype=np.int64)
    oracle.check_triangulation(xy, best_tris, require_delaunay=False)
    return best, best_tris


# ----------------------------------------------------------------------------------------------
# Generators for tests
# ----------------------------------------------------------------------------------------------
def _spans_area(xy):
    try:
        oracle.convex_hull(xy)
        return True
    except ValueError:
        return False


def random_points(rng, n, scale=1.0, offset=(0.0, 0.0)):
    """n distinct uniform random points in ``offset + [0, scale)^2`` (generic position)."""
    while True:
        xy = rng.random((n, 2)) * scale + np.asarray(offset, dtype=np.float64)
        if len(np.unique(xy, axis=0)) == n and _spans_area(xy):
            return xy


def grid_points(nx, ny, holes=(), spacing=1.0, origin=(0.0, 0.0), rng=None):
    """The ``nx * ny`` lattice ``origin + spacing * (i, j)``, row by row (j outer, i inner).

    ``holes``: grid cells ``(i, j)`` (or flat indices ``j * nx + i``) to leave out, or an int: that
    many random cells (needs ``rng``). With power-of-two spacing every cell stays exactly
    cocircular (both diagonals are order 0).
    """
    jj, ii = np.mgrid[0:ny, 0:nx]
    flat = np.stack([ii.ravel(), jj.ravel()], axis=1)
    drop = set()
    if isinstance(holes, (int, np.integer)):
        if rng is None:
            raise ValueError("random holes need rng")
        drop = set(rng.choice(nx * ny, size=int(holes), replace=False).tolist())
    else:
        for h in holes:
            drop.add(int(h[1]) * nx + int(h[0]) if np.ndim(h) else int(h))
    keep = [q for q in range(nx * ny) if q not in drop]
    xy = np.asarray(origin, dtype=np.float64) + spacing * flat[keep].astype(np.float64)
    if not _spans_area(xy):
        raise ValueError("grid with these holes is degenerate")
    return xy


#: The 12 integer points on x^2 + y^2 = 25, counter-clockwise from (5, 0).
CIRCLE25 = np.array([(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3),
                     (-3, -4), (0, -5), (3, -4), (4, -3)], dtype=np.float64)


def cocircular_points(count=12, centre=True, extra=0, rng=None, scale=1.0,
                      offset=(0.0, 0.0)):
    """``count`` of the 12 integer points on the circle x^2 + y^2 = 25 (exactly cocircular;
    a random subset when ``rng`` is given and count < 12, else every 12/count-th), optionally the
    centre, plus ``extra`` uniform random points in the square [-5, 5]^2. Power-of-two ``scale``
    keeps the circle exact; other scales make it only nearly cocircular."""
    if count < 12:
        idx = (np.sort(rng.choice(12, size=count, replace=False)) if rng is not None
               else np.round(np.arange(count) * 12 / count).astype(int))
    else:
        idx = np.arange(12)
    parts = [CIRCLE25[idx]]
    if centre:
        parts.append(np.zeros((1, 2)))
    if extra:
        if rng is None:
            raise ValueError("extra points need rng")
        parts.append(rng.uniform(-5, 5, size=(extra, 2)))
    xy = np.concatenate(parts) * scale + np.asarray(offset, dtype=np.float64)
    if len(np.unique(xy, axis=0)) != len(xy) or not _spans_area(xy):
        raise ValueError("degenerate cocircular set")
    return xy


def clustered_points(rng, n, clusters=3, spread=0.03):
    """n distinct points in a few tight Gaussian clusters inside the unit square."""
    while True:
        centres = rng.random((clusters, 2))
        which = rng.integers(0, clusters, size=n)
        xy = centres[which] + rng.normal(scale=spread, size=(n, 2))
        if len(np.unique(xy, axis=0)) == n and _spans_area(xy):
            return xy


_terrain_cache = {}


def terrain_file(path):
    """Resolve a terrain data set: an ``.xyz`` file, a data set folder, or a folder name under
    ``<repo>/../shared/data/terrain``."""
    if not os.path.exists(path):
        path = os.path.join(TERRAIN, path)
    if os.path.isdir(path):
        files = sorted(glob.glob(os.path.join(path, "*.xyz")))
        if not files:
            raise FileNotFoundError(f"no .xyz file in {path}")
        path = files[0]
    if not os.path.isfile(path):
        raise FileNotFoundError(path)
    return path


def terrain_datasets():
    """Names of the terrain data sets present (folders with an ``.xyz`` file)."""
    return sorted(os.path.basename(os.path.dirname(f))
                  for f in glob.glob(os.path.join(TERRAIN, "*", "*.xyz")))


def _load_terrain(path):
    path = terrain_file(path)
    if path not in _terrain_cache:
        data = np.loadtxt(path, dtype=np.float64, ndmin=2)[:, :3]
        _, first = np.unique(data[:, :2], axis=0, return_index=True)  # distinct xy
        data = data[np.sort(first)]
        _terrain_cache[path] = (data, cKDTree(data[:, :2]))
    return _terrain_cache[path]


def terrain_window(path, n, rng, z_decimals=None):
    """A window of real terrain: the ``n`` points nearest to a random data point of ``path``.

    Returns ``(xy, z)`` with the raw coordinates (large offsets exercise the exact scaling). z ties
    come from the data (integer volcano heights, centimetre LiDAR/grid heights); ``z_decimals``
    rounds z further to create more. Retries until the window is not collinear.
    """
    data, tree = _load_terrain(path)
    if n > len(data):
        raise ValueError(f"{path}: only {len(data)} points")
    for _ in range(100):
        c = data[rng.integers(len(data)), :2]
        _, idx = tree.query(c, k=n)
        idx = np.sort(np.atleast_1d(idx))
        xy, z = data[idx, :2].copy(), data[idx, 2].copy()
        if _spans_area(xy):
            if z_decimals is not None:
                z = np.round(z, z_decimals)
            return xy, z
    raise ValueError(f"{path}: no non-degenerate window of {n} points found")
