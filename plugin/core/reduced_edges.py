"""Reduced edge set for the stabbing integer program (Alvarez, Fekete & Schmidt, Section 4.3).

Start from the convex hull edges; for an edge and one of its sides, add the two other edges of
the smallest triangle (least perimeter) on that side with an input point as apex; repeat from
every new edge on both sides. The least-perimeter apex gives an empty triangle (a point inside
a triangle abc makes a shorter path from a to b than through c), so the set grows like a
triangulation around each edge, about linearly in the number of points.

Perimeters are compared in floating point: the set only restricts which triangles the program
may use (a heuristic); the triangles themselves come from the exact enumeration.
"""
from collections import deque

import numpy as np


def reduced_edges(xy, hull_sides, extra_edges=None):
    """Undirected edges ``(E, 2)`` int32, ``[:, 0] < [:, 1]``, of the reduced edge set.

    ``hull_sides``: the hull edges directed with the interior on the left; ``extra_edges``
    (optional) are added to the result as they are (e.g. Delaunay edges, so that a
    triangulation is always available). O(E n) with numpy, for moderate n.
    """
    x, y = xy[:, 0], xy[:, 1]
    edges = set()
    queue = deque()

    def add(a, b):
        key = (min(a, b), max(a, b))
        if key not in edges:
            edges.add(key)
            queue.append((a, b))  # left side of a -> b
            queue.append((b, a))  # left side of b -> a

    for a, b in np.asarray(hull_sides, dtype=np.int64):
        key = (min(a, b), max(a, b))
        edges.add(key)
        queue.append((int(a), int(b)))
    while queue:
        a, b = queue.popleft()
        # Points strictly left of a -> b (floating sign; near-zero ones only change the set).
        side = (x[b] - x[a]) * (y - y[a]) - (y[b] - y[a]) * (x - x[a])
        left = np.flatnonzero(side > 0)
        if len(left) == 0:
            continue
        perimeter = np.hypot(x[left] - x[a], y[left] - y[a]) + np.hypot(x[left] - x[b],
                                                                        y[left] - y[b])
        c = int(left[np.argmin(perimeter)])
        add(a, c)
        add(c, b)
    result = np.array(sorted(edges), dtype=np.int32).reshape(-1, 2)
    if extra_edges is not None and len(extra_edges):
        extra = np.sort(np.asarray(extra_edges, dtype=np.int32), axis=1)
        result = np.unique(np.concatenate([result, extra]), axis=0)
    return result
