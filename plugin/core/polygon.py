"""Optimal order-k triangulation of a polygon with points inside (Silveira & van Kreveld, 3-5).

The polygon's boundary (outer ring and holes) is in the TIN; the points inside are its other
vertices. The native core enumerates the admissible triangles inside the polygon, finds the fixed
edges and the regions they bound, and solves the simply connected regions by dynamic
programming; regions with components inside (holes, loose points) go to the exact integer
program (``face_ilp``). See ``docs/algorithms/polygontin.md``.

Definitions: the point set is the polygon's vertices (outer ring, then each hole) followed by the
points inside, in that order (it breaks ties in z). The order of a triangle counts every point of
that set strictly inside its circumcircle, also vertices the boundary hides; boundary edges have
no order condition. So a polygon may have no order-k triangulation: ``smallest_order`` finds the
least k that has one.
"""
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from . import _native
from .errors import CanceledError, InputError
from .coupled_ilp import solve_coupled
from .face_ilp import INFEASIBLE, solve_face
from .measures import adjacent_pairs
from .order_k import (COUPLED_OBJECTIVES, OBJECTIVE_AREA_RATIO, OBJECTIVE_CONVEX_EDGES,
                      OBJECTIVE_LENGTH, OBJECTIVE_MAX_DEGREE, OBJECTIVE_MINIMA, check_objective,
                      check_optimized_value, measure, vertex_rank)
from .parameters import check_k, check_time_limit
from .points import PointSet
from .tin import Tin, _call_native

#: Faces larger than this are not given to the integer program (see order_k).
MAX_INTEGER_PROGRAM_TRIANGLES = 250_000


class NoTriangulationError(InputError):
    """The polygon has no order-k triangulation for the K asked; ``smallest_k`` is the least
    order that has one (None when it was not computed)."""

    def __init__(self, message, k, smallest_k=None):
        super().__init__(message)
        self.k, self.smallest_k = k, smallest_k


@dataclass
class Polygon:
    """A polygon ready for triangulation: its vertices and the points inside, and its boundary
    edges directed with the polygon on their left (outer ring counter-clockwise, holes
    clockwise)."""

    xy: np.ndarray  #: float64 (n, 2): outer ring, each hole, then the points inside
    z: np.ndarray  #: float64 (n,)
    boundary: np.ndarray  #: int32 (b, 2)
    num_boundary: int  #: the first num_boundary points are ring vertices
    num_rings: int = 1  #: outer ring + holes
    dropped: int = 0  #: points given that were not strictly inside (or sat on a vertex)

    @property
    def on_boundary(self):
        mask = np.zeros(len(self.z), dtype=bool)
        mask[:self.num_boundary] = True
        return mask


@dataclass
class PolygonReport:
    """What a polygon run did."""

    k: int
    objective: int
    value: float = 0.0  #: objective of the result, recomputed from its triangles
    optimal: bool = True
    num_polygons: int = 0  #: regions bounded by fixed edges
    max_polygon_triangles: int = 0
    exact_fallback_faces: int = 0
    faces: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    seconds: float = 0.0


def _ring(coords, what):
    ring = np.ascontiguousarray(coords, dtype=np.float64)
    if ring.ndim != 2 or ring.shape[1] < 2:
        raise InputError(f"{what} must be a list of (x, y) vertices")
    ring = ring[:, :2]
    if len(ring) > 1 and (ring[0] == ring[-1]).all():
        ring = ring[:-1]  # closed as in WKT/GeoJSON
    if len(ring) < 3:
        raise InputError(f"{what} has {len(ring)} distinct vertices; a polygon needs 3")
    if not np.isfinite(ring).all():
        raise InputError(f"{what} has NaN or infinite coordinates")
    return ring


def _counter_clockwise(ring):
    """Exact orientation of a simple ring: the turn at its lowest (then leftmost) vertex."""
    i = int(np.lexsort((ring[:, 0], ring[:, 1]))[0])
    a, b, c = (ring[(i - 1) % len(ring)], ring[i], ring[(i + 1) % len(ring)])
    ax, ay, bx, by, cx, cy = (Fraction(float(v)) for v in (*a, *b, *c))
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0


def prepare_polygon(outer, holes=(), inner=(), inner_z=None, vertex_z=None):
    """Validate a polygon and the points given for its inside.

    Parameters
    ----------
    outer : (m, 2) array_like, the outer ring (either orientation, closed or not)
    holes : sequence of rings
    inner : (p, 2) array_like, points; those not strictly inside are dropped (counted)
    inner_z : (p,) heights of ``inner``
    vertex_z : (m + sum of hole sizes,) heights of the ring vertices in ring order, or None:
        then each vertex takes the z of the nearest inner point (0 without inner points)

    Raises InputError naming what is wrong (self-intersection, repeated vertex, zero area,
    rings that touch).
    """
    import shapely.geometry as sg  # noqa: PLC0415 (GEOS only where polygons are used)
    from shapely.prepared import prep  # noqa: PLC0415
    from shapely.validation import explain_validity  # noqa: PLC0415

    rings = [_ring(outer, "the outer ring")] + [_ring(h, f"hole {i + 1}") for i, h in enumerate(holes)]
    vertices = np.concatenate(rings)
    keys = np.sort(vertices.view(np.complex128).reshape(-1))
    if (keys[1:] == keys[:-1]).any():
        raise InputError("the polygon repeats a vertex (the same x, y twice); remove the "
                         "duplicate vertices (e.g. with Remove duplicate vertices)")
    shape = sg.Polygon(rings[0], rings[1:])
    if not shape.is_valid:
        raise InputError(f"the polygon is not valid: {explain_validity(shape)}; repair it "
                         "(e.g. with Fix geometries) and run again")
    if shape.area == 0:
        raise InputError("the polygon has zero area")
    for i in range(len(rings)):
        for j in range(i + 1, len(rings)):
            if sg.LinearRing(rings[i]).intersects(sg.LinearRing(rings[j])):
                raise InputError(f"rings {i} and {j} of the polygon touch (0 = outer ring); "
                                 "separate them or merge the holes")
    oriented = [r if _counter_clockwise(r) == (i == 0) else r[::-1] for i, r in enumerate(rings)]
    if vertex_z is not None:
        vz = np.asarray(vertex_z, dtype=np.float64)
        if vz.shape != (len(vertices),) or not np.isfinite(vz).all():
            raise InputError("vertex_z must hold one finite z per ring vertex")
        # Follow the orientation flips.
        parts, start = [], 0
        for i, r in enumerate(rings):
            part = vz[start:start + len(r)]
            parts.append(part if oriented[i] is r else part[::-1])
            start += len(r)
        vz = np.concatenate(parts)
    vertices = np.concatenate(oriented)

    inner = np.asarray(inner, dtype=np.float64).reshape(-1, 2)
    inner_z = np.zeros(len(inner)) if inner_z is None else np.asarray(inner_z, dtype=np.float64)
    if inner_z.shape != (len(inner),):
        raise InputError("inner_z must hold one z per inner point")
    if len(inner) and not (np.isfinite(inner).all() and np.isfinite(inner_z).all()):
        raise InputError("points inside have NaN or infinite coordinates or z")
    inside = prep(shape)
    keep = np.fromiter((inside.contains(sg.Point(x, y)) for x, y in inner), dtype=bool,
                       count=len(inner))
    kept, kept_z = inner[keep], inner_z[keep]
    if vertex_z is None:
        # The nearest point given (inside or not: points just outside carry the shore's z).
        if len(inner):
            from scipy.spatial import cKDTree  # noqa: PLC0415
            _, which = cKDTree(inner).query(vertices)
            vz = inner_z[which]
        else:
            vz = np.zeros(len(vertices))
    if len(kept):
        both = np.sort(np.concatenate([kept, vertices]).view(np.complex128).reshape(-1))
        if (both[1:] == both[:-1]).any():
            raise InputError("points inside repeat the x, y of another point; merge them first")
    boundary, start = [], 0
    for r in oriented:
        idx = np.arange(start, start + len(r))
        boundary.append(np.column_stack([idx, np.roll(idx, -1)]))
        start += len(r)
    return Polygon(np.ascontiguousarray(np.concatenate([vertices, kept])),
                   np.ascontiguousarray(np.concatenate([vz, kept_z])),
                   np.ascontiguousarray(np.concatenate(boundary), dtype=np.int32),
                   len(vertices), num_rings=len(oriented), dropped=int((~keep).sum()))


def polygon_tin(polygon, k=2, objective=OBJECTIVE_MINIMA, boundary_minima=False,
                time_limit=600.0, progress=None, is_canceled=None, log=None, smallest=True):
    """Optimal order-k TIN of a ``Polygon`` (``prepare_polygon``).

    Returns a Tin (points: the polygon's vertices and inner points; ``on_hull`` = on the
    boundary) with ``report`` (a PolygonReport). Raises NoTriangulationError when the polygon
    has no order-k triangulation; with ``smallest`` its ``smallest_k`` is computed.

    Examples
    --------
    >>> p = prepare_polygon([[0, 0], [4, 0], [4, 4], [0, 4]], inner=[[1, 2]], inner_z=[5])
    >>> polygon_tin(p, k=0, objective=1).report.num_polygons
    1
    """
    start = time.monotonic()
    k = check_k(k)
    objective = check_objective(objective)
    # Objectives 5-7: dynamic programs (Theorems 2 and 4) on a polygon without points inside or
    # holes, else one integer program over the whole polygon.
    coupled = objective in COUPLED_OBJECTIVES
    by_program = coupled and (polygon.num_rings > 1 or len(polygon.z) > polygon.num_boundary)
    check_time_limit(time_limit)
    rank = vertex_rank(polygon.z)

    def native_progress(fraction):
        if progress is not None:
            progress(0.9 * fraction)

    result = _call_native(
        lambda xy, p, c: _native.polygon_orderk(xy, polygon.boundary, rank, native_k(polygon, k),
                                                objective,
                                                bool(boundary_minima), p, c, polygon.z),
        polygon.xy, progress=native_progress, is_canceled=is_canceled)
    _check_canceled(is_canceled)
    report = PolygonReport(k=k, objective=objective)
    report.stats = dict(result["stats"])
    sizes = result["region_triangles"]
    report.num_polygons = len(sizes)
    report.max_polygon_triangles = int(sizes.max()) if len(sizes) else 0
    if result["infeasible"]:
        raise _no_triangulation(polygon, k, smallest, time_limit, is_canceled)
    pieces = [result["triangles"]]
    faces = result["hard_faces"]
    report.exact_fallback_faces = len(faces)
    deadline = time.monotonic() + time_limit
    face_values = []
    if by_program:
        pieces = [_solve_whole(polygon, result["domain"], objective, time_limit, report, log,
                               lambda: _no_triangulation(polygon, k, smallest, time_limit,
                                                         is_canceled))]
    for number, face in enumerate(faces):
        if is_canceled is not None and is_canceled():
            raise CanceledError("canceled")
        size = len(face["triangles"])
        remaining = deadline - time.monotonic()
        if remaining <= 0 or size > MAX_INTEGER_PROGRAM_TRIANGLES:
            why = ("TIME_LIMIT used up" if remaining <= 0 else
                   f"{size} order-k triangles, more than the integer program takes")
            raise InputError(f"a face of the polygon could not be triangulated ({why}); "
                             "raise TIME_LIMIT or lower K")
        triangles, value, optimal, message = solve_face(polygon.xy, rank, face, objective,
                                                        remaining)
        if message == INFEASIBLE:
            raise _no_triangulation(polygon, k, smallest, time_limit, is_canceled)
        if value is None:
            raise InputError(f"a face of the polygon ({size} order-k triangles) found no "
                             f"triangulation: {message}; raise TIME_LIMIT")
        face_values.append(value)
        pieces.append(triangles)
        report.optimal &= optimal
        report.faces.append({"regions": face["regions"].tolist(), "candidate_triangles": size,
                             "optimal": optimal, "message": message})
        if log is not None:
            log(f"face {number + 1}/{len(faces)} ({size} order-k triangles): integer program "
                f"{message}")
        if progress is not None:
            progress(0.9 + 0.1 * (number + 1) / len(faces))
    points = PointSet(polygon.xy, polygon.z, np.arange(len(polygon.z), dtype=np.int64))
    tin = Tin(points, np.concatenate(pieces), optimal=report.optimal, progress=progress,
              is_canceled=is_canceled)
    tin.on_hull = polygon.on_boundary
    report.value = measure(tin, objective, boundary_minima)
    if not coupled:
        check_optimized_value(report.value, result, face_values, objective, polygon.xy)
    elif not by_program:
        _check_coupled_value(tin, report.value, objective, result)
    tin.report = report
    report.seconds = time.monotonic() - start
    return tin


def native_k(polygon, k):
    """K capped at n - 3: a circumcircle holds no more points (the native structures grow with
    K)."""
    return min(k, max(len(polygon.xy) - 3, 0))


def has_triangulation(polygon, k, time_limit=60.0, is_canceled=None):
    """Whether the polygon has an order-k triangulation (True/False; None when an integer
    program could not decide within ``time_limit``)."""
    rank = vertex_rank(polygon.z)
    result = _call_native(
        lambda xy, p, c: _native.polygon_orderk(xy, polygon.boundary, rank,
                                                native_k(polygon, check_k(k)),
                                                OBJECTIVE_LENGTH, False, p, c),
        polygon.xy, is_canceled=is_canceled)
    if result["infeasible"]:
        return False
    for face in result["hard_faces"]:
        _, value, _, message = solve_face(polygon.xy, rank, face, OBJECTIVE_LENGTH, time_limit)
        if message == INFEASIBLE:
            return False
        if value is None:
            return None
    return True


def smallest_order(polygon, start=0, time_limit=60.0, is_canceled=None):
    """The least k >= start for which the polygon has an order-k triangulation: doubling, then
    bisection (existence is monotone in k). A polygon has a triangulation, and no triangle has
    more than n - 3 points in its circle, so k = n - 3 always has one and the search ends."""
    cap = max(len(polygon.z) - 3, 0)
    if start >= cap or has_triangulation(polygon, start, time_limit, is_canceled):
        return min(start, cap)
    low, high = start, min(cap, max(1, 2 * start))  # low: infeasible
    while high < cap and not has_triangulation(polygon, high, time_limit, is_canceled):
        _check_canceled(is_canceled)
        low, high = high, min(cap, 2 * high)
    while high - low > 1:
        _check_canceled(is_canceled)
        middle = (low + high) // 2
        if has_triangulation(polygon, middle, time_limit, is_canceled):
            high = middle
        else:
            low = middle
    return high


def _check_canceled(is_canceled):
    if is_canceled is not None and is_canceled():
        raise CanceledError("canceled")


def _no_triangulation(polygon, k, smallest, time_limit, is_canceled):
    least = smallest_order(polygon, k + 1, time_limit, is_canceled) if smallest else None
    hint = f"; the smallest K with one is {least}" if least is not None else ""
    return NoTriangulationError(
        f"the polygon has no order-{k} triangulation{hint} (points close to a long boundary "
        "edge put many points in the circle of every triangle on it: densifying the boundary to "
        "about the point spacing, e.g. with Densify by interval, lowers the order needed)",
        k, least)


def merge_tins(tins):
    """One Tin holding several polygons' TINs side by side (vertices are not shared, so their
    measures stay per polygon); ``polygon_of_triangle`` / ``polygon_of_vertex`` give each
    part's position in ``tins``. Orders are the parts' own (each counts its own points)."""
    offsets = np.cumsum([0] + [len(t.z) for t in tins])
    points = PointSet(np.concatenate([t.xy for t in tins]), np.concatenate([t.z for t in tins]),
                      np.concatenate([t.ids for t in tins]))
    triangles = np.concatenate([t.triangles + o for t, o in zip(tins, offsets)])
    merged = Tin(points, triangles, optimal=all(t.optimal for t in tins))
    merged.order = np.concatenate([np.asarray(t.order, dtype=np.int32) for t in tins])
    merged.on_hull = np.concatenate([t.on_hull for t in tins])
    merged.polygon_of_triangle = np.repeat(np.arange(len(tins)), [len(t.triangles) for t in tins])
    merged.polygon_of_vertex = np.repeat(np.arange(len(tins)), [len(t.z) for t in tins])
    return merged


def _solve_whole(polygon, domain, objective, time_limit, report, log, no_triangulation):
    """Objectives 5-7 on a polygon with points inside or holes: one integer program over all
    its admissible triangles (``coupled_ilp``). Returns the triangles."""
    size = len(domain["triangles"])
    if size > MAX_INTEGER_PROGRAM_TRIANGLES:
        raise InputError(f"the polygon has {size} order-k triangles, more than the integer "
                         "program takes; lower K or split the polygon")
    triangles, _, optimal, message = solve_coupled(polygon.xy, polygon.z, domain, objective,
                                                   time_limit)
    if message == INFEASIBLE:
        raise no_triangulation()
    if triangles is None:
        raise InputError(f"the polygon ({size} order-k triangles) found no triangulation: "
                         f"{message}; raise TIME_LIMIT")
    report.exact_fallback_faces = 1
    report.optimal &= optimal
    report.faces.append({"regions": list(range(report.num_polygons)),
                         "candidate_triangles": size, "optimal": optimal, "message": message})
    if log is not None:
        log(f"the whole polygon ({size} order-k triangles): integer program {message}")
    return triangles


def _check_coupled_value(tin, value, objective, result):
    """The value recomputed from the triangles must be the dynamic program's: its non-convex
    interior edges, largest area ratio or largest degree."""
    if objective == OBJECTIVE_CONVEX_EDGES:
        same = len(adjacent_pairs(tin.triangles)[0]) - value == result["dp_value"]
    elif objective == OBJECTIVE_AREA_RATIO:
        same = math.isclose(value, result["pair_ratio"], rel_tol=1e-9)
    else:
        same = value == result["dp_value"]
    if not same:
        raise RuntimeError(f"internal error: the value of the result {value} differs from the "
                           f"dynamic program's ({result['dp_value']}, {result['pair_ratio']})")
