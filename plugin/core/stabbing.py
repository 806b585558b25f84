"""Triangulations with a low axis-parallel stabbing number (Alvarez, Fekete & Schmidt).

The stabbing number of a TIN is the most edges one axis-parallel line crosses, over the lines
through no input point (one per gap between consecutive distinct x values, likewise y); an edge
is crossed when its ends lie strictly on opposite sides (``measures.stab_loads``).

Methods:

* heuristic: flipping (``_native.stabbing_flip``) from the Delaunay TIN and from the BER-style
  greedy construction (``_native.stabbing_greedy``, edges that raise the stabs' lower bounds
  least first); for moderate sizes also the integer program restricted to the reduced edge set
  (Section 4.3) under part of the time limit, then flipped. The best result wins;
* exact: the heuristic's result is the upper bound U; the integer program over all empty
  triangles (of order <= k when restricted) then looks for a TIN with stabbing number <= U - 1.
  "Infeasible" proves U optimal;
* auto: exact up to ``AUTO_EXACT_MAX_POINTS`` points, heuristic above.

Whatever the method, the bridge bound of Theorem 3 (``_native.bridge_bounds``) is a proven lower
bound, so a heuristic TIN that reaches it is proven optimal too.
"""
import time
from dataclasses import dataclass, field

import numpy as np

from . import _native
from .errors import CanceledError, InputError
from .measures import exact_sum
from .parameters import check_k, check_time_limit
from .points import PointSet
from .reduced_edges import reduced_edges
from .stabbing_ilp import solve
from .tin import Tin, _call_native, delaunay

METHOD_EXACT, METHOD_HEURISTIC, METHOD_AUTO = 0, 1, 2
METHODS = (METHOD_EXACT, METHOD_HEURISTIC, METHOD_AUTO)
#: METHOD = auto runs the integer program up to this many points (seconds on clustered input; see
#: docs/stabbing-results.md for how the time grows).
AUTO_EXACT_MAX_POINTS = 40
#: The exact method enumerates the empty triangles (O(n^3) time, ~n^2 triangles): above this
#: many points it keeps the heuristic's result and says so.
EXACT_MAX_POINTS = 250
#: The heuristic's reduced-edge integer program is tried up to this many points.
REDUCED_IP_MAX_POINTS = 200
#: Share of TIME_LIMIT the heuristic gives the reduced-edge integer program.
REDUCED_IP_TIME_SHARE = 0.25
#: The BER-style construction is tried up to this many points (its queue re-scores candidates
#: once per bound level they wait through: ~1 s at 1e4 points, ~20 s at 1e5).
GREEDY_MAX_POINTS = 20_000


@dataclass
class StabbingReport:
    """How a low-stabbing TIN was obtained (``tin.report``)."""
    method: str                      # "exact" or "heuristic" (what ran)
    stabbing_number: int
    lower_bound: int                 # proven: bridge bound, or the integer program's bound
    bridge_bound: int
    delaunay_stabbing_number: int
    optimal: bool
    start: str                       # the construction the result comes from
    seconds: float = 0.0
    candidates: dict = field(default_factory=dict)   # start name -> stabbing number
    messages: list = field(default_factory=list)
    max_stabs: list = field(default_factory=list)    # (axis, position, crossings, bridge bound)


def minstabbing(points, method=METHOD_AUTO, k=-1, time_limit=60.0, log=None, progress=None,
                is_canceled=None):
    """TIN of ``points`` (a ``PointSet``) with a low, or proven minimum, stabbing number.

    ``k`` >= 0 restricts every triangle to order <= k (-1: any triangle). ``time_limit``
    (seconds) bounds the integer programs. Returns a ``Tin`` with ``.report``
    (``StabbingReport``) and ``optimal`` true only when the stabbing number is proven minimum.
    """
    if not isinstance(points, PointSet):
        raise InputError("points must be a PointSet (see core.prepare_points)")
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    k = check_k(k, smallest=-1)
    check_time_limit(time_limit)
    say = log or (lambda message: None)
    start_time = time.monotonic()
    n = len(points)
    exact = method == METHOD_EXACT or (method == METHOD_AUTO and n <= AUTO_EXACT_MAX_POINTS)
    stage = _Stages(progress, is_canceled, 5 if exact else 4)
    xy = points.xy

    dt = delaunay(points, progress=stage.next(), is_canceled=is_canceled)
    vertical, horizontal = _native.bridge_bounds(xy)
    bridge = int(max(vertical.max(initial=0), horizontal.max(initial=0)))
    results = {"delaunay": dt}
    hull_sides = _hull_sides(dt)

    stage.check()
    flip = lambda tin, p: _flip(points, tin, dt, k, p, is_canceled)  # noqa: E731
    results["delaunay+flip"] = flip(dt, stage.next())
    if k < 0 and n <= GREEDY_MAX_POINTS:
        candidates = _greedy_candidates(xy, dt, hull_sides)
        greedy = _call_native(_native.stabbing_greedy, xy, candidates, vertical, horizontal,
                              progress=stage.next(0.5), is_canceled=is_canceled)
        greedy_tin = Tin(points, greedy[0], greedy[1])
        results["ber"] = greedy_tin
        results["ber+flip"] = flip(greedy_tin, stage.next(0.5))
    else:
        stage.next()
    messages = []
    budget = time_limit
    need_triangles = n <= EXACT_MAX_POINTS and (exact or n <= REDUCED_IP_MAX_POINTS)
    triangles = _candidate_triangles(points, k, stage.next(), is_canceled) \
        if need_triangles else None
    best_name, best = _best(results)
    if triangles is not None and n <= REDUCED_IP_MAX_POINTS and best.stabbing_number > bridge:
        share = time_limit * REDUCED_IP_TIME_SHARE
        reduced = _reduced_triangles(xy, triangles, hull_sides, dt)
        r = solve(xy, reduced, hull_sides, upper=best.stabbing_number, lower=bridge,
                  time_limit=share)
        budget -= r["seconds"]
        if r["triangles"] is not None:
            tin = Tin(points, r["triangles"])
            results["reduced-ip"] = tin
            results["reduced-ip+flip"] = flip(_with_halfedges(points, tin), None)
        best_name, best = _best(results)
    lower = bridge
    optimal = best.stabbing_number <= bridge
    ran = "heuristic"
    if exact and not optimal:
        ran = "exact"
        if triangles is None:
            messages.append(f"exact integer program skipped: {n} points exceed "
                            f"{EXACT_MAX_POINTS} (the empty triangles grow like n^2); the "
                            "heuristic's TIN is kept")
        else:
            stage.check()
            r = solve(xy, triangles, hull_sides, upper=best.stabbing_number, lower=bridge,
                      time_limit=max(budget, 0.001))
            messages.append(f"integer program over {len(triangles)} triangles: {r['message']}")
            lower = max(lower, int(r["bound"]))
            if r["triangles"] is not None:
                tin = _with_halfedges(points, Tin(points, r["triangles"]))
                results["exact"] = tin
                best_name, best = _best(results)
            optimal = r["status"] in ("optimal", "infeasible")
    for message in messages:
        say(message)
    if stage.progress is not None:
        stage.progress(1.0)
    out = _with_halfedges(points, best)
    if optimal:
        lower = best.stabbing_number
    optimal = out.stabbing_number == lower  # a bound reached is a proof, whatever found it
    out.optimal = bool(optimal)
    if out.stabbing_number < lower:
        raise RuntimeError(f"stabbing number {out.stabbing_number} below the proven lower bound "
                           f"{lower}: internal error")
    out.report = StabbingReport(
        method=ran, stabbing_number=out.stabbing_number, lower_bound=int(lower),
        bridge_bound=bridge, delaunay_stabbing_number=dt.stabbing_number, optimal=bool(optimal),
        start=best_name, seconds=time.monotonic() - start_time,
        candidates={name: tin.stabbing_number for name, tin in results.items()},
        messages=messages, max_stabs=_max_stabs(out, vertical, horizontal))
    return out


class _Stages:
    """Progress over equal stages, with cancel checks between them."""

    def __init__(self, progress, is_canceled, count):
        self.progress, self.is_canceled, self.count, self.done = progress, is_canceled, count, 0.0

    def check(self):
        if self.is_canceled is not None and self.is_canceled():
            raise CanceledError("canceled")

    def next(self, weight=1.0):
        self.check()
        begin, self.done = self.done, self.done + weight
        if self.progress is None:
            return None
        scale = self.count
        return lambda f: self.progress(min(1.0, (begin + weight * f) / scale))


def _flip(points, tin, dt, k, progress, is_canceled):
    restrict = (dt.triangles, dt.halfedges) if k >= 0 else (None, None)
    triangles, halfedges = _call_native(_native.stabbing_flip, points.xy, tin.triangles,
                                        tin.halfedges, k, *restrict, progress=progress,
                                        is_canceled=is_canceled)
    return Tin(points, triangles, halfedges)


def _best(results):
    """The lowest stabbing number, then the shortest total length, then the first found."""
    def key(item):
        tin = item[1]
        return tin.stabbing_number, exact_sum(tin.edge_lengths)
    return min(results.items(), key=key)


def _hull_sides(dt):
    """The convex hull's edges, interior on the left (Delaunay half-edges without a twin)."""
    e = np.flatnonzero(dt.halfedges < 0)
    t = dt.triangles.reshape(-1)
    nxt = np.where(e % 3 == 2, e - 2, e + 1)
    return np.stack([t[e], t[nxt]], axis=1).astype(np.int64)


def _greedy_candidates(xy, dt, hull_sides):
    """Delaunay edges, the other diagonal of every Delaunay quad, and (moderate n) the
    reduced edge set: the edges the BER-style construction may insert."""
    t = dt.triangles.reshape(-1)
    he = dt.halfedges
    e = np.flatnonzero(he > np.arange(len(he)))  # one half-edge per interior edge
    apex = lambda h: t[np.where(h % 3 == 0, h + 2, h - 1)]  # noqa: E731
    diagonals = np.stack([apex(e), apex(he[e])], axis=1)
    parts = [dt.edges, diagonals]
    if len(xy) <= 5 * REDUCED_IP_MAX_POINTS:
        parts.append(reduced_edges(xy, hull_sides))
    cand = np.sort(np.concatenate(parts).astype(np.int32), axis=1)
    return np.unique(cand, axis=0)


def _candidate_triangles(points, k, progress, is_canceled):
    """Every empty triangle (of order <= k when k >= 0), CCW."""
    tri = _call_native(_native.empty_triangles, points.xy, progress=progress,
                       is_canceled=is_canceled)
    if k >= 0 and len(tri):
        orders = _call_native(_native.triangle_orders, points.xy, tri)
        tri = tri[orders <= k]
    return tri


def _reduced_triangles(xy, triangles, hull_sides, dt):
    """The candidate triangles whose three edges are in the reduced edge set (with the Delaunay
    edges added, so that the Delaunay TIN is always available)."""
    edges = reduced_edges(xy, hull_sides, extra_edges=dt.edges).astype(np.int64)
    keys = np.sort(edges[:, 0] * (1 << 32) + edges[:, 1])
    t = np.asarray(triangles, dtype=np.int64)
    keep = np.ones(len(t), dtype=bool)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        key = np.minimum(t[:, i], t[:, j]) * (1 << 32) + np.maximum(t[:, i], t[:, j])
        pos = np.minimum(np.searchsorted(keys, key), len(keys) - 1)
        keep &= keys[pos] == key
    return t[keep]


def _with_halfedges(points, tin):
    """The same triangles with twins (the flip needs them; so does the hull mask)."""
    if tin.halfedges is not None:
        return tin
    t = np.ascontiguousarray(tin.triangles, dtype=np.int32)
    a, b = t.reshape(-1).astype(np.int64), t[:, [1, 2, 0]].reshape(-1).astype(np.int64)
    key = a * (1 << 32) + b
    twin_key = b * (1 << 32) + a
    order = np.argsort(key)
    pos = np.minimum(np.searchsorted(key[order], twin_key), len(key) - 1)
    found = key[order][pos] == twin_key
    halfedges = np.where(found, order[pos], -1).astype(np.int32)
    return Tin(points, t, halfedges)


def _max_stabs(tin, vertical, horizontal):
    """The stabs that attain the stabbing number: (axis, position, crossings, bridge bound)."""
    out = []
    for axis, (values, loads), bounds in zip(("vertical", "horizontal"), tin.stab_loads,
                                             (vertical, horizontal)):
        for g in np.flatnonzero(loads == tin.stabbing_number):
            position = 0.5 * (values[g] + values[g + 1])
            out.append((axis, float(position), int(loads[g]), int(bounds[g])))
    return out
