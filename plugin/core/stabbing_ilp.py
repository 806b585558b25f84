"""Exact minimum stabbing number over given triangles: the triangle-based integer program of
Alvarez, Fekete & Schmidt (Section 3), solved with HiGHS through ``scipy.optimize.milp``.

Variables: ``x_t`` binary per candidate triangle (empty, and of order <= k when restricted) and an
integer ``K``. Rows: the tiling system of ``face_ilp.TilingSystem`` over the whole convex hull
(hull sides = 1, other edges balanced), which makes every 0/1 solution a triangulation; and per
stab ``S``: ``sum_t c_t^S x_t <= K`` where ``c_t^S`` adds, for each of the two edges of ``t`` that
cross ``S``, 1 for a hull edge and 1/2 otherwise (an interior edge is shared by two chosen
triangles). The rows are doubled to keep integer coefficients. Minimise ``K``.

HiGHS runs without presolve (see face_ilp), with ``K <= upper - 1`` when an upper bound is known:
then "infeasible" proves the known solution optimal.
"""
import math
import time

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

from .face_ilp import TilingSystem


def _stab_rows(triangles, ranks, hull_edge_weight):
    """(row, column, coefficient) entries of ``2 * c_t^S`` for one axis.

    ``ranks``: each point's coordinate rank on the axis; ``hull_edge_weight(u, v)``: 2 for the
    triangles' hull edges, 1 for the others (arrays). A triangle with corner ranks lo <= mid <= hi
    crosses gaps lo..mid-1 with its edges (lo, mid) and (lo, hi), and gaps mid..hi-1 with
    (mid, hi) and (lo, hi).
    """
    r = ranks[triangles]
    order = np.argsort(r, axis=1, kind="stable")
    corners = np.take_along_axis(triangles, order, axis=1)
    lo_r, mid_r, hi_r = np.take_along_axis(r, order, axis=1).T
    lo, mid, hi = corners.T
    w_lm, w_lh, w_mh = (hull_edge_weight(lo, mid), hull_edge_weight(lo, hi),
                        hull_edge_weight(mid, hi))
    rows, cols, vals = [], [], []
    for first, last, weight in ((lo_r, mid_r, w_lm + w_lh), (mid_r, hi_r, w_mh + w_lh)):
        count = last - first
        t = np.repeat(np.arange(len(triangles)), count)
        start = np.repeat(first - np.cumsum(count) + count, count)
        rows.append(start + np.arange(count.sum()))
        cols.append(t)
        vals.append(np.repeat(weight, count))
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals).astype(np.float64)


def solve(xy, triangles, hull_sides, upper=None, lower=0, time_limit=60.0):
    """Minimum stabbing number over triangulations made of ``triangles`` (CCW, int).

    ``hull_sides``: the convex hull's edges directed with the interior on the left. ``upper``: a
    known stabbing number (the search is then for a strictly better one); ``lower``: a proven
    lower bound (added as a row, it only helps the solver).

    Returns a dict: ``status`` ("optimal", "infeasible" = nothing below ``upper`` exists,
    "time_limit", "no_solution"), ``triangles`` (chosen, or None), ``value`` (their stabbing
    number as the program counts it), ``bound`` (proven lower bound), ``seconds``, ``message``.
    """
    start = time.monotonic()
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    m = len(triangles)
    system = TilingSystem(triangles, hull_sides)
    hull_keys = np.sort(system.keys[system.is_fixed])

    def weight(u, v):
        key = np.minimum(u, v) * (1 << 32) + np.maximum(u, v)
        pos = np.minimum(np.searchsorted(hull_keys, key), max(len(hull_keys) - 1, 0))
        on_hull = hull_keys[pos] == key if len(hull_keys) else np.zeros(len(key), dtype=bool)
        return np.where(on_hull, 2, 1)

    nvar = m + 1  # the triangles, then K
    blocks, offset = [], 0
    for axis in (0, 1):
        values, ranks = np.unique(xy[:, axis], return_inverse=True)
        rows, cols, vals = _stab_rows(triangles, ranks, weight)
        blocks.append((rows + offset, cols, vals))
        offset += len(values) - 1
    rows = np.concatenate([b[0] for b in blocks])
    cols = np.concatenate([b[1] for b in blocks])
    vals = np.concatenate([b[2] for b in blocks])
    # sum 2 c x - 2 K <= 0 per stab.
    rows = np.concatenate([rows, np.arange(offset)])
    cols = np.concatenate([cols, np.full(offset, m)])
    vals = np.concatenate([vals, np.full(offset, -2.0)])
    stabs = LinearConstraint(coo_matrix((vals, (rows, cols)), shape=(offset, nvar)).tocsr(),
                             -np.inf, 0.0)
    k_high = np.inf if upper is None else float(upper - 1)
    if k_high < lower:
        return dict(status="infeasible", triangles=None, value=None, bound=upper,
                    seconds=time.monotonic() - start,
                    message="the lower bound already equals the known stabbing number")
    cost = np.zeros(nvar)
    cost[m] = 1.0
    bounds = Bounds(np.concatenate([np.zeros(m), [float(lower)]]),
                    np.concatenate([np.ones(m), [k_high]]))
    res = milp(cost, constraints=[system.constraint(nvar), stabs], integrality=np.ones(nvar),
               bounds=bounds, options={"time_limit": float(time_limit), "mip_rel_gap": 0.0,
                                       "presolve": False})
    seconds = time.monotonic() - start
    dual = getattr(res, "mip_dual_bound", None)
    bound = lower if dual is None or not math.isfinite(dual) else max(
        lower, math.ceil(dual - 1e-6))
    if res.status == 2:  # infeasible: nothing strictly below `upper`
        return dict(status="infeasible", triangles=None, value=None,
                    bound=upper if upper is not None else bound, seconds=seconds,
                    message=f"no triangulation below {upper} exists (proven in {seconds:.2f} s)")
    if res.x is None:
        return dict(status="no_solution", triangles=None, value=None, bound=bound,
                    seconds=seconds, message=f"no solution within {time_limit:g} s "
                                             f"({res.message})")
    x = res.x[:m]
    if np.any(np.abs(x - np.round(x)) > 1e-6) or x.min() < -1e-6 or x.max() > 1 + 1e-6:
        raise RuntimeError("integer program returned a point outside the 0/1 bounds")
    chosen = x > 0.5
    system.verify(chosen)
    value = int(round(res.x[m]))
    if res.status == 0:
        return dict(status="optimal", triangles=triangles[chosen], value=value, bound=value,
                    seconds=seconds, message=f"solved to proven optimality in {seconds:.2f} s")
    return dict(status="time_limit", triangles=triangles[chosen], value=value, bound=bound,
                seconds=seconds, message=f"stopped at the time limit {time_limit:g} s "
                                         f"({res.message}); lower bound {bound}")
