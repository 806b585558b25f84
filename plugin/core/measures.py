"""Measures of a TIN computed from its arrays: edges, degrees, local minima, triangle shape.

Combinatorial facts (hull membership, triangle order) come from the native core's exact
predicates; lengths, areas and angles are floating point on a fixed structure.
"""
import numpy as np


def edges_from_triangles(triangles, halfedges=None):
    """Undirected edges ``(E, 2)`` int32 with ``edges[:, 0] < edges[:, 1]``.

    With ``halfedges`` (twins, -1 on the hull) this is linear; otherwise edges are deduplicated.
    """
    triangles = np.asarray(triangles)
    start = triangles.reshape(-1)
    end = triangles[:, [1, 2, 0]].reshape(-1)
    if halfedges is not None:
        e = np.arange(len(start))
        once = (halfedges < 0) | (e < halfedges)
        a, b = start[once], end[once]
    else:
        a, b = start, end
    edges = np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1).astype(np.int32)
    if halfedges is None:
        key = edges[:, 0].astype(np.int64) << 32 | edges[:, 1].astype(np.int64)
        _, first = np.unique(key, return_index=True)
        edges = edges[np.sort(first)]
    return edges


def vertex_degrees(n, edges):
    """Number of TIN neighbours of each of the ``n`` vertices."""
    return np.bincount(edges.reshape(-1), minlength=n).astype(np.int32)


def local_minima(z, edges, exclude=None):
    """Mask of local minima: vertices all of whose neighbours are higher in ``(z, index)``.

    ``exclude`` (bool mask, e.g. hull vertices) removes vertices from the result. A vertex with
    no neighbour at all is not a local minimum (it is not part of the TIN).
    """
    n = len(z)
    a, b = edges[:, 0], edges[:, 1]
    # (z, index) order: a < b always, so a is lower exactly when z[a] <= z[b].
    higher = np.where(z[a] <= z[b], b, a)
    is_min = np.zeros(n, dtype=bool)
    is_min[edges.reshape(-1)] = True
    is_min[higher] = False
    if exclude is not None:
        is_min &= ~exclude
    return is_min


def edge_lengths(xy, edges):
    """Planimetric (2D) length of each edge."""
    d = xy[edges[:, 1]] - xy[edges[:, 0]]
    return np.hypot(d[:, 0], d[:, 1])


def triangle_attributes(xy, z, triangles):
    """Per-triangle ``area`` (2D), ``slope_deg``, ``aspect_deg`` and ``min_angle_deg``.

    Aspect is the compass direction the facet faces downhill, clockwise from north (0..360);
    flat facets get aspect -1. Coordinates are taken relative to the triangle's first vertex,
    which keeps full precision at UTM magnitudes.
    """
    p0 = xy[triangles[:, 0]]
    u = xy[triangles[:, 1]] - p0
    v = xy[triangles[:, 2]] - p0
    z0 = z[triangles[:, 0]]
    du = z[triangles[:, 1]] - z0
    dv = z[triangles[:, 2]] - z0
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    area = 0.5 * np.abs(cross)
    # Plane z = z0 + gx*dx + gy*dy through the three vertices.
    with np.errstate(divide="ignore", invalid="ignore"):
        gx = (du * v[:, 1] - dv * u[:, 1]) / cross
        gy = (dv * u[:, 0] - du * v[:, 0]) / cross
    gradient = np.hypot(gx, gy)
    slope = np.degrees(np.arctan(gradient))
    aspect = np.degrees(np.arctan2(-gx, -gy)) % 360.0
    aspect = np.where(gradient > 0, aspect, -1.0)
    w = v - u
    lengths = np.stack([np.hypot(u[:, 0], u[:, 1]), np.hypot(w[:, 0], w[:, 1]),
                        np.hypot(v[:, 0], v[:, 1])], axis=1)
    # The smallest angle is opposite the shortest side: atan2(|cross|, dot) is accurate there.
    shortest = np.argmin(lengths, axis=1)
    vectors = ((u, v), (-u, w), (-v, -w))  # angle at vertex 0, 1, 2 lies between these sides
    opposite_vertex = np.array([2, 0, 1])[shortest]  # side i joins vertices i and i+1
    min_angle = np.empty(len(triangles))
    for k, (a, b) in enumerate(vectors):
        sel = opposite_vertex == k
        dot = a[sel, 0] * b[sel, 0] + a[sel, 1] * b[sel, 1]
        min_angle[sel] = np.degrees(np.arctan2(np.abs(cross[sel]), dot))
    return {"area": area, "slope_deg": slope, "aspect_deg": aspect, "min_angle_deg": min_angle}
