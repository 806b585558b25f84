"""Helpers of the QGIS tests: layers from numpy arrays, running algorithms, reading back."""
import math

import numpy as np
from osgeo import ogr, osr
from qgis.core import (QgsFeature, QgsGeometry, QgsMultiPoint, QgsPoint, QgsProcessingContext,
                       QgsProcessingFeedback, QgsProject, QgsVectorLayer)

ogr.UseExceptions()


def memory_points(xy, z=None, crs="EPSG:28992", field_values=None, field_type="double",
                  geometry=None):
    """A memory point layer: PointZ when ``z`` is given (else Point), optional attribute ``h``.

    ``field_values`` fills a field ``h`` (None entries are NULL) of ``field_type``.
    """
    geometry = geometry or ("PointZ" if z is not None else "Point")
    options = [f"crs={crs}"] if crs else []
    if field_values is not None:
        options += [f"field=h:{field_type}", "field=name:string"]
    uri = geometry + ("?" + "&".join(options) if options else "")
    layer = QgsVectorLayer(uri, "points", "memory")
    assert layer.isValid(), uri
    features = []
    for i, (x, y) in enumerate(np.asarray(xy, dtype=float).tolist()):
        f = QgsFeature(layer.fields())
        if z is not None:
            f.setGeometry(QgsGeometry(QgsPoint(x, y, float(z[i]))))
        else:
            f.setGeometry(QgsGeometry(QgsPoint(x, y)))
        if field_values is not None:
            v = field_values[i]
            f.setAttributes([None if v is None else (float(v) if field_type == "double" else v),
                             f"p{i}"])
        features.append(f)
    ok, _ = layer.dataProvider().addFeatures(features)
    assert ok and layer.featureCount() == len(features)
    return layer


def memory_multipoints(parts, crs="EPSG:28992"):
    """A MultiPointZ memory layer; ``parts`` is a list of lists of (x, y, z)."""
    layer = QgsVectorLayer(f"MultiPointZ?crs={crs}", "multi", "memory")
    features = []
    for group in parts:
        multi = QgsMultiPoint()
        for x, y, z in group:
            multi.addGeometry(QgsPoint(float(x), float(y), float(z)))
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry(multi))
        features.append(f)
    assert layer.dataProvider().addFeatures(features)[0]
    return layer


def memory_polygons(rings, crs="EPSG:28992", z=True):
    """A Polygon(Z) memory layer; ``rings`` are lists of (x, y[, z]) corners (not closed)."""
    layer = QgsVectorLayer(f"{'PolygonZ' if z else 'Polygon'}?crs={crs}", "polys", "memory")
    features = []
    for ring in rings:
        coords = ", ".join(" ".join(repr(float(c)) for c in p) for p in list(ring) + [ring[0]])
        wkt = f"Polygon{' Z' if z else ''} (({coords}))"
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromWkt(wkt))
        features.append(f)
    assert layer.dataProvider().addFeatures(features)[0]
    return layer


def gpkg_points(path, xyz, epsg=28992, layer="points"):
    """A PointZ GeoPackage written with the plugin's own writer (fast for large inputs)."""
    from optimal_tin.io import gpkg_write
    xyz = np.ascontiguousarray(xyz, dtype=np.float64)
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    gpkg_write.write_layers(str(path), [gpkg_write.Layer(layer, "POINT Z", xyz,
                                                         np.arange(len(xyz)), {})],
                            srs=gpkg_write.Srs("EPSG", epsg, srs.ExportToWkt()), replace_file=True)
    return str(path)


class RecordingFeedback(QgsProcessingFeedback):
    """Keeps warnings, infos and progress values."""

    def __init__(self):
        super().__init__()
        self.warnings, self.infos, self.progress = [], [], []
        self.progressChanged.connect(self.progress.append)

    def pushWarning(self, warning):  # noqa: N802 (QGIS's name)
        self.warnings.append(warning)
        super().pushWarning(warning)

    def pushInfo(self, info):  # noqa: N802
        self.infos.append(info)
        super().pushInfo(info)


def run(algorithm, parameters, feedback=None, context=None):
    import processing
    feedback = feedback or QgsProcessingFeedback()
    if context is None:
        context = QgsProcessingContext()
        context.setProject(QgsProject.instance())
        context.setFeedback(feedback)
    return processing.run(f"optimaltin:{algorithm}", parameters, feedback=feedback,
                          context=context)


def ogr_layer(path, name):
    """(geometry type name, field names and types, feature count, EPSG code, features) via OGR."""
    ds = ogr.Open(str(path))
    layer = ds.GetLayerByName(name)
    assert layer is not None, f"{name} not in {[ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())]}"
    defn = layer.GetLayerDefn()
    fields = [(defn.GetFieldDefn(i).GetName(), defn.GetFieldDefn(i).GetTypeName())
              for i in range(defn.GetFieldCount())]
    srs = layer.GetSpatialRef()
    epsg = None
    if srs is not None:
        srs.AutoIdentifyEPSG()
        epsg = srs.GetAuthorityCode(None)
    rows = []
    for feature in layer:
        geometry = feature.GetGeometryRef()
        rows.append((feature.GetFID(), geometry.GetPoints() if geometry.GetGeometryCount() == 0
                     else geometry.GetGeometryRef(0).GetPoints(),
                     [feature.GetField(i) for i in range(defn.GetFieldCount())]))
    info = dict(geometry=ogr.GeometryTypeToName(layer.GetGeomType()), fields=fields,
                count=layer.GetFeatureCount(), epsg=epsg, rows=rows,
                layers=[ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())])
    return info


def layer_arrays(layer, names):
    """{field name: numpy array} of a QGIS vector layer (any source)."""
    values = {name: [] for name in names}
    for feature in layer.getFeatures():
        for name in names:
            values[name].append(feature[name])
    return {name: np.asarray(v) for name, v in values.items()}


def independent_minima(tri_ids, vertex_ids, z):
    """LOCAL_MINIMA and LOCAL_MINIMA_WITH_HULL from triangle corner ids alone.

    Neighbours come from the triangles' edges; "higher" is (z, feature id) (input order of a
    GeoPackage = ascending fid); hull vertices are the ends of edges used by one triangle only
    (for a triangulation of all points this is every point on the convex hull boundary).
    """
    order = {int(v): i for i, v in enumerate(vertex_ids)}
    key = {int(v): (float(z[i]), int(v)) for i, v in enumerate(vertex_ids)}
    count = {}
    for a, b, c in np.asarray(tri_ids).tolist():
        for u, v in ((a, b), (b, c), (c, a)):
            e = (min(u, v), max(u, v))
            count[e] = count.get(e, 0) + 1
    lowest = {v: True for v in order}
    for u, v in count:
        if key[u] < key[v]:
            lowest[v] = False
        else:
            lowest[u] = False
    hull = {v for e, k in count.items() if k == 1 for v in e}
    with_hull = sum(lowest.values())
    without = sum(1 for v, is_min in lowest.items() if is_min and v not in hull)
    return without, with_hull, len(hull)


def euler_triangles(n, h):
    return 2 * n - h - 2


def close(a, b, rel=1e-12):
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-12)
