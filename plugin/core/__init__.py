"""Optimal TIN core: the Python API over the native triangulation library (no QGIS needed).

    >>> import numpy as np
    >>> from optimal_tin import core
    >>> rng = np.random.default_rng(1)
    >>> pts = core.prepare_points(rng.random((100, 2)), rng.random(100))
    >>> tin = core.delaunay(pts)
    >>> tin.summary()["NUM_TRIANGLES"] == 2 * 100 - int(tin.on_hull.sum()) - 2
    True

See ``docs/data-model.md`` for the arrays and definitions.
"""
from .errors import CanceledError, CollinearPointsError, DuplicatePointsError, InputError
from .points import (DUPLICATE_RULES, DUPLICATES_ERROR, DUPLICATES_HIGHEST, DUPLICATES_LOWEST,
                     DUPLICATES_MEAN, PointSet, prepare_points)
from .mwt import MwtReport, mwt
from .order_k import (OBJECTIVE_AREA_RATIO, OBJECTIVE_CONVEX_EDGES, OBJECTIVE_LENGTH,
                      OBJECTIVE_MAX_AREA, OBJECTIVE_MAX_DEGREE, OBJECTIVE_MAX_EDGE,
                      OBJECTIVE_MIN_ANGLE, OBJECTIVE_MINIMA, OBJECTIVES, OrderKReport, orderk)
from .polygon import (NoTriangulationError, Polygon, PolygonReport, merge_tins, polygon_tin,
                      prepare_polygon, smallest_order)
from .stabbing import (METHOD_AUTO, METHOD_EXACT, METHOD_HEURISTIC, METHODS, StabbingReport,
                       minstabbing)
from .tin import Tin, delaunay, tin_from_triangles

__all__ = [
    "CanceledError", "CollinearPointsError", "DuplicatePointsError", "InputError",
    "DUPLICATE_RULES", "DUPLICATES_ERROR", "DUPLICATES_HIGHEST", "DUPLICATES_LOWEST",
    "DUPLICATES_MEAN", "PointSet", "prepare_points", "Tin", "delaunay", "tin_from_triangles",
    "OBJECTIVE_LENGTH", "OBJECTIVE_MAX_AREA", "OBJECTIVE_MAX_EDGE", "OBJECTIVE_MIN_ANGLE",
    "OBJECTIVE_MINIMA", "OBJECTIVE_CONVEX_EDGES", "OBJECTIVE_AREA_RATIO", "OBJECTIVE_MAX_DEGREE",
    "OBJECTIVES", "OrderKReport", "orderk",
    "MwtReport", "mwt",
    "NoTriangulationError", "Polygon", "PolygonReport", "merge_tins", "polygon_tin",
    "prepare_polygon", "smallest_order",
    "METHOD_AUTO", "METHOD_EXACT", "METHOD_HEURISTIC", "METHODS", "StabbingReport", "minstabbing",
]
