"""Measures of a TIN computed from its arrays: edges, degrees, local minima, triangle shape.

Combinatorial facts (hull membership, triangle order) come from the native core's exact
predicates; lengths, areas and angles are floating point on a fixed structure.
"""
import math

import numpy as np


def edges_from_triangles(triangles, halfedges=None):
    """Undirected edges ``(E, 2)`` int32 with ``edges[:, 0] < edges[:, 1]``.

    With ``halfedges`` (twins, -1 on the hull) this is one native linear pass; otherwise the
    sides are deduplicated natively (any triangles; each edge in the order of its first side).
    """
    from . import _native
    if halfedges is not None:
        return _native.unique_edges(triangles, halfedges)
    return _native.unique_edges_of_triangles(np.asarray(triangles, dtype=np.int32).reshape(-1, 3))


def vertex_degrees(n, edges):
    """Number of TIN neighbours of each of the ``n`` vertices."""
    return np.bincount(edges.reshape(-1), minlength=n).astype(np.int32)


def local_minima(z, edges, exclude=None):
    """Mask of local minima: vertices all of whose neighbours are higher in ``(z, index)``.

    ``exclude`` (bool mask, e.g. hull vertices) removes vertices from the result. A vertex with
    no neighbour at all is not a local minimum (it is not part of the TIN). Heights are
    compared as float64 (exact for float heights and int32 ranks); the edges may run either way.
    """
    from . import _native
    is_min = _native.local_minima(np.asarray(z, dtype=np.float64),
                                  np.asarray(edges, dtype=np.int32).reshape(-1, 2)).view(bool)
    if exclude is not None:
        is_min &= ~exclude
    return is_min


def edge_lengths(xy, edges):
    """Planimetric (2D) length of each edge: ``np.hypot`` of the coordinate differences, in one
    native pass."""
    from . import _native
    return _native.edge_lengths(np.asarray(xy, dtype=np.float64),
                                np.asarray(edges, dtype=np.int32).reshape(-1, 2))


def exact_sum(values):
    """``math.fsum(values)`` (the sum rounded once), natively; ``math.fsum`` itself where that
    is not finite, for its result or its OverflowError."""
    from . import _native
    values = np.asarray(values, dtype=np.float64)
    total = _native.exact_sum(values)
    return total if math.isfinite(total) else math.fsum(values)


def compare_total_length(xy, a, b):
    """The exact sign (-1, 0, 1) of the total length of edges ``a`` minus that of ``b`` (each
    ``(E, 2)`` point indices), the lengths Euclidean over the double coordinates ``xy``."""
    from . import _native
    return _native.compare_total_length(np.asarray(xy, dtype=np.float64),
                                        np.asarray(a, dtype=np.int32).reshape(-1, 2),
                                        np.asarray(b, dtype=np.int32).reshape(-1, 2))


def triangle_attributes(xy, z, triangles):
    """Per-triangle ``area`` (2D), ``slope_deg``, ``aspect_deg`` and ``min_angle_deg``.

    Aspect is the compass direction the facet faces downhill, clockwise from north (0..360);
    flat facets get aspect -1. Computed natively in one pass (see measures.hpp).
    """
    from . import _native
    return _native.triangle_shapes(xy, z, triangles)


def stab_loads(xy, edges):
    """Crossings of every axis-parallel stab: ``((x_values, vertical), (y_values, horizontal))``.

    The stabs are the lines through no input point, one per gap between consecutive distinct
    coordinates: vertical stab ``g`` lies between ``x_values[g]`` and ``x_values[g + 1]``. An
    edge crosses a stab when its endpoints are strictly on opposite sides, so an edge whose ends
    have coordinate ranks ``r < s`` crosses gaps ``r .. s - 1``: a difference array. Exact (only
    comparisons of the input doubles).
    """
    result = []
    for axis in (0, 1):
        values, rank = np.unique(xy[:, axis], return_inverse=True)
        ends = rank[edges]
        lo, hi = ends.min(axis=1), ends.max(axis=1)
        size = len(values)
        change = np.bincount(lo, minlength=size) - np.bincount(hi, minlength=size)
        result.append((values, np.cumsum(change)[:size - 1].astype(np.int64)))
    return tuple(result)


def stabbing_number(loads):
    """The largest load over both axes of ``stab_loads`` (0 when there is no stab)."""
    return int(max([0] + [int(l.max()) for _, l in loads if len(l)]))


def adjacent_pairs(triangles):
    """The interior edges of a triangulation as pairs of triangles: ``(quads (p, 4), rows (p, 2))``
    with quad ``(x, y, w, a)`` for the edge x-y between the counter-clockwise triangles
    ``(x, y, w)`` and ``(y, x, a)``, and ``rows`` the positions of those two triangles."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    m = len(t)
    x = t.reshape(-1)
    y = t[:, [1, 2, 0]].reshape(-1)
    w = t[:, [2, 0, 1]].reshape(-1)
    row = np.repeat(np.arange(m), 3)
    n = int(t.max()) + 1 if m else 0
    key = x * n + y
    order = np.argsort(key)
    twin = np.searchsorted(key[order], y * n + x)
    twin = np.minimum(twin, max(len(order) - 1, 0))
    found = (key[order][twin] == y * n + x) & (x < y) if m else np.zeros(0, dtype=bool)
    other = order[twin[found]]
    quads = np.stack([x[found], y[found], w[found], w[other]], axis=1).astype(np.int32)
    rows = np.stack([row[found], row[other]], axis=1).astype(np.int32)
    return quads, rows


def convex_edge_count(xy, z, triangles):
    """Interior edges where the surface is convex: the far vertex of one triangle strictly above
    the plane of the other (exact)."""
    from . import _native
    quads, _ = adjacent_pairs(triangles)
    return int(np.count_nonzero(_native.convex_edges(xy, z, quads)))


def largest_area_ratio(xy, triangles):
    """The largest ratio of the areas of two triangles sharing an edge (1 when none do)."""
    from . import _native
    _, rows = adjacent_pairs(triangles)
    if not len(rows):
        return 1.0
    _, ratios = _native.area_ratio_ranks(xy, np.asarray(triangles, dtype=np.int32), rows)
    return float(ratios.max())
