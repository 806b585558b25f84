"""optimaltin:polygontin — the optimal order-k TIN of each polygon, its boundary kept."""
import os

import numpy as np
from qgis.core import (QgsProcessing, QgsProcessingException, QgsProcessingOutputNumber,
                       QgsProcessingParameterEnum, QgsProcessingParameterFeatureSource,
                       QgsProcessingParameterField, QgsProcessingParameterFileDestination,
                       QgsWkbTypes)

from .common import (DUPLICATE_OPTIONS, DUPLICATES, HELP_DEFINITIONS, HELP_OUTPUTS, INPUT,
                     OUTPUT, OUTPUT_EDGES, OUTPUT_MESH, OUTPUT_VERTICES, TinAlgorithmBase,
                     Z_FIELD, callbacks, check_canceled, core, measure, sub_feedback)
from .orderk_tin import (HULL_MINIMA, K, OBJECTIVE, OBJECTIVE_OPTIONS, TIME_LIMIT,
                         add_order_k_parameters)
from ..io import qgis_io

POLYGON = "POLYGON"


EXTRA_OUTPUTS = (
    ("POLYGONS_TRIANGULATED", "Polygons triangulated", QgsProcessingOutputNumber),
    ("POLYGONS_WITHOUT_TRIANGULATION", "Polygons with no order-K triangulation (skipped)",
     QgsProcessingOutputNumber),
    ("SMALLEST_FEASIBLE_K", "Largest, over the skipped polygons, of the smallest K that has a "
     "triangulation (-1: none skipped)", QgsProcessingOutputNumber),
    ("DROPPED_POINTS", "Points not strictly inside any polygon", QgsProcessingOutputNumber),
    ("NUM_POLYGONS", "Regions bounded by fixed edges", QgsProcessingOutputNumber),
    ("EXACT_FALLBACK_FACES", "Faces solved by the integer program", QgsProcessingOutputNumber),
)

HELP = """
<p>Builds the <b>optimal order-k TIN of a polygon</b> with the points inside it: the polygon's
boundary (outer ring and holes: a survey area, a lake shore, a parcel) is kept as TIN edges, and
among the triangulations whose triangles have at most K points inside their circumcircles, the one
with the <b>fewest local minima</b> or the <b>least total edge length</b> is found and proven
optimal (Silveira &amp; van Kreveld, "Optimal higher order Delaunay triangulations of
polygons"). One TIN per polygon feature (each part of a multipolygon on its own), all in one
output with the feature's id in <code>polygon_id</code>.</p>
<h3>Parameters</h3>
<p><b>POLYGON</b>: a polygon layer. Each feature must be valid (no self-intersection, no repeated
vertex, non-zero area, rings not touching); an invalid one stops the run with its feature id.<br>
<b>INPUT</b> (optional): elevation points; those strictly inside a polygon become TIN vertices,
the others are dropped (DROPPED_POINTS counts them).<br>
<b>Z_FIELD</b> (optional): the elevation field of INPUT (empty: the geometry's Z).<br>
<b>Elevation of the boundary vertices</b>: the polygon's own Z (PolygonZ); without Z, the z of
the nearest INPUT point (inside or outside the polygon); without INPUT, z = 0 (fine for the
length objective).<br>
<b>K</b> (default 2), <b>OBJECTIVE</b> (0 = fewest local minima, 1 = least total edge length,
2 = largest smallest angle, 3 = smallest largest triangle area, 4 = shortest longest edge,
5 = most convex edges (the surface a convex function across the edge), 6 = smallest largest
ratio of the areas of two adjacent triangles, 7 = smallest largest vertex degree) and
<b>TIME_LIMIT</b> as in optimaltin:orderktin. Objectives 5-7 are solved by dynamic programming
on a polygon without points inside or holes (Theorems 2 and 4 of the paper), otherwise by one
exact integer program over the polygon (a few thousand points at most). <b>HULL_MINIMA</b>: count the polygon's boundary
vertices (outer ring and holes) as local minima too.</p>
<p><b>Order</b>: the number of the polygon's points (its vertices and the points inside) strictly
inside a triangle's circumcircle, also points the boundary hides; boundary edges themselves have
no condition. So a polygon may have no order-K triangulation: it is then skipped with a warning
that gives the smallest K that has one (SMALLEST_FEASIBLE_K); if no polygon can be triangulated
the run stops.</p>
""" + HELP_OUTPUTS + """
<p>Here the triangles, edges and vertices also carry <code>polygon_id</code>; the corners of a
polygon's boundary have negative ids in <code>v0, v1, v2, fid_in</code>: -1 - their position in
the polygon's rings (outer ring first); <code>on_hull</code> marks the boundary vertices (they take the hull's place in
LOCAL_MINIMA and LOCAL_MINIMA_WITH_HULL).</p>
""" + HELP_DEFINITIONS


class PolygonTinAlgorithm(TinAlgorithmBase):
    """Optimal order-k TIN per polygon feature, around ``core.polygon_tin``."""

    ALGORITHM_ID = "polygontin"
    DISPLAY_NAME = "Optimal order-k TIN of polygons"
    HELP = HELP
    LAYER_OUTPUT_NAMES = (OUTPUT, OUTPUT_EDGES, OUTPUT_VERTICES)

    def initAlgorithm(self, config=None):  # noqa: N802
        self.addParameter(QgsProcessingParameterFeatureSource(
            POLYGON, "Polygons", [QgsProcessing.TypeVectorPolygon]))
        self.addParameter(QgsProcessingParameterFeatureSource(
            INPUT, "Elevation points inside (optional)", [QgsProcessing.TypeVectorPoint],
            optional=True))
        self.addParameter(QgsProcessingParameterField(
            Z_FIELD, "Elevation field (empty: the geometry's Z)", parentLayerParameterName=INPUT,
            type=QgsProcessingParameterField.Numeric, optional=True))
        self.addParameter(QgsProcessingParameterEnum(
            DUPLICATES, "Duplicate x,y points", options=list(DUPLICATE_OPTIONS), defaultValue=0))
        add_order_k_parameters(self, "Count boundary vertices as local minima",
                               "Time limit for the exact fallback (seconds, per polygon)")
        self.addLayerOutputParameters(self.LAYER_OUTPUT_NAMES, optional={OUTPUT_EDGES, OUTPUT_VERTICES})
        self.addParameter(QgsProcessingParameterFileDestination(
            OUTPUT_MESH, "Mesh", fileFilter="2DM (*.2dm);;UGRID (*.nc)", optional=True,
            createByDefault=False))
        self.addSummaryOutputs()
        for name, description, cls in EXTRA_OUTPUTS:
            self.addOutput(cls(name, description))

    def readPolygons(self, parameters, context, feedback):
        """[(feature id, [(rings xy, rings z or None), ...] one per part)], crs."""
        source = self.parameterAsSource(parameters, POLYGON, context)
        if source is None:
            raise QgsProcessingException(self.invalidSourceError(parameters, POLYGON))
        has_z = QgsWkbTypes.hasZ(source.wkbType())
        features = []
        for feature in source.getFeatures():
            check_canceled(feedback)
            geometry = feature.geometry()
            if geometry.isNull() or geometry.isEmpty():
                raise QgsProcessingException(f"POLYGON feature {feature.id()} has no geometry")
            parts = []
            for part in geometry.constParts():
                rings = [part.exteriorRing()] + [part.interiorRing(i)
                                                 for i in range(part.numInteriorRings())]
                # QGIS rings are closed: the last point repeats the first.
                xy = [np.array([[p.x(), p.y()] for p in r.points()[:-1]]) for r in rings]
                z = [np.array([p.z() for p in r.points()[:-1]]) for r in rings] if has_z else None
                parts.append((xy, z))
            features.append((feature.id(), parts))
        if not features:
            raise QgsProcessingException("POLYGON has no features")
        return features, source.sourceCrs()

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        self.requireNative()
        plans = self.planOutputs(parameters, context, self.LAYER_OUTPUT_NAMES)
        mesh_path = self.parameterAsFileOutput(parameters, OUTPUT_MESH, context)
        if mesh_path and os.path.splitext(mesh_path)[1].lower() not in qgis_io.MESH_EXTENSIONS:
            raise QgsProcessingException("OUTPUT_MESH must end in .2dm or .nc (UGRID)")
        k = self.parameterAsInt(parameters, K, context)
        objective = self.parameterAsEnum(parameters, OBJECTIVE, context)
        hull = self.parameterAsBoolean(parameters, HULL_MINIMA, context)
        limit = self.parameterAsDouble(parameters, TIME_LIMIT, context)
        steps = sub_feedback(4, feedback)
        steps.setCurrentStep(0)
        steps.pushInfo("Reading the polygons and points")
        features, crs = self.readPolygons(parameters, context, steps)
        points = None
        if parameters.get(INPUT) not in (None, ""):
            points, _ = self.readPoints(parameters, context, steps, z_required=True)
        if points is None and objective in (core.OBJECTIVE_MINIMA, core.OBJECTIVE_CONVEX_EDGES) and not any(
                z is not None for _, parts in features for _, z in parts):
            raise QgsProcessingException(
                f"{OBJECTIVE_OPTIONS[objective].lower()} needs elevations: give INPUT "
                "points or a PolygonZ layer")

        steps.setCurrentStep(1)
        tins, polygon_ids, skipped, smallest, dropped = [], [], 0, -1, 0
        used = np.zeros(len(points) if points is not None else 0, dtype=bool)
        total = sum(len(parts) for _, parts in features)
        done = 0
        try:
            for fid, parts in features:
                for rings, ring_z in parts:
                    check_canceled(steps)
                    part_feedback = _PartFeedback(steps, done, total)
                    done += 1
                    vertex_z = np.concatenate(ring_z) if ring_z is not None else None
                    if vertex_z is not None and not np.isfinite(vertex_z).all():
                        vertex_z = None  # PolygonZ with NaN z: fall back to the points
                    try:
                        polygon = core.prepare_polygon(
                            rings[0], rings[1:],
                            points.xy if points is not None else (),
                            points.z if points is not None else None, vertex_z)
                    except core.InputError as exc:
                        raise QgsProcessingException(f"POLYGON feature {fid}: {exc}") from exc
                    steps.pushInfo(f"Polygon {fid}: {polygon.num_boundary} boundary vertices, "
                                   f"{len(polygon.z) - polygon.num_boundary} points inside")
                    try:
                        tin = core.polygon_tin(polygon, k=k, objective=objective,
                                               boundary_minima=hull, time_limit=limit,
                                               log=steps.pushInfo, **callbacks(part_feedback))
                    except core.NoTriangulationError as exc:
                        skipped += 1
                        smallest = max(smallest, exc.smallest_k if exc.smallest_k is not None else -1)
                        steps.reportError(f"Polygon {fid} skipped: {exc}", fatalError=False)
                        continue
                    except core.InputError as exc:
                        raise QgsProcessingException(f"POLYGON feature {fid}: {exc}") from exc
                    if points is not None:
                        used |= _inside_mask(points.xy, polygon)
                    ids = np.empty(len(polygon.z), dtype=np.int64)
                    ids[:polygon.num_boundary] = -1 - np.arange(polygon.num_boundary)
                    ids[polygon.num_boundary:] = (points.ids[_inside_index(points.xy, polygon)]
                                                  if points is not None else [])
                    tin.points.ids = ids
                    tins.append(tin)
                    polygon_ids.append(fid)
                    r = tin.report
                    steps.pushInfo(f"Polygon {fid}: {r.num_polygons} regions, "
                                   f"{r.exact_fallback_faces} by the integer program, value "
                                   f"{r.value:g}{'' if r.optimal else ' (not proven optimal)'}; "
                                   f"{r.seconds:.1f} s")
            if not tins:
                raise QgsProcessingException(
                    f"no polygon has an order-{k} triangulation; the smallest K that triangulates "
                    f"them all is {smallest}")
            dropped = int((~used).sum()) if points is not None else 0
            if dropped:
                steps.pushInfo(f"{dropped} point(s) not strictly inside any polygon were dropped")
            merged = core.merge_tins(tins)
            steps.setCurrentStep(2)
            steps.pushInfo("Measuring the TIN")
            summary = measure(merged, steps)
            names = [p.name for p in plans]
            layers = self.tinLayers(merged, names, steps)
            pid = np.asarray(polygon_ids, dtype=np.int64)
            if OUTPUT in layers:
                layers[OUTPUT].fields["polygon_id"] = pid[merged.polygon_of_triangle]
            if OUTPUT_EDGES in layers:
                edges = layers[OUTPUT_EDGES].connectivity
                layers[OUTPUT_EDGES].fields["polygon_id"] = pid[merged.polygon_of_vertex[edges[:, 0]]]
            if OUTPUT_VERTICES in layers:
                layers[OUTPUT_VERTICES].fields["polygon_id"] = pid[merged.polygon_of_vertex]
        except core.CanceledError as exc:
            raise QgsProcessingException("Canceled: nothing was written") from exc
        check_canceled(steps)
        steps.setCurrentStep(3)
        steps.pushInfo("Writing the outputs")
        mesh = (mesh_path, np.column_stack([merged.xy, merged.z]), merged.triangles) if mesh_path else None
        results = self.writeOutputs(plans, layers, crs, parameters, context, steps, mesh=mesh)
        results.update(summary)
        results.update({
            "POLYGONS_TRIANGULATED": len(tins), "POLYGONS_WITHOUT_TRIANGULATION": skipped,
            "SMALLEST_FEASIBLE_K": smallest, "DROPPED_POINTS": dropped,
            "NUM_POLYGONS": sum(t.report.num_polygons for t in tins),
            "EXACT_FALLBACK_FACES": sum(t.report.exact_fallback_faces for t in tins)})
        return results


def _inside_index(xy, polygon):
    """Positions in ``xy`` of the polygon's inner points (they keep their order)."""
    inner = polygon.xy[polygon.num_boundary:]
    if not len(inner):
        return np.zeros(0, dtype=np.int64)
    keys = xy.view(np.complex128).reshape(-1)
    order = np.argsort(keys)
    at = np.searchsorted(keys[order], inner.view(np.complex128).reshape(-1))
    return order[at]


def _inside_mask(xy, polygon):
    mask = np.zeros(len(xy), dtype=bool)
    mask[_inside_index(xy, polygon)] = True
    return mask


class _PartFeedback:
    """Feedback-like progress for part ``index`` of ``total`` (the façade's callbacks)."""

    def __init__(self, feedback, index, total):
        self.feedback, self.index, self.total = feedback, index, total

    def setProgress(self, percent):  # noqa: N802
        self.feedback.setProgress((self.index + percent / 100.0) / self.total * 100.0)

    def isCanceled(self):  # noqa: N802
        return self.feedback.isCanceled()
