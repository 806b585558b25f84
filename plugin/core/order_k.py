"""Provably optimal order-k Delaunay TINs: fewest local minima or least total edge length.

The native core enumerates the order-k triangles, finds the fixed edges and the regions they
bound, and solves every simply connected region by dynamic programming; the faces it cannot
(components inside, or regions coupled through shared vertices beyond a small enumeration) are
solved here by an exact integer program (``face_ilp``). See ``docs/algorithms/orderktin.md``.
"""
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _native, coupled_ilp
from .errors import CanceledError, InputError
from .face_ilp import solve_face
from .measures import (convex_edge_count, edge_lengths, edges_from_triangles, exact_sum,
                       largest_area_ratio, local_minima)
from .parameters import check_k, check_time_limit, whole_number
from .points import PointSet, prepare_points
from .tin import Tin, _call_native

#: Values of the ``OBJECTIVE`` parameter.
OBJECTIVE_MINIMA, OBJECTIVE_LENGTH = 0, 1
#: Bottleneck objectives (Theorem 1 with a max-combined measure): the largest smallest angle, the
#: smallest largest triangle area, the shortest longest edge.
OBJECTIVE_MIN_ANGLE, OBJECTIVE_MAX_AREA, OBJECTIVE_MAX_EDGE = 2, 3, 4
#: Objectives that couple the regions (one integer program over all the order-k triangles, see
#: ``coupled_ilp``; for a polygon without points inside, dynamic programs): the most convex
#: interior edges, the smallest largest area ratio of adjacent triangles, the smallest largest
#: vertex degree.
OBJECTIVE_CONVEX_EDGES, OBJECTIVE_AREA_RATIO, OBJECTIVE_MAX_DEGREE = (
    coupled_ilp.CONVEX_EDGES, coupled_ilp.AREA_RATIO, coupled_ilp.MAX_DEGREE)
COUPLED_OBJECTIVES = (OBJECTIVE_CONVEX_EDGES, OBJECTIVE_AREA_RATIO, OBJECTIVE_MAX_DEGREE)
OBJECTIVES = ("fewest local minima", "least total edge length", "largest smallest angle",
              "smallest largest triangle area", "shortest longest edge", "most convex edges",
              "smallest largest area ratio of adjacent triangles",
              "smallest largest vertex degree")

#: Faces with more order-k triangles than this are not given to the integer program (its memory
#: grows far faster than the face); they keep a heuristic solution and OPTIMAL becomes false.
#: The Meuse grid at K >= 4 merges into such a face of 3.4 M (nearly every Delaunay edge is
#: crossed); a LiDAR face of 59 299 at K = 8 solves in 5 s, the 61 336 of the Maungawhau grid at
#: K = 4 finds no solution in 120 s (the time limit then decides); 61 k take about 250 MiB.
MAX_INTEGER_PROGRAM_TRIANGLES = 250_000


@dataclass
class OrderKReport:
    """What an order-k run did (the Processing outputs and the log come from here)."""

    k: int
    objective: int
    hull_minima: bool
    value: float = 0.0  #: objective of the result, recomputed from its triangles
    delaunay_value: float = 0.0  #: the same measure for the Delaunay TIN
    delaunay_local_minima: int = 0  #: local minima of the Delaunay TIN (hull per hull_minima)
    optimal: bool = True
    num_polygons: int = 0
    max_polygon_triangles: int = 0
    max_polygon_components: int = 0
    exact_fallback_faces: int = 0
    faces: list = field(default_factory=list)  #: per integer-program face: size, status
    stats: dict = field(default_factory=dict)  #: native counts and stage timings
    seconds: float = 0.0


def vertex_rank(z):
    """Position of each vertex in the (z, index) order that defines "lower"."""
    order = np.argsort(z, kind="stable")  # stable: equal heights stay in index order
    rank = np.empty(len(z), dtype=np.int32)
    rank[order] = np.arange(len(z), dtype=np.int32)
    return rank


def orderk(points, z=None, k=2, objective=OBJECTIVE_MINIMA, hull_minima=False, time_limit=600.0,
           progress=None, is_canceled=None, log=None):
    """Optimal order-k Delaunay TIN.

    Parameters
    ----------
    points : PointSet, or array_like (n, 2) of x, y (then ``z`` is required)
    k : int >= 0, the largest number of points allowed strictly inside a triangle's circumcircle
    objective : OBJECTIVE_MINIMA (fewest local minima), OBJECTIVE_LENGTH (least total length),
        or a bottleneck: OBJECTIVE_MIN_ANGLE (largest smallest angle), OBJECTIVE_MAX_AREA
        (smallest largest triangle), OBJECTIVE_MAX_EDGE (shortest longest edge); or one solved by
        a single integer program over all order-k triangles (some thousands of points):
        OBJECTIVE_CONVEX_EDGES (most convex edges), OBJECTIVE_AREA_RATIO (smallest largest area
        ratio of adjacent triangles), OBJECTIVE_MAX_DEGREE (smallest largest vertex degree)
    hull_minima : bool, count convex hull vertices as local minima too
    time_limit : float, seconds for all the faces solved by the integer program together
    progress, is_canceled : callables as in ``delaunay``
    log : callable(str), optional, receives notes on faces solved by the integer program

    Returns
    -------
    Tin with ``optimal`` set only when every face was solved to proven optimality, and
    ``report`` (an OrderKReport).

    Examples
    --------
    >>> tin = orderk([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1.2]], z=[0, 1, 0, 1, 5], k=1)
    >>> tin.report.value, tin.report.delaunay_value
    (0.0, 0.0)
    """
    start = time.monotonic()
    if not isinstance(points, PointSet):
        if z is None:
            raise InputError("z is required when points are given as an array")
        points = prepare_points(points, z)
    k = check_k(k)
    objective = check_objective(objective)
    check_time_limit(time_limit)
    # A circumcircle holds at most n - 3 other points: a larger K changes nothing (and the
    # native structures grow with it).
    native_k = min(k, max(len(points.xy) - 3, 0))
    if objective in COUPLED_OBJECTIVES:
        return _orderk_coupled(points, k, native_k, objective, hull_minima, time_limit, progress,
                               is_canceled, log, start)
    rank = vertex_rank(points.z)

    def native_progress(fraction):
        if progress is not None:
            progress(0.9 * fraction)

    result = _call_native(
        lambda xy, p, c: _native.orderk(xy, rank, native_k, objective, bool(hull_minima), p, c),
        points.xy, progress=native_progress, is_canceled=is_canceled)
    report = _structure_report(result, k, objective, hull_minima)

    pieces = [result["triangles"]]
    faces = result["hard_faces"]
    report.exact_fallback_faces = len(faces)
    face_values = []
    deadline = time.monotonic() + time_limit
    fallback = _Fallback(points.xy, rank, native_k, objective, hull_minima, result)
    for number, face in enumerate(faces):
        if is_canceled is not None and is_canceled():
            raise CanceledError("canceled")
        remaining = deadline - time.monotonic()
        size = len(face["triangles"])
        # Fewest minima: a face where the heuristic leaves none of its counted vertices a
        # minimum is solved (0 is a lower bound) without the integer program.
        if objective == OBJECTIVE_MINIMA and fallback.value(face) == 0:
            triangles, how = fallback.triangles(face)
            value, optimal = 0, True
            message = f"{how} leave no counted local minimum here: optimal (0 is a lower bound)"
        elif remaining > 0 and size <= MAX_INTEGER_PROGRAM_TRIANGLES:
            triangles, value, optimal, message = solve_face(points.xy, rank, face, objective,
                                                            remaining)
            if triangles is face["delaunay"] or (not optimal and fallback.better(face, value)):
                # No solution in time, or one that is worse than the fallback's.
                triangles, how = fallback.triangles(face)
                value = fallback.value(face)
                message += f"; kept {how}"
            message = "integer program " + message
        else:
            triangles, how = fallback.triangles(face)
            value, optimal = fallback.value(face), False
            why = ("TIME_LIMIT used up" if remaining <= 0 else
                   f"{size} order-k triangles, more than the integer program takes "
                   f"({MAX_INTEGER_PROGRAM_TRIANGLES})")
            message = f"not solved exactly ({why}); kept {how}"
        face_values.append(value)
        pieces.append(triangles)
        report.optimal &= optimal
        report.faces.append({
            "regions": face["regions"].tolist(),
            "delaunay_triangles": len(face["delaunay"]),
            "candidate_triangles": size,
            "optimal": optimal, "message": message})
        if log is not None:
            log(f"face {number + 1}/{len(faces)} ({len(face['delaunay'])} Delaunay triangles, "
                f"regions {face['regions'].tolist()[:5]}{'...' if len(face['regions']) > 5 else ''}): "
                f"{message}")
        if progress is not None:
            progress(0.9 + 0.1 * (number + 1) / len(faces))

    tin = Tin(points, np.concatenate(pieces), optimal=report.optimal, progress=progress,
              is_canceled=is_canceled)
    delaunay = Tin(points, result["dt_triangles"], result["dt_halfedges"])
    tin.on_hull = delaunay.on_hull  # same points, same hull (read off the half-edges: no hull pass)
    report.value = measure(tin, objective, hull_minima)
    report.delaunay_value = measure(delaunay, objective, hull_minima)
    if all(v is not None for v in face_values):
        check_optimized_value(report.value, result, face_values, objective, points.xy)
    tin.report = report
    tin.delaunay_local_min = delaunay.local_min_with_hull if hull_minima else delaunay.local_min
    report.delaunay_local_minima = int(tin.delaunay_local_min.sum())
    report.seconds = time.monotonic() - start
    return tin


def _structure_report(result, k, objective, hull_minima):
    """A report with the native run's regions and counts."""
    report = OrderKReport(k=k, objective=objective, hull_minima=bool(hull_minima))
    sizes, components = result["region_triangles"], result["region_components"]
    report.num_polygons = len(sizes)
    report.max_polygon_triangles = int(sizes.max()) if len(sizes) else 0
    report.max_polygon_components = int(components.max()) if len(components) else 0
    report.stats = dict(result["stats"])
    return report


def _orderk_coupled(points, k, native_k, objective, hull_minima, time_limit, progress,
                    is_canceled, log, start):
    """Objectives 5-7 on a point set: the order-k structure natively (``native_k``, K capped at
    n - 3), then one integer program over all its alive triangles (``coupled_ilp``). If it finds
    no solution in time, or the triangles are too many, the Delaunay TIN (an order-k TIN for
    every K) is kept and OPTIMAL is false."""
    structure = _call_native(lambda xy, p, c: _native.orderk_structure(xy, native_k, p, c),
                             points.xy,
                             progress=(lambda f: progress(0.5 * f)) if progress else None,
                             is_canceled=is_canceled)
    if is_canceled is not None and is_canceled():
        raise CanceledError("canceled")
    alive = structure["candidate_alive"].astype(bool)
    domain = {"triangles": structure["candidate_triangles"][alive],
              "fixed_sides": structure["fixed_sides"]}
    report = _structure_report(structure, k, objective, hull_minima)
    delaunay = Tin(points, *_call_native(_native.delaunay, points.xy, is_canceled=is_canceled))
    size = len(domain["triangles"])
    if size > MAX_INTEGER_PROGRAM_TRIANGLES:
        triangles, optimal = None, False
        message = (f"not solved exactly ({size} order-k triangles, more than the integer program "
                   f"takes ({MAX_INTEGER_PROGRAM_TRIANGLES}))")
    else:
        triangles, value, optimal, message = coupled_ilp.solve_coupled(
            points.xy, points.z, domain, objective, time_limit)
        message = "integer program " + message
    if triangles is None:
        triangles, optimal = delaunay.triangles, False
        message += "; kept the Delaunay TIN"
    report.exact_fallback_faces = 1
    report.optimal = optimal
    report.faces.append({"regions": list(range(report.num_polygons)), "delaunay_triangles":
                         len(delaunay.triangles), "candidate_triangles": size,
                         "optimal": optimal, "message": message})
    if log is not None:
        log(f"all {report.num_polygons} regions together ({size} order-k triangles): {message}")
    tin = Tin(points, triangles, optimal=optimal, progress=progress, is_canceled=is_canceled)
    tin.on_hull = delaunay.on_hull
    report.value = measure(tin, objective, hull_minima)
    report.delaunay_value = measure(delaunay, objective, hull_minima)
    tin.report = report
    tin.delaunay_local_min = delaunay.local_min_with_hull if hull_minima else delaunay.local_min
    report.delaunay_local_minima = int(tin.delaunay_local_min.sum())
    report.seconds = time.monotonic() - start
    if progress is not None:
        progress(1.0)
    return tin


def _free_length(xy, triangles, fixed_sides):
    """Total length of the edges of ``triangles`` that are not among ``fixed_sides``, as the
    integer program counts a face's length."""
    edges = edges_from_triangles(np.asarray(triangles, dtype=np.int32).reshape(-1, 3))
    n = np.int64(len(xy))
    fixed = np.sort(np.asarray(fixed_sides, dtype=np.int64).reshape(-1, 2), axis=1)
    free = ~np.isin(edges[:, 0].astype(np.int64) * n + edges[:, 1], fixed[:, 0] * n + fixed[:, 1])
    return exact_sum(edge_lengths(xy, edges[free]))


class _Fallback:
    """Triangles for a face that is not solved exactly: for fewest minima, those of the flip
    heuristic's TIN (an order-k triangulation contains every fixed edge, so its triangles split
    along the faces); for length, the face's Delaunay triangles. Computed once, on demand, and
    shared out to all faces in one pass."""

    def __init__(self, xy, rank, k, objective, hull_minima, result):
        self.args = (xy, rank, k, objective, hull_minima, result)
        self.heuristic = self.minima = self.by_face = None

    def triangles(self, face):
        xy, rank, k, objective, hull_minima, result = self.args
        if objective != OBJECTIVE_MINIMA:
            return face["delaunay"], "its Delaunay triangles"
        if self.by_face is None:
            self.by_face = self._share_out()
        return self.by_face[id(face)], "the flip heuristic's triangles"

    def value(self, face):
        """The face's share of the objective with the fallback triangles (None for length): its
        tokens that are local minima of the heuristic TIN. A token has no fixed lower neighbour
        and every region that can give it one is in its face, so only the face's triangles
        decide it."""
        xy, rank, k, objective, hull_minima, result = self.args
        if objective != OBJECTIVE_MINIMA:
            return None
        if self.minima is None:
            triangles, halfedges = self._heuristic()
            self.minima = local_minima(rank, edges_from_triangles(triangles, halfedges))
        return int(np.count_nonzero(self.minima[np.unique(face["tokens"])]))

    def better(self, face, value):
        """Whether the fallback triangles beat ``value``, the face's share of an integer
        program's unfinished solution (fewest minima and length; False for the others)."""
        xy, rank, k, objective, hull_minima, result = self.args
        if value is None:
            return False
        if objective == OBJECTIVE_MINIMA:
            return self.value(face) < value
        if objective == OBJECTIVE_LENGTH:
            return _free_length(xy, face["delaunay"], face["fixed_sides"]) < value
        return False

    def _heuristic(self):
        xy, rank, k, objective, hull_minima, result = self.args
        if self.heuristic is None:
            # Only the faces' tokens are read off its TIN: the heuristic starts from them.
            tokens = [f["tokens"] for f in result["hard_faces"]]
            seeds = np.unique(np.concatenate(tokens)) if tokens else np.zeros(0, np.int32)
            self.heuristic = _native.flip_minima_heuristic(
                xy, rank, result["dt_triangles"], result["dt_halfedges"], k, bool(hull_minima),
                seeds=seeds.astype(np.int32), check_dt=False)  # orderk's own Delaunay TIN
        return self.heuristic

    def _share_out(self):
        xy, rank, k, objective, hull_minima, result = self.args
        faces = result["hard_faces"]
        heuristic, _ = self._heuristic()
        keys = [_triangle_keys(f["triangles"], len(xy)) for f in faces]
        all_keys = np.concatenate(keys)
        owner = np.repeat(np.arange(len(faces)), [len(k_) for k_ in keys])
        order = np.argsort(all_keys, kind="stable")
        all_keys, owner = all_keys[order], owner[order]
        # Only a triangle with its three vertices in the faces can be one of theirs: the rest
        # (nearly all of the TIN) is not looked up.
        in_faces = np.zeros(len(xy), dtype=bool)
        for f in faces:
            in_faces[f["triangles"].reshape(-1)] = True
        heuristic = heuristic[in_faces[heuristic].all(axis=1)]
        wanted = _triangle_keys(heuristic, len(xy))
        at = np.minimum(np.searchsorted(all_keys, wanted), max(len(all_keys) - 1, 0))
        found = (all_keys[at] == wanted) if len(all_keys) else np.zeros(len(wanted), dtype=bool)
        face_of = np.where(found, owner[at], -1)
        order = np.argsort(face_of, kind="stable")
        bounds = np.searchsorted(face_of[order], np.arange(len(faces) + 1))
        return {id(f): heuristic[order[bounds[i]:bounds[i + 1]]] for i, f in enumerate(faces)}


def _triangle_keys(triangles, n):
    """One integer per triangle, independent of the vertex order."""
    t = np.sort(np.asarray(triangles, dtype=np.int64), axis=1)
    if n < 2 ** 21:
        return (t[:, 0] * n + t[:, 1]) * n + t[:, 2]
    return np.array([f"{a},{b},{c}" for a, b, c in t.tolist()])


def check_objective(objective):
    """The objective as an int, or InputError."""
    number = whole_number(objective)
    if number not in range(len(OBJECTIVES)):
        raise InputError(f"OBJECTIVE must be one of 0..{len(OBJECTIVES) - 1} "
                         f"({', '.join(f'{i} = {name}' for i, name in enumerate(OBJECTIVES))}), "
                         f"got {objective!r}")
    return number


def measure(tin, objective, hull_minima):
    """The objective of a TIN: number of local minima, total edge length, smallest angle
    (degrees), largest triangle area, longest edge, convex interior edges, largest area ratio
    of adjacent triangles or largest vertex degree."""
    if objective == OBJECTIVE_CONVEX_EDGES:
        return float(convex_edge_count(tin.xy, tin.z, tin.triangles))
    if objective == OBJECTIVE_AREA_RATIO:
        return largest_area_ratio(tin.xy, tin.triangles)
    if objective == OBJECTIVE_MAX_DEGREE:
        return float(tin.degree.max()) if len(tin.degree) else 0.0
    if objective == OBJECTIVE_LENGTH:
        return exact_sum(tin.edge_lengths)
    if objective == OBJECTIVE_MIN_ANGLE:
        return float(tin.attributes["min_angle_deg"].min())
    if objective == OBJECTIVE_MAX_AREA:
        return float(tin.attributes["area"].max())
    if objective == OBJECTIVE_MAX_EDGE:
        return float(tin.edge_lengths.max())
    mask = tin.local_min_with_hull if hull_minima else tin.local_min
    return float(mask.sum())


def check_optimized_value(value, result, face_values, objective, xy):
    """The value recomputed from the triangles must be the one the dynamic programs and the
    integer programs optimized (for the bottleneck objectives: the measure of the largest
    rank). The measures are floating point, computed two ways: slivers' angles and areas can
    differ by their rounding, about 1e-16 of the extent's scale, which is allowed for."""
    if objective >= OBJECTIVE_MIN_ANGLE:
        dp_value = float(result["rank_measure"][int(max([result["dp_value"], *face_values]))])
    else:
        dp_value = result["dp_value"] + sum(face_values)
    extent = float(np.ptp(xy, axis=0).max()) if len(xy) else 0.0
    slack = {OBJECTIVE_MIN_ANGLE: 1e-9, OBJECTIVE_MAX_AREA: 1e-12 * extent * extent}
    if objective == OBJECTIVE_MINIMA:
        same = value == dp_value
    else:
        same = math.isclose(value, dp_value, rel_tol=1e-9, abs_tol=slack.get(objective, 0.0))
    if not same:
        raise RuntimeError(f"internal error: the optimized value {dp_value} differs from the "
                           f"value of the result {value}")
