"""Exact, independent test oracle for the axis-parallel stabbing number (pure Python + scipy).

Nothing here is shared with the product (``optimal_tin`` is never imported).

* Stabs: the axis-parallel lines through no input point, one per gap between consecutive
  distinct x values (vertical), likewise y; an edge crosses a stab when its ends lie strictly on
  opposite sides. Decided by comparing the input doubles (exact).
* ``stabbing_number(xy, triangles)``: the most edges of the triangulation crossing one stab,
  counted stab by stab (quadratic, no difference arrays).
* ``edge_ilp_minimum(xy)``: the minimum over all triangulations by an EDGE-based 0/1 program
  (a different formulation from the product's triangle-based one): variables X_e for every pair
  of points whose open segment holds no input point; pairwise crossing edges exclude each other;
  exactly 3n - 3 - h edges (h = points on the hull boundary), which makes a non-crossing set a
  triangulation (a plane straight-line graph on the points with that many edges is maximal);
  per stab, the crossing X_e sum to at most K; minimise K.
* ``enumerate_minimum(xy, k)``: the minimum over all order-<=k triangulations by enumeration
  (``orderk_oracle.enumerate_triangulations``), n <= 9.
* ``bridge_bound_bruteforce(xy)``: the bridge bound of Theorem 3 by its definition.
"""
import os
import sys

import numpy as np
import scipy.optimize
import scipy.sparse

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
if TESTS_DIR not in sys.path:
    sys.path.insert(0, TESTS_DIR)
import oracle  # noqa: E402
import orderk_oracle  # noqa: E402


def stabs(xy):
    """[(axis, low value, high value)] of every stab."""
    out = []
    for axis in (0, 1):
        values = sorted(set(float(v) for v in xy[:, axis]))
        out += [(axis, values[g], values[g + 1]) for g in range(len(values) - 1)]
    return out


def crosses(xy, u, v, stab):
    axis, low, high = stab
    a, b = float(xy[u, axis]), float(xy[v, axis])
    return (a <= low and b >= high) or (b <= low and a >= high)


def edges_of(triangles):
    out = set()
    for a, b, c in np.asarray(triangles).tolist():
        for u, v in ((a, b), (b, c), (c, a)):
            out.add((min(u, v), max(u, v)))
    return sorted(out)


def stab_counts(xy, triangles):
    """Crossings of every stab, in the order of ``stabs(xy)``."""
    edges = edges_of(triangles)
    return [sum(crosses(xy, u, v, s) for u, v in edges) for s in stabs(xy)]


def stabbing_number(xy, triangles):
    return max(stab_counts(xy, triangles), default=0)


def _free_pairs(xy, pts):
    """Pairs whose open segment contains no input point."""
    n = len(xy)
    out = []
    for u in range(n):
        for v in range(u + 1, n):
            blocked = False
            for w in range(n):
                if w in (u, v) or oracle.orient(pts[u], pts[v], pts[w]) != 0:
                    continue
                # collinear: inside the segment iff between in both coordinates
                if (min(pts[u][0], pts[v][0]) <= pts[w][0] <= max(pts[u][0], pts[v][0]) and
                        min(pts[u][1], pts[v][1]) <= pts[w][1] <= max(pts[u][1], pts[v][1])):
                    blocked = True
                    break
            if not blocked:
                out.append((u, v))
    return out


def _properly_cross(pts, e, f):
    (a, b), (c, d) = e, f
    if len({a, b, c, d}) < 4:
        return False
    return (oracle.orient(pts[a], pts[b], pts[c]) * oracle.orient(pts[a], pts[b], pts[d]) < 0 and
            oracle.orient(pts[c], pts[d], pts[a]) * oracle.orient(pts[c], pts[d], pts[b]) < 0)


def edge_ilp_minimum(xy, time_limit=120):
    """(minimum stabbing number, triangles of an optimal triangulation) by the edge program."""
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    exact = oracle.exact_points(xy)
    pts = [exact[i] for i in range(len(xy))]
    n = len(xy)
    pairs = _free_pairs(xy, pts)
    h = int(np.count_nonzero(oracle.hull_mask(xy, exact)))
    m = len(pairs)
    rows, cols, vals, lo, hi = [], [], [], [], []

    def row(entries, lower, upper):
        r = len(lo)
        for c, v in entries:
            rows.append(r)
            cols.append(c)
            vals.append(v)
        lo.append(lower)
        hi.append(upper)

    row([(e, 1.0) for e in range(m)], 3 * n - 3 - h, 3 * n - 3 - h)
    for e in range(m):
        for f in range(e + 1, m):
            if _properly_cross(pts, pairs[e], pairs[f]):
                row([(e, 1.0), (f, 1.0)], -np.inf, 1.0)
    for s in stabs(xy):
        row([(e, 1.0) for e, (u, v) in enumerate(pairs) if crosses(xy, u, v, s)] + [(m, -1.0)],
            -np.inf, 0.0)
    cost = np.zeros(m + 1)
    cost[m] = 1.0
    A = scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(len(lo), m + 1))
    res = scipy.optimize.milp(
        cost, integrality=np.ones(m + 1), bounds=scipy.optimize.Bounds(0, [1] * m + [np.inf]),
        constraints=[scipy.optimize.LinearConstraint(A, np.array(lo), np.array(hi))],
        options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    if res.status != 0 or res.x is None:
        raise RuntimeError(f"edge program not solved: {res.message}")
    chosen = [pairs[e] for e in range(m) if res.x[e] > 0.5]
    triangles = _triangles_of(chosen, pts)
    oracle.check_triangulation(xy, triangles, require_delaunay=False, pts=exact)
    value = stabbing_number(xy, triangles)
    if value != round(res.x[m]):
        raise AssertionError(f"recomputed {value} != program {res.x[m]}")
    return value, triangles


def _triangles_of(edges, pts):
    """The empty triangles of a triangulation given by its edges (CCW)."""
    adjacent = {}
    for u, v in edges:
        adjacent.setdefault(u, set()).add(v)
        adjacent.setdefault(v, set()).add(u)
    out = []
    for u, v in edges:
        for w in adjacent[u] & adjacent[v]:
            if w > v and oracle.orient(pts[u], pts[v], pts[w]) != 0:
                a, b, c = (u, v, w) if oracle.orient(pts[u], pts[v], pts[w]) > 0 else (u, w, v)
                inside = any(oracle.orient(pts[a], pts[b], pts[p]) >= 0 and
                             oracle.orient(pts[b], pts[c], pts[p]) >= 0 and
                             oracle.orient(pts[c], pts[a], pts[p]) >= 0
                             for p in range(len(pts)) if p not in (a, b, c))
                if not inside:
                    out.append((a, b, c))
    return np.array(out, dtype=np.int64).reshape(-1, 3)


def enumerate_minimum(xy, k):
    """Minimum stabbing number over order-<=k triangulations (k = -1: all), by enumeration."""
    n = len(xy)
    best = None
    for tris in orderk_oracle.enumerate_triangulations(xy, n if k < 0 else k, max_n=9):
        value = stabbing_number(xy, tris)
        if best is None or value < best:
            best = value
    if best is None:
        raise RuntimeError("no triangulation")
    return best


def bridge_bound_bruteforce(xy):
    """max over stabs of |B_U| + |B_L| - 1 (Theorem 3, no points on the stab), by definition:
    B_U = points of P_U on the boundary of conv(P_U) that see some point q of the other side
    (the open segment avoids conv(P_U))."""
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    exact = oracle.exact_points(xy)
    pts = [exact[i] for i in range(len(xy))]
    best = 0
    for axis, low, high in stabs(xy):
        left = [i for i in range(len(xy)) if xy[i, axis] <= low]
        right = [i for i in range(len(xy)) if xy[i, axis] >= high]
        count = _visible(pts, left, right) + _visible(pts, right, left)
        best = max(best, count - 1)
    return best


def _visible(pts, side, other):
    hull = _hull_boundary(pts, side)
    count = 0
    for p in hull:
        if any(_sees(pts, side, p, q) for q in other):
            count += 1
    return count


def _hull_boundary(pts, ids):
    """Points of ``ids`` on the boundary of their convex hull (vertices and edge points)."""
    if len(ids) <= 2:
        return list(ids)
    out = []
    for p in ids:
        # p is on the boundary iff some line through p has all of ids on one closed side:
        # test the lines through p and each other point (a supporting line touches another
        # point unless p is alone on it, then a line through p and a neighbour also works).
        on = False
        for q in ids:
            if q == p:
                continue
            signs = {oracle.orient(pts[p], pts[q], pts[r]) for r in ids if r not in (p, q)}
            if not (1 in signs and -1 in signs):
                on = True
                break
        if on:
            out.append(p)
    return out


def _sees(pts, side, p, q):
    """The open segment pq avoids conv(side), for p on its boundary: the direction p -> q leaves
    the closed tangent cone at p, i.e. q is strictly beyond a supporting line through p and
    another point r (the cone's bounding lines are such lines). A collinear side has only the
    line itself: q off it sees p, and q on it sees an end p from beyond that end."""
    others = [r for r in side if r != p]
    if not others:
        return True
    collinear = True
    for r in others:
        signs = {oracle.orient(pts[p], pts[r], pts[s]) for s in others if s != r}
        if 1 in signs and -1 in signs:
            collinear = False
            continue
        keep = 1 if 1 in signs else (-1 if -1 in signs else 0)
        if keep != 0:
            collinear = False
            if oracle.orient(pts[p], pts[r], pts[q]) == -keep:
                return True
    if collinear:
        r = others[0]
        if oracle.orient(pts[p], pts[r], pts[q]) != 0:
            return True
        dot = lambda a, b: ((pts[a][0] - pts[p][0]) * (pts[b][0] - pts[p][0])  # noqa: E731
                            + (pts[a][1] - pts[p][1]) * (pts[b][1] - pts[p][1]))
        return all(dot(q, s) < 0 for s in others)
    return False
