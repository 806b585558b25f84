"""optimaltin:tinstatistics — measures an existing TIN given as a layer of triangles."""
import numpy as np
from qgis.core import (QgsProcessing, QgsProcessingException,
                       QgsProcessingParameterEnum, QgsProcessingParameterFeatureSource,
                       QgsProcessingParameterField, QgsWkbTypes)

from ..io import qgis_io
from .common import (DUPLICATE_OPTIONS, DUPLICATES, HELP_DEFINITIONS, INPUT, OUTPUT_VERTICES,
                     Z_FIELD, TinAlgorithmBase, callbacks, check_canceled, core, measure,
                     sub_feedback, warn_if_geographic)

VERTICES = "VERTICES"
#: Integer fields of our own triangles output: the input feature ids of the corners.
ID_FIELDS = ("v0", "v1", "v2")
RESULTS = ("NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL",
           "TOTAL_LENGTH", "MAX_ORDER", "MIN_ANGLE", "STABBING_NUMBER")
NEEDS_Z = ("LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL")

HELP = f"""
<p>Measures an existing TIN given as a layer of triangles: one this plugin wrote, QGIS's own
<i>Delaunay triangulation</i> (<code>qgis:delaunaytriangulation</code>), or any other. Reports the
number of vertices and triangles, local minima (spurious pits), total edge length, the maximum
triangle order and the smallest angle.</p>
<h3>Parameters</h3>
<p><b>INPUT</b>: a polygon layer in which every feature is one triangle (a polygon, or a one-part
multipolygon, without holes, whose ring has exactly three corners). Anything else is refused with
the number of offending features and the first feature id. Corners are merged into vertices by
exact x,y equality.</p>
<p><b>Where z comes from</b>: by default from the triangles' geometry Z (a vertex with different z in
two triangles is an error). QGIS's Delaunay tool writes 2D polygons: give the points the TIN was
made from as <b>VERTICES</b> (matched to the corners by exact x,y; every corner must match) with
their z from the geometry or from <b>Z_FIELD</b>, and <b>DUPLICATES</b> for repeated x,y among them
(as in delaunaytin). With a 2D layer and no VERTICES, local minima cannot be counted: LOCAL_MINIMA
and LOCAL_MINIMA_WITH_HULL are left out of the results with a warning (the planar measures are
still reported) and OUTPUT_VERTICES is refused.</p>
<p><b>Input order</b> (which breaks ties in z): the order of VERTICES when given; otherwise, when the
layer has integer fields <code>v0, v1, v2</code> that map one-to-one to its vertices (our own
output), ascending input feature id, which reproduces exactly the figures optimaltin:delaunaytin
reported; otherwise the order in which vertices first appear in the layer.</p>
<p><b>OUTPUT_VERTICES</b> (optional) PointZ: <code>fid_in</code> (the VERTICES feature id, the
<code>v0/v1/v2</code> id, or the vertex number in order of first appearance), <code>z</code>,
<code>degree</code>, <code>on_hull</code>, <code>local_min</code> (0/1 integers).</p>
<h3>Results</h3>
<p>NUM_POINTS (vertices), NUM_TRIANGLES, LOCAL_MINIMA, LOCAL_MINIMA_WITH_HULL, TOTAL_LENGTH (2D),
MAX_ORDER (most vertices strictly inside any triangle's circumcircle, decided exactly; 0 for a
Delaunay TIN), MIN_ANGLE (degrees) and STABBING_NUMBER (the most edges crossed by one
axis-parallel line through no vertex: one vertical line per gap between consecutive distinct x
values, likewise horizontal; an edge counts when its ends lie strictly on opposite sides). Hull vertices are the vertices on the boundary of the convex
hull of all vertices. A zero-area triangle is reported in a warning; it gives MIN_ANGLE 0 and
does not count in MAX_ORDER.</p>
{HELP_DEFINITIONS}
"""


class TinStatisticsAlgorithm(TinAlgorithmBase):
    """Reads triangles, merges their corners into vertices, measures with the core."""

    ALGORITHM_ID = "tinstatistics"
    DISPLAY_NAME = "TIN statistics"
    HELP = HELP

    def initAlgorithm(self, config=None):  # noqa: N802 (QGIS's name)
        self.addParameter(QgsProcessingParameterFeatureSource(
            INPUT, "Triangles", [QgsProcessing.TypeVectorPolygon]))
        self.addParameter(QgsProcessingParameterFeatureSource(
            VERTICES, "Vertices with elevation (for a 2D triangles layer)",
            [QgsProcessing.TypeVectorPoint], optional=True))
        self.addParameter(QgsProcessingParameterField(
            Z_FIELD, "Elevation field of the vertices (empty: their Z)",
            parentLayerParameterName=VERTICES, type=QgsProcessingParameterField.Numeric,
            optional=True))
        self.addParameter(QgsProcessingParameterEnum(
            DUPLICATES, "Duplicate x,y among the vertices", options=list(DUPLICATE_OPTIONS),
            defaultValue=0))
        self.addLayerOutputParameters((OUTPUT_VERTICES,), optional=(OUTPUT_VERTICES,))
        self.addSummaryOutputs(RESULTS)

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        self.requireNative()
        plans = self.planOutputs(parameters, context, (OUTPUT_VERTICES,))
        steps = sub_feedback(3, feedback)

        steps.setCurrentStep(0)
        source = self.parameterAsSource(parameters, INPUT, context)
        if source is None:
            raise QgsProcessingException(self.invalidSourceError(parameters, INPUT))
        if QgsWkbTypes.geometryType(source.wkbType()) != QgsWkbTypes.PolygonGeometry:
            raise QgsProcessingException(
                "INPUT must be a layer of triangles (polygons); it is "
                f"{QgsWkbTypes.displayString(source.wkbType()) or 'a table without geometry'}. "
                "For elevation points use optimaltin:delaunaytin")
        crs = source.sourceCrs()
        warn_if_geographic(crs, "INPUT", steps)
        features = None
        progress = callbacks(steps)["progress"]
        if qgis_io.direct_file_source(parameters.get(INPUT),
                                      self.parameterAsVectorLayer(parameters, INPUT, context)):
            path, layer_name = self.parameterAsCompatibleSourceLayerPathAndLayerName(
                parameters, INPUT, context, ["gpkg", "shp"], "gpkg", steps)
            features = qgis_io.read_triangle_file(path, layer_name or None, ID_FIELDS, steps,
                                                  progress)
        if features is None:  # memory layers, selections, filters, other providers
            features = qgis_io.read_triangle_features(source, ID_FIELDS, steps, progress)
        if len(features.fids) == 0:
            raise QgsProcessingException("INPUT has no triangles: choose a non-empty layer")
        check_canceled(steps)

        vertices = merge_corners(features)
        with_vertices = self.parameterAsSource(parameters, VERTICES, context) is not None
        if vertices.bad_z is not None and not with_vertices:
            fid, (x, y), z_values = vertices.bad_z
            raise QgsProcessingException(
                f"the vertex at x={x!r}, y={y!r} has z {z_values[0]!r} in one triangle and "
                f"{z_values[1]!r} in another (first in feature id {fid}): the triangles do not "
                "form one TIN; fix the layer or give VERTICES to take z from the points")
        if vertices.repeated:
            raise QgsProcessingException(
                f"{len(vertices.repeated)} feature(s) of INPUT repeat a corner, so they are not "
                f"triangles (first: feature id {vertices.repeated[0]}); remove them")

        has_z = features.has_z
        if with_vertices:
            points = self.pointsFromVertices(vertices, parameters, context, steps)
            has_z = True
        else:
            points = self.pointsFromLayer(vertices, has_z, steps)
        if not has_z and plans:
            raise QgsProcessingException(
                "INPUT has no Z, so the vertices' z and local minima are unknown: give VERTICES "
                "(the points the TIN was made from, with Z or Z_FIELD) or leave OUTPUT_VERTICES "
                "empty")
        steps.setCurrentStep(1)
        try:
            point_set = core.prepare_points(points.xy, points.z, points.ids)
            tin = core.tin_from_triangles(point_set, points.triangles, **callbacks(steps))
            if tin.zero_area.any():
                first = int(features.fids[np.flatnonzero(tin.zero_area)[0]])
                steps.pushWarning(f"{int(tin.zero_area.sum())} triangle(s) have zero area "
                                  f"(first: feature id {first}); their order is reported as -1")
            summary = measure(tin, steps)
            layers = self.tinLayers(tin, [p.name for p in plans], steps)
        except core.CanceledError as exc:
            raise QgsProcessingException("Canceled: nothing was written") from exc
        except core.InputError as exc:
            raise QgsProcessingException(f"INPUT: {exc}") from exc
        check_canceled(steps)
        results = {name: summary[name] for name in RESULTS}
        if not has_z:
            for name in NEEDS_Z:
                del results[name]
            steps.pushWarning(
                "INPUT has no Z: local minima cannot be counted, LOCAL_MINIMA and "
                "LOCAL_MINIMA_WITH_HULL are not reported. Give VERTICES (the points the TIN was "
                "made from) to count them.")

        steps.setCurrentStep(2)
        results.update(self.writeOutputs(plans, layers, crs, parameters, context, steps))
        return results

    def pointsFromVertices(self, vertices, parameters, context, feedback):
        """z, ids and input order from the VERTICES layer, matched to the corners by exact xy."""
        point_set, _ = self.readPoints(parameters, context, feedback, input_name=VERTICES,
                                       z_name=Z_FIELD, duplicates_name=DUPLICATES, what="VERTICES")
        match = match_xy(vertices.xy, point_set.xy)
        missing = np.flatnonzero(match < 0)
        if len(missing):
            x, y = vertices.xy[missing[0]]
            raise QgsProcessingException(
                f"{len(missing)} TIN vertex(es) have no point in VERTICES with exactly the same "
                f"x,y (first: x={x!r}, y={y!r}); VERTICES must be the points the TIN was made "
                "from (same coordinates, same CRS)")
        used = np.unique(match)  # ascending row of VERTICES = its input order
        if len(used) < len(point_set):
            feedback.pushInfo(f"{len(point_set) - len(used)} point(s) of VERTICES are not TIN "
                              "vertices and were ignored")
        new_index = np.full(len(point_set), -1, dtype=np.int64)
        new_index[used] = np.arange(len(used))
        return Vertices(point_set.xy[used], point_set.z[used], point_set.ids[used],
                        new_index[match][vertices.triangles])

    @staticmethod
    def pointsFromLayer(vertices, has_z, feedback):
        """z from the geometry; order and ids from v0/v1/v2 when they are the vertices' ids."""
        z = vertices.z if has_z else np.zeros(len(vertices.xy))
        ids = vertices.ids
        if ids is None:
            if vertices.id_fields_present:
                feedback.pushInfo("the fields v0, v1, v2 do not identify the vertices one-to-one; "
                                  "input order = order of first appearance")
            return Vertices(vertices.xy, z, np.arange(len(z), dtype=np.int64), vertices.triangles)
        order = np.argsort(ids, kind="stable")
        new_index = np.empty(len(order), dtype=np.int64)
        new_index[order] = np.arange(len(order))
        return Vertices(vertices.xy[order], z[order], ids[order], new_index[vertices.triangles])


class Vertices:
    """Distinct vertices (xy, z, ids) and triangles as rows of them."""

    def __init__(self, xy, z, ids, triangles, **extra):
        self.xy, self.z, self.ids, self.triangles = xy, z, ids, triangles
        self.__dict__.update(extra)


def merge_corners(features):
    """Merge triangle corners with exactly equal x,y into vertices, numbered by first appearance.

    Returns Vertices with ``ids`` set from the v0/v1/v2 fields when they map one-to-one to the
    vertices (else None), ``bad_z`` (the first vertex with two different z, or None) and
    ``repeated`` (feature ids of triangles with a repeated corner).
    """
    m = len(features.fids)
    corners = features.xyz.reshape(-1, 3)
    xy = corners[:, :2]
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    sorted_xy = xy[order]
    start = np.concatenate(([True], (sorted_xy[1:] != sorted_xy[:-1]).any(axis=1)))
    group = np.empty(len(corners), dtype=np.int64)
    group[order] = np.cumsum(start) - 1
    n = int(start.sum())
    first = np.full(n, len(corners), dtype=np.int64)
    np.minimum.at(first, group, np.arange(len(corners)))
    rank = np.empty(n, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(n)
    vertex = rank[group]  # vertex number of each corner, by first appearance
    first_corner = np.sort(first)
    vxy = xy[first_corner]
    z = corners[first_corner, 2]
    triangles = vertex.reshape(m, 3)

    bad_z = None
    if features.has_z:
        differs = np.flatnonzero(~((corners[:, 2] == z[vertex])
                                   | (np.isnan(corners[:, 2]) & np.isnan(z[vertex]))))
        if len(differs):
            c = int(differs[0])
            bad_z = (int(features.fids[c // 3]), tuple(vxy[vertex[c]]),
                     (float(z[vertex[c]]), float(corners[c, 2])))
    repeated = [int(features.fids[i]) for i in np.flatnonzero(
        (triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
        | (triangles[:, 0] == triangles[:, 2]))]

    ids = None
    present = all(name in features.attributes for name in ID_FIELDS)
    if present:
        corner_ids = np.stack([features.attributes[name] for name in ID_FIELDS], axis=1).reshape(-1)
        vid = np.full(n, -1, dtype=np.int64)
        vid[vertex] = corner_ids
        consistent = (vid[vertex] == corner_ids).all() and (vid >= 0).all()
        if consistent and len(np.unique(vid)) == n:
            ids = vid
    return Vertices(vxy, z, ids, triangles, bad_z=bad_z, repeated=repeated,
                    id_fields_present=present)


def match_xy(a, b):
    """For each row of ``a``, the row of ``b`` (distinct rows) with exactly the same x,y, or -1."""
    k = len(b)
    both = np.concatenate([b, a])
    from_a = np.concatenate([np.zeros(k, dtype=bool), np.ones(len(a), dtype=bool)])
    order = np.lexsort((from_a, both[:, 1], both[:, 0]))  # within equal x,y the b row first
    s = both[order]
    start = np.concatenate(([True], (s[1:] != s[:-1]).any(axis=1)))
    group_start = np.maximum.accumulate(np.where(start, np.arange(len(s)), 0))
    first_of_group = order[group_start]
    positions = np.flatnonzero(from_a[order])
    candidate = first_of_group[positions]
    match = np.full(len(a), -1, dtype=np.int64)
    match[order[positions] - k] = np.where(candidate < k, candidate, -1)
    return match

