"""The TIN result object and the Delaunay entry point."""
from functools import cached_property

import numpy as np

try:
    from . import _native
except ImportError as exc:  # say what to do instead of a puzzling partial-import message
    raise ImportError(
        "the native module optimal_tin.core._native is missing or was built for another Python "
        "(it must be built for /usr/bin/python3, the one QGIS runs): run `make build` "
        f"(or `make install`) in the repository ({exc})") from exc
from .errors import CanceledError, CollinearPointsError, DuplicatePointsError, InputError
from .measures import (edge_lengths, edges_from_triangles, exact_sum, local_minima, stab_loads,
                       stabbing_number, triangle_attributes, vertex_degrees)
from .points import PointSet, prepare_points


class Tin:
    """A triangulation of a point set with elevations, and its measures (computed on demand).

    Attributes
    ----------
    xy, z, ids : the points (see ``docs/data-model.md``)
    triangles : int32 (m, 3), counter-clockwise
    halfedges : int32 (3m,) or None
    optimal : bool, whether the triangulation is proven optimal for the objective that made it
    """

    def __init__(self, points, triangles, halfedges=None, optimal=False, progress=None,
                 is_canceled=None):
        self.points = points
        self.triangles = np.ascontiguousarray(triangles, dtype=np.int32)
        self.halfedges = halfedges
        self.optimal = optimal
        self.zero_area = np.zeros(len(self.triangles), dtype=bool)
        self._callbacks = dict(progress=progress, is_canceled=is_canceled)

    xy = property(lambda self: self.points.xy)
    z = property(lambda self: self.points.z)
    ids = property(lambda self: self.points.ids)

    @cached_property
    def edges(self):
        return edges_from_triangles(self.triangles, self.halfedges)

    @cached_property
    def edge_lengths(self):
        return edge_lengths(self.xy, self.edges)

    @cached_property
    def degree(self):
        return vertex_degrees(len(self.z), self.edges)

    @cached_property
    def on_hull(self):
        """Points on the convex hull boundary (exact; includes points inside hull edges).

        A triangulation with half-edges covers the hull with every hull point as a vertex, so the
        hull points are the ends of the half-edges without a twin; otherwise the exact hull.
        """
        if self.halfedges is None:
            return _native.convex_hull_mask(self.xy)
        mask = np.zeros(len(self.z), dtype=bool)
        mask[self.triangles.reshape(-1)[self.halfedges < 0]] = True
        return mask

    @cached_property
    def local_min_with_hull(self):
        return local_minima(self.z, self.edges)

    @cached_property
    def local_min(self):
        """Local minima, hull vertices excluded."""
        return self.local_min_with_hull & ~self.on_hull

    @cached_property
    def order(self):
        """Number of points strictly inside each triangle's circumcircle (-1: degenerate).

        When every edge is locally Delaunay the Delaunay lemma proves all orders are 0, and the
        linear certificate replaces the circle searches.
        """
        if self.halfedges is not None and _native.locally_delaunay(self.xy, self.triangles,
                                                                   self.halfedges):
            return np.zeros(len(self.triangles), dtype=np.int32)
        return _call_native(_native.triangle_orders, self.xy, self.triangles, **self._callbacks)

    @cached_property
    def stab_loads(self):
        """Edges crossing each axis-parallel stab (``measures.stab_loads``)."""
        return stab_loads(self.xy, self.edges)

    @cached_property
    def stabbing_number(self):
        return stabbing_number(self.stab_loads)

    @cached_property
    def attributes(self):
        return triangle_attributes(self.xy, self.z, self.triangles)

    #: The measures behind ``summary()``, computed one at a time so that a cancel is seen between
    #: them (each takes well under a second at 1e6 points).
    MEASURES = ("edges", "edge_lengths", "degree", "on_hull", "local_min_with_hull", "local_min",
                "order", "attributes", "stab_loads")

    def summary(self, progress=None, is_canceled=None):
        """The outputs every algorithm reports (names as in the Processing results).

        ``progress(fraction)`` and ``is_canceled()`` are called between the measures; a cancel
        raises CanceledError.
        """
        for done, name in enumerate(self.MEASURES):
            if is_canceled is not None and is_canceled():
                raise CanceledError("canceled")
            getattr(self, name)
            if progress is not None:
                progress((done + 1) / len(self.MEASURES))
        return {
            "NUM_POINTS": len(self.z),
            "NUM_TRIANGLES": len(self.triangles),
            "LOCAL_MINIMA": int(self.local_min.sum()),
            "LOCAL_MINIMA_WITH_HULL": int(self.local_min_with_hull.sum()),
            "TOTAL_LENGTH": exact_sum(self.edge_lengths),
            "MAX_ORDER": int(self.order.max()) if len(self.order) else 0,
            "MIN_ANGLE": float(self.attributes["min_angle_deg"].min()) if len(self.triangles) else 0.0,
            "STABBING_NUMBER": self.stabbing_number,
            "OPTIMAL": bool(self.optimal),
        }


def delaunay(points, z=None, progress=None, is_canceled=None):
    """Delaunay TIN of elevation points.

    Parameters
    ----------
    points : PointSet, or array_like (n, 2) of x, y (then ``z`` is required)
    progress : callable(fraction in [0, 1]), optional
    is_canceled : callable() -> bool, optional; polled about every 50 ms, also inside native code

    Returns
    -------
    Tin, with ``optimal = True`` (the Delaunay triangulation is what was asked for).

    Examples
    --------
    >>> tin = delaunay([[0, 0], [1, 0], [0, 1], [1, 1]], z=[1.0, 2.0, 3.0, 0.5])
    >>> tin.triangles.shape, tin.summary()["LOCAL_MINIMA_WITH_HULL"]
    ((2, 3), 2)
    """
    if not isinstance(points, PointSet):
        if z is None:
            raise InputError("z is required when points are given as an array")
        points = prepare_points(points, z)
    triangles, halfedges = _call_native(_native.delaunay, points.xy, progress=progress,
                                        is_canceled=is_canceled)
    return Tin(points, triangles, halfedges, optimal=True, progress=progress,
               is_canceled=is_canceled)


def tin_from_triangles(points, triangles, progress=None, is_canceled=None):
    """Wrap an existing triangulation (e.g. read from a layer) to measure it.

    Triangles are turned counter-clockwise with the exact orientation predicate; zero-area
    triangles are kept (their order is -1) and marked in ``tin.zero_area``.
    """
    triangles = np.array(triangles, dtype=np.int32)
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise InputError(f"triangles must have shape (m, 3), got {triangles.shape}")
    if len(triangles) and (triangles.min() < 0 or triangles.max() >= len(points)):
        raise InputError("triangle vertex index out of range")
    orientation = _native.triangle_orientations(points.xy, triangles)
    clockwise = orientation < 0
    triangles[clockwise] = triangles[clockwise][:, [0, 2, 1]]
    tin = Tin(points, triangles, progress=progress, is_canceled=is_canceled)
    tin.zero_area = orientation == 0
    return tin


def _call_native(function, *args, progress=None, is_canceled=None):
    """Call a native function, mapping its exceptions to the façade's."""
    try:
        return function(*args, progress, is_canceled)
    except _native.Canceled as exc:
        raise CanceledError("canceled") from exc
    except _native.CollinearError as exc:
        raise CollinearPointsError(
            f"all points are collinear ({exc}); a TIN needs points that span an area") from exc
    except _native.DuplicateError as exc:
        raise DuplicatePointsError(f"duplicate points: {exc}", count=None) from exc
