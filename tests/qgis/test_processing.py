"""The Processing algorithms through ``processing.run`` in a standalone QGIS.

Every bad input gets its message checked; outputs are read back (QGIS and OGR) and checked
against independent counts (Euler's formula, scipy's hull, a local-minimum count from the
triangles alone).
"""
import os
import time

import numpy as np
import pytest
from osgeo import ogr
from qgis.core import (QgsMeshLayer, QgsProcessingContext,
                       QgsProcessingException, QgsProcessingFeedback, QgsProcessingUtils,
                       QgsProject, QgsVectorLayer, QgsWkbTypes)
from scipy.spatial import ConvexHull

from qgis_helpers import (RecordingFeedback, euler_triangles, gpkg_points, independent_minima,
                          layer_arrays, memory_multipoints, memory_points, memory_polygons, ogr_layer,
                          run)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLE = os.path.join(REPO, "resources", "sample", "delft_ahn_flat_urban.gpkg")
TRIANGLE_FIELDS = ["v0", "v1", "v2", "order", "area", "slope_deg", "aspect_deg", "min_angle_deg"]
EDGE_FIELDS = ["v0", "v1", "length"]
VERTEX_FIELDS = ["fid_in", "z", "degree", "on_hull", "local_min"]


def random_xyz(n, seed=0, scale=100.0):
    rng = np.random.default_rng(seed)
    return rng.random((n, 2)) * scale, rng.random(n) * 10.0


def all_outputs():
    return {"OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_EDGES": "TEMPORARY_OUTPUT",
            "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"}


def triangle_set(layer):
    return {tuple(sorted((f["v0"], f["v1"], f["v2"]))) for f in layer.getFeatures()}


def fids(layer):
    return sorted(f.id() for f in layer.getFeatures())


# ---------------------------------------------------------------------------------------------
# Provider


def test_provider_lists_its_algorithms(provider):
    assert provider.id() == "optimaltin" and provider.name() == "Optimal TIN"
    assert not provider.icon().isNull()
    ids = sorted(a.id() for a in provider.algorithms())
    assert ids == ["optimaltin:delaunaytin", "optimaltin:minstabbing", "optimaltin:mwt",
                   "optimaltin:orderktin", "optimaltin:polygontin", "optimaltin:tinstatistics"]
    for algorithm in provider.algorithms():
        assert algorithm.canExecute() == (True, "")
        help_text = algorithm.shortHelpString()
        assert "local minimum" in help_text.lower() and "input order" in help_text.lower()


def test_missing_native_module_disables_algorithms_with_a_fix(provider, monkeypatch):
    from optimal_tin.algorithms import common
    monkeypatch.setattr(common, "NATIVE_IMPORT_ERROR", ImportError("no module named _native"))
    algorithm = provider.algorithm("delaunaytin")
    ok, message = algorithm.canExecute()
    assert not ok and "make install" in message and "_native" in message
    assert "could not be imported" in message  # the module exists in the staged folder
    with pytest.raises(QgsProcessingException, match="make install"):
        run("delaunaytin", {"INPUT": memory_points(*random_xyz(10)), "OUTPUT": "TEMPORARY_OUTPUT"})


# ---------------------------------------------------------------------------------------------
# Happy paths


def test_pointz_layer_gives_a_checked_delaunay_tin():
    xy, z = random_xyz(120, seed=1)
    layer = memory_points(xy, z)
    feedback = RecordingFeedback()
    r = run("delaunaytin", {"INPUT": layer, **all_outputs()}, feedback)
    n, h = 120, len(ConvexHull(xy).vertices)  # random points: no collinear hull points
    assert r["NUM_POINTS"] == n
    assert r["NUM_TRIANGLES"] == euler_triangles(n, h)
    assert r["MAX_ORDER"] == 0 and r["OPTIMAL"] is True
    assert 0 < r["MIN_ANGLE"] < 60
    triangles, edges, vertices = r["OUTPUT"], r["OUTPUT_EDGES"], r["OUTPUT_VERTICES"]
    assert triangles.wkbType() == QgsWkbTypes.PolygonZ
    assert edges.wkbType() == QgsWkbTypes.LineStringZ
    assert vertices.wkbType() == QgsWkbTypes.PointZ
    assert [f.name() for f in triangles.fields()] == TRIANGLE_FIELDS
    assert [f.name() for f in edges.fields()] == EDGE_FIELDS
    assert [f.name() for f in vertices.fields()] == VERTEX_FIELDS
    assert triangles.featureCount() == r["NUM_TRIANGLES"]
    assert edges.featureCount() == 3 * n - h - 3
    assert vertices.featureCount() == n
    # v0, v1, v2 are input feature ids; corners carry the input z.
    input_z = {f.id(): f.geometry().constGet().z() for f in layer.getFeatures()}
    for f in triangles.getFeatures():
        ring = f.geometry().constGet().exteriorRing()
        corner_ids = [f["v0"], f["v1"], f["v2"]]
        assert all(i in input_z for i in corner_ids)
        assert [ring.zAt(k) for k in range(3)] == [input_z[i] for i in corner_ids]
        assert f["order"] == 0 and f["area"] > 0 and 0 <= f["slope_deg"] < 90
    v = layer_arrays(vertices, VERTEX_FIELDS)
    assert v["local_min"].sum() == r["LOCAL_MINIMA"]
    assert v["on_hull"].sum() == h and not (v["local_min"] & v["on_hull"]).any()
    assert v["degree"].sum() == 2 * edges.featureCount()
    tri = layer_arrays(triangles, ["v0", "v1", "v2"])
    expected = independent_minima(np.stack([tri["v0"], tri["v1"], tri["v2"]], 1), v["fid_in"], v["z"])
    assert (r["LOCAL_MINIMA"], r["LOCAL_MINIMA_WITH_HULL"]) == expected[:2]
    assert np.isclose(r["TOTAL_LENGTH"], layer_arrays(edges, ["length"])["length"].sum())
    assert triangles.crs().authid() == "EPSG:28992"
    assert any("Triangulating 120 points" in i for i in feedback.infos)
    assert feedback.progress and max(feedback.progress) == pytest.approx(100)


def test_point_layer_with_z_field():
    xy, z = random_xyz(50, seed=2)
    layer = memory_points(xy, field_values=z.tolist())
    r = run("delaunaytin", {"INPUT": layer, "Z_FIELD": "h", **all_outputs()})
    assert r["NUM_POINTS"] == 50
    by_id = {f.id(): f["h"] for f in layer.getFeatures()}
    for f in r["OUTPUT_VERTICES"].getFeatures():
        assert f["z"] == by_id[f["fid_in"]] == f.geometry().constGet().z()
    # the same as the PointZ layer of the same points
    r2 = run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": "TEMPORARY_OUTPUT"})
    assert triangle_set(r["OUTPUT"]) == triangle_set(r2["OUTPUT"])
    assert r["LOCAL_MINIMA"] == r2["LOCAL_MINIMA"]


def test_multipointz_is_exploded_and_parts_keep_the_feature_id():
    xy, z = random_xyz(30, seed=3)
    parts = [[(*xy[i], z[i]) for i in range(k, min(k + 3, 30))] for k in range(0, 30, 3)]
    layer = memory_multipoints(parts)
    assert layer.featureCount() == 10
    r = run("delaunaytin", {"INPUT": layer, "OUTPUT": "TEMPORARY_OUTPUT",
                            "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    assert r["NUM_POINTS"] == 30
    ids = layer_arrays(r["OUTPUT_VERTICES"], ["fid_in"])["fid_in"]
    assert sorted(np.unique(ids, return_counts=True)[1]) == [3] * 10
    assert set(ids.tolist()) == set(fids(layer))


def test_gridded_points_are_triangulated_completely():
    g = np.arange(12, dtype=float)
    xy = np.array([(x, y) for x in g for y in g])
    r = run("delaunaytin", {"INPUT": memory_points(xy, np.zeros(len(xy))), **all_outputs()})
    n, h = len(xy), 44  # every boundary point of the 12 x 12 grid is a hull vertex
    assert r["NUM_TRIANGLES"] == euler_triangles(n, h) == 2 * 11 * 11
    assert r["MAX_ORDER"] == 0
    assert layer_arrays(r["OUTPUT_VERTICES"], ["on_hull"])["on_hull"].sum() == h
    # a flat grid: the single pit of the (z, input order) rule is the first point, on the hull
    assert (r["LOCAL_MINIMA"], r["LOCAL_MINIMA_WITH_HULL"]) == (0, 1)


# ---------------------------------------------------------------------------------------------
# Bad input


def expect_error(parameters, *fragments, algorithm="delaunaytin"):
    parameters.setdefault("OUTPUT", "TEMPORARY_OUTPUT")
    with pytest.raises(QgsProcessingException) as info:
        run(algorithm, parameters)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_empty_layer():
    expect_error({"INPUT": memory_points(np.zeros((0, 2)), np.zeros(0))}, "no points", "at least 3")


def test_fewer_than_three_points():
    expect_error({"INPUT": memory_points([[0, 0], [1, 1]], [1, 2])}, "2 point(s)", "at least 3")


def test_all_points_collinear():
    xy = np.column_stack([np.arange(10.0), 2 * np.arange(10.0) + 1])
    expect_error({"INPUT": memory_points(xy, np.zeros(10))}, "collinear")


def test_nan_and_infinite_z():
    xy, _ = random_xyz(10, seed=4)
    values = [1.0] * 10
    values[3] = None  # NULL elevation
    expect_error({"INPUT": memory_points(xy, field_values=values), "Z_FIELD": "h"}, "NaN or infinite z")
    values[3] = float("inf")
    expect_error({"INPUT": memory_points(xy, field_values=values), "Z_FIELD": "h"}, "NaN or infinite z")
    z = np.ones(10)
    z[5] = np.nan
    expect_error({"INPUT": memory_points(xy, z)}, "NaN or infinite")


def test_nan_and_infinite_coordinates():
    # QGIS (and GeoPackage) treat a point with a NaN coordinate as an empty point
    xy, z = random_xyz(10, seed=5)
    xy[2, 0] = np.nan
    layer = memory_points(xy, z)
    expect_error({"INPUT": layer}, "1 feature(s) of INPUT have no geometry or NaN coordinates",
                 f"feature id {fids(layer)[2]}")
    xy[2, 0] = np.inf
    expect_error({"INPUT": memory_points(xy, z)}, "NaN or infinite coordinates")


def duplicate_layer():
    xy = np.array([[0, 0], [10, 0], [0, 10], [10, 10], [5, 5], [5, 5], [5, 5], [0, 0]], float)
    z = np.array([1, 2, 3, 4, 7, 5, 9, 6], float)
    return memory_points(xy, z)


def test_duplicates_error_counts_them_and_names_the_choice():
    message = expect_error({"INPUT": duplicate_layer(), "DUPLICATES": 0},
                           "3 point(s) repeat", "DUPLICATES")
    assert "1 (keep lowest z)" in message and "3 (mean z)" in message


@pytest.mark.parametrize("rule, centre_z, corner_z", [(1, 5.0, 1.0), (2, 9.0, 6.0),
                                                      (3, 7.0, 3.5)])
def test_duplicates_merged_by_rule(rule, centre_z, corner_z):
    r = run("delaunaytin", {"INPUT": duplicate_layer(), "DUPLICATES": rule,
                            "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    assert r["NUM_POINTS"] == 5 and r["NUM_TRIANGLES"] == 4
    z_at = {(f.geometry().constGet().x(), f.geometry().constGet().y()): f["z"]
            for f in r["OUTPUT_VERTICES"].getFeatures()}
    assert z_at[(5.0, 5.0)] == centre_z and z_at[(0.0, 0.0)] == corner_z


def test_no_z_and_no_z_field_says_which_to_provide():
    xy, z = random_xyz(10, seed=6)
    expect_error({"INPUT": memory_points(xy, field_values=z.tolist())},
                 "no elevation", "Z_FIELD", "numeric fields: h", "PointZ")


def test_non_point_layer():
    layer = memory_polygons([[(0, 0, 0), (1, 0, 0), (0, 1, 0)]])
    expect_error({"INPUT": layer}, "must be a point layer", "Polygon", "tinstatistics")


def test_z_field_missing():
    xy, z = random_xyz(10, seed=7)
    expect_error({"INPUT": memory_points(xy, field_values=z.tolist()), "Z_FIELD": "height"},
                 "'height' is not a field", "numeric fields are: h")


def test_z_field_not_numeric():
    xy, z = random_xyz(10, seed=8)
    expect_error({"INPUT": memory_points(xy, field_values=z.tolist()), "Z_FIELD": "name"},
                 "'name'", "not numeric", "choose one of: h")


def test_geographic_crs_warns_and_continues():
    xy, z = random_xyz(20, seed=9, scale=0.01)
    feedback = RecordingFeedback()
    r = run("delaunaytin", {"INPUT": memory_points(xy + [4.3, 52.0], z, crs="EPSG:4326"),
                            "OUTPUT": "TEMPORARY_OUTPUT"}, feedback)
    assert r["NUM_POINTS"] == 20
    assert any("geographic" in w and "Reproject" in w for w in feedback.warnings), feedback.warnings
    assert r["OUTPUT"].crs().authid() == "EPSG:4326"


def test_bad_mesh_extension_fails_before_any_work(tmp_path):
    xy, z = random_xyz(10)
    expect_error({"INPUT": memory_points(xy, z), "OUTPUT_MESH": str(tmp_path / "m.obj")},
                 ".2dm or .nc")


# ---------------------------------------------------------------------------------------------
# Exactness at projected magnitudes


def test_utm_coordinates_give_the_same_triangles_as_shifted_to_the_origin():
    # A grid (cocircular everywhere) plus points on a 1/1024 lattice: the shift is exact.
    rng = np.random.default_rng(10)
    g = np.arange(0.0, 30.0, 3.0)
    grid = np.array([(x, y) for x in g for y in g])
    extra = np.round(rng.random((150, 2)) * 30 * 1024) / 1024
    xy = np.unique(np.vstack([grid, extra]), axis=0)
    rng.shuffle(xy)
    z = rng.random(len(xy))
    shift = np.array([612_345.0, 5_734_567.0])
    assert ((xy + shift) - shift == xy).all()
    near = run("delaunaytin", {"INPUT": memory_points(xy, z, crs="EPSG:32631"), **all_outputs()})
    far = run("delaunaytin", {"INPUT": memory_points(xy + shift, z, crs="EPSG:32631"),
                              **all_outputs()})
    assert triangle_set(near["OUTPUT"]) == triangle_set(far["OUTPUT"])
    for key in ("NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL", "MAX_ORDER"):
        assert near[key] == far[key]
    assert far["MAX_ORDER"] == 0
    assert far["OUTPUT"].crs().authid() == "EPSG:32631"


# ---------------------------------------------------------------------------------------------
# GeoPackage outputs (the fast path) and sinks


def test_plain_gpkg_path_output(tmp_path):
    xy, z = random_xyz(80, seed=11)
    out = tmp_path / "tin.gpkg"
    r = run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": str(out)})
    assert r["OUTPUT"] == f"{out}|layername=tin"
    info = ogr_layer(out, "tin")
    assert info["geometry"] == "3D Polygon" and info["count"] == r["NUM_TRIANGLES"]
    assert [(f, "Integer" if t.startswith("Integer") else t) for f, t in info["fields"]] == [
        ("v0", "Integer"), ("v1", "Integer"), ("v2", "Integer"), ("order", "Integer"),
        ("area", "Real"), ("slope_deg", "Real"), ("aspect_deg", "Real"), ("min_angle_deg", "Real")]
    assert info["fields"][0] == ("v0", "Integer64")
    assert info["epsg"] == "28992"
    layer = QgsVectorLayer(r["OUTPUT"], "t", "ogr")
    assert layer.isValid() and layer.wkbType() == QgsWkbTypes.PolygonZ
    assert layer.crs().authid() == "EPSG:28992" and layer.hasSpatialIndex() == 2  # present
    # the rtree index exists and is complete
    ds = ogr.Open(str(out))
    rows = ds.ExecuteSQL('SELECT COUNT(*) FROM "rtree_tin_geom"')
    assert rows.GetNextFeature().GetField(0) == r["NUM_TRIANGLES"]
    ds.ReleaseResultSet(rows)


def test_ogr_table_form_and_three_outputs_in_one_gpkg(tmp_path):
    xy, z = random_xyz(80, seed=12)
    out = tmp_path / "three.gpkg"
    uri = "ogr:dbname='{}' table=\"{}\" (geom)"
    r = run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": uri.format(out, "tin"),
                            "OUTPUT_EDGES": uri.format(out, "tin_edges"),
                            "OUTPUT_VERTICES": uri.format(out, "tin_vertices")})
    assert r["OUTPUT"] == f"{out}|layername=tin"
    tri, edges, verts = (ogr_layer(out, n) for n in ("tin", "tin_edges", "tin_vertices"))
    assert sorted(tri["layers"]) == ["tin", "tin_edges", "tin_vertices"]
    assert (tri["geometry"], edges["geometry"], verts["geometry"]) == (
        "3D Polygon", "3D Line String", "3D Point")
    assert [f for f, _ in edges["fields"]] == EDGE_FIELDS
    assert [(f, "Integer" if t.startswith("Integer") else t) for f, t in verts["fields"]] == [
        ("fid_in", "Integer"), ("z", "Real"), ("degree", "Integer"), ("on_hull", "Integer"),
        ("local_min", "Integer")]
    assert tri["count"] == r["NUM_TRIANGLES"] and verts["count"] == 80
    assert sum(row[2][4] for row in verts["rows"]) == r["LOCAL_MINIMA"]
    assert {tri["epsg"], edges["epsg"], verts["epsg"]} == {"28992"}
    # a second run into the same file replaces its tables and keeps the others
    run("delaunaytin", {"INPUT": memory_points(xy[:40], z[:40]), "OUTPUT": uri.format(out, "tin")})
    assert ogr_layer(out, "tin")["count"] < tri["count"]
    assert ogr_layer(out, "tin_edges")["count"] == edges["count"]


def test_two_plain_path_outputs_to_one_file_do_not_delete_each_other(tmp_path):
    xy, z = random_xyz(40, seed=13)
    out = str(tmp_path / "both.gpkg")
    r = run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": out, "OUTPUT_EDGES": out,
                            "OUTPUT_VERTICES": out})
    info = ogr_layer(out, "triangles")
    assert sorted(info["layers"]) == ["edges", "triangles", "vertices"]
    assert r["OUTPUT_EDGES"] == f"{out}|layername=edges"
    assert ogr_layer(out, "vertices")["count"] == 40


def test_two_outputs_into_one_table_are_refused(tmp_path):
    xy, z = random_xyz(10)
    uri = f"ogr:dbname='{tmp_path / 'x.gpkg'}' table=\"t\" (geom)"
    expect_error({"INPUT": memory_points(xy, z), "OUTPUT": uri, "OUTPUT_EDGES": uri},
                 "two outputs write the layer 't'")
    assert not (tmp_path / "x.gpkg").exists()
    shp = str(tmp_path / "x.shp")
    expect_error({"INPUT": memory_points(xy, z), "OUTPUT": shp, "OUTPUT_VERTICES": shp},
                 "two outputs write the same file")
    assert os.listdir(tmp_path) == []


def test_memory_shapefile_and_geojson_outputs_through_sinks(tmp_path):
    xy, z = random_xyz(60, seed=14)
    shp, geojson = str(tmp_path / "edges.shp"), str(tmp_path / "vertices.geojson")
    r = run("delaunaytin", {"INPUT": memory_points(xy, z, crs="EPSG:32631"),
                            "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_EDGES": shp,
                            "OUTPUT_VERTICES": geojson})
    assert r["OUTPUT"].providerType() == "memory" and r["OUTPUT"].crs().authid() == "EPSG:32631"
    edges = ogr_layer(shp, "edges")
    assert edges["geometry"] == "3D Line String" and edges["epsg"] == "32631"
    assert edges["count"] == len(layer_arrays(QgsVectorLayer(shp), ["v0"])["v0"])
    assert [f for f, _ in edges["fields"]] == EDGE_FIELDS
    verts = QgsVectorLayer(geojson)
    assert verts.isValid() and verts.featureCount() == 60
    assert QgsWkbTypes.hasZ(verts.wkbType())
    assert sum(f["local_min"] for f in verts.getFeatures()) == r["LOCAL_MINIMA"]


def test_gpkg_input_file_is_read_directly(tmp_path):
    xy, z = random_xyz(500, seed=15)
    path = gpkg_points(tmp_path / "pts.gpkg", np.column_stack([xy, z]))
    r = run("delaunaytin", {"INPUT": path, "OUTPUT": str(tmp_path / "o.gpkg"),
                            "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    ids = layer_arrays(r["OUTPUT_VERTICES"], ["fid_in"])["fid_in"]
    assert sorted(ids.tolist()) == list(range(1, 501))  # GeoPackage fids start at 1


def test_shapefile_input_and_selected_features_only(tmp_path):
    xy, z = random_xyz(300, seed=21)
    ds = ogr.GetDriverByName("ESRI Shapefile").CreateDataSource(str(tmp_path / "pts.shp"))
    shp_layer = ds.CreateLayer("pts", None, ogr.wkbPoint25D)
    shp_layer.CreateField(ogr.FieldDefn("h", ogr.OFTReal))
    for (x, y), h in zip(xy.tolist(), z.tolist()):
        f = ogr.Feature(shp_layer.GetLayerDefn())
        g = ogr.Geometry(ogr.wkbPoint25D)
        g.AddPoint(x, y, h)
        f.SetGeometry(g)
        f.SetField("h", h)
        shp_layer.CreateFeature(f)
    ds = None
    path = str(tmp_path / "pts.shp")
    r = run("delaunaytin", {"INPUT": path, "OUTPUT": "TEMPORARY_OUTPUT",
                            "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    assert r["NUM_POINTS"] == 300
    layer = QgsVectorLayer(path, "pts", "ogr")
    assert sorted(layer_arrays(r["OUTPUT_VERTICES"], ["fid_in"])["fid_in"].tolist()) == fids(layer)
    # only the selection is triangulated (read through QGIS, not from the file)
    from qgis.core import QgsProcessingFeatureSourceDefinition
    QgsProject.instance().addMapLayer(layer)
    try:
        layer.selectByIds(fids(layer)[:100])
        selected = run("delaunaytin", {
            "INPUT": QgsProcessingFeatureSourceDefinition(layer.id(), True),
            "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
        assert selected["NUM_POINTS"] == 100
        got = sorted(layer_arrays(selected["OUTPUT_VERTICES"], ["fid_in"])["fid_in"].tolist())
        assert got == fids(layer)[:100]
    finally:
        QgsProject.instance().removeMapLayer(layer.id())


# ---------------------------------------------------------------------------------------------
# Mesh


@pytest.mark.parametrize("extension", [".2dm", ".nc"])
def test_mesh_output_loads_as_a_mesh_layer(tmp_path, extension):
    xy, z = random_xyz(70, seed=16)
    xy += [85_000.0, 447_000.0]
    path = str(tmp_path / f"tin{extension}")
    context = QgsProcessingContext()
    context.setProject(QgsProject.instance())
    r = run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": "TEMPORARY_OUTPUT",
                            "OUTPUT_MESH": path}, context=context)
    assert r["OUTPUT_MESH"] == path and os.path.exists(path)
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".optimaltin")]
    mesh = QgsMeshLayer(path, "mesh", "mdal")
    assert mesh.isValid()
    assert mesh.dataProvider().vertexCount() == 70
    assert mesh.dataProvider().faceCount() == r["NUM_TRIANGLES"]
    from qgis.core import QgsMesh
    native = QgsMesh()
    mesh.dataProvider().populateMesh(native)
    got = sorted((native.vertex(i).x(), native.vertex(i).y(), native.vertex(i).z())
                 for i in range(native.vertexCount()))
    assert got == sorted(zip(xy[:, 0].tolist(), xy[:, 1].tolist(), z.tolist()))  # exact
    loads = context.layersToLoadOnCompletion()
    assert path in loads
    assert loads[path].layerTypeHint == QgsProcessingUtils.LayerHint.Mesh
    if extension == ".nc":
        assert mesh.crs().authid() == "EPSG:28992"
    # Loaded the way Processing loads it on completion (with the CRS for the CRS-less 2DM).
    layer = QgsProcessingUtils.mapLayerFromString(path, context, True,
                                                  QgsProcessingUtils.LayerHint.Mesh)
    assert isinstance(layer, QgsMeshLayer) and layer.isValid()
    if loads[path].postProcessor() is not None:
        loads[path].postProcessor().postProcessLayer(layer, context, QgsProcessingFeedback())
    assert layer.crs().authid() == "EPSG:28992"


# ---------------------------------------------------------------------------------------------
# Cancel


class CancelAfter(QgsProcessingFeedback):
    """Cancels at the first progress report at or above ``threshold`` percent."""

    def __init__(self, threshold=0.0):
        super().__init__()
        self.threshold, self.canceled_at = threshold, None
        self.progressChanged.connect(self._on_progress)

    def _on_progress(self, value):
        if self.canceled_at is None and value >= self.threshold and value > 0:
            self.canceled_at = time.monotonic()
            self.cancel()


@pytest.fixture(scope="module")
def big_input(tmp_path_factory):
    rng = np.random.default_rng(17)
    xyz = np.column_stack([rng.random((300_000, 2)) * 1000 + [85_000, 447_000],
                           rng.random(300_000)])
    return gpkg_points(tmp_path_factory.mktemp("big") / "big.gpkg", xyz)


@pytest.mark.parametrize("threshold", [0.0, 26.0, 76.0, 92.0])
def test_cancel_raises_and_leaves_no_output(big_input, tmp_path, threshold):
    # Progress: reading 0-25, triangulating 25-50 (native), measuring 50-75, writing 75-100:
    # the Shapefile sink 75-83, the mesh 83-92, the GeoPackage 92-100. So 0 cancels at the
    # first progress callback, 26 inside the native triangulation, 76 while the Shapefile is
    # half written, 92 inside the GeoPackage writer after the Shapefile and mesh are complete.
    out = tmp_path / "canceled.gpkg"
    shp = tmp_path / "edges.shp"
    feedback = CancelAfter(threshold)
    with pytest.raises(QgsProcessingException, match="[Cc]anceled"):
        run("delaunaytin", {"INPUT": big_input, "OUTPUT": str(out), "OUTPUT_EDGES": str(shp),
                            "OUTPUT_MESH": str(tmp_path / "m.2dm")}, feedback)
    stopped = time.monotonic()
    assert feedback.canceled_at is not None
    assert stopped - feedback.canceled_at < 1.0
    assert os.listdir(tmp_path) == []


def test_cancel_while_writing_removes_what_was_written(tmp_path):
    xy, z = random_xyz(20_000, seed=18)
    feedback = CancelAfter(80.0)  # the writing step (the last quarter)
    with pytest.raises(QgsProcessingException, match="[Cc]anceled"):
        run("delaunaytin", {"INPUT": memory_points(xy, z), "OUTPUT": str(tmp_path / "a.shp"),
                            "OUTPUT_EDGES": str(tmp_path / "b.gpkg")}, feedback)
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------------------------
# tinstatistics


def test_tinstatistics_on_our_output_reproduces_the_figures(tmp_path):
    # z on a coarse lattice: many ties, so the (z, input order) rule matters
    rng = np.random.default_rng(19)
    xy = rng.random((400, 2)) * 100
    z = np.round(rng.random(400) * 4)
    path = gpkg_points(tmp_path / "pts.gpkg", np.column_stack([xy, z]))
    out = str(tmp_path / "tin.gpkg")
    made = run("delaunaytin", {"INPUT": path, "OUTPUT": out})
    measured = run("tinstatistics", {"INPUT": made["OUTPUT"],
                                     "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    for key in ("NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL",
                "TOTAL_LENGTH", "MAX_ORDER", "MIN_ANGLE", "STABBING_NUMBER"):
        assert measured[key] == made[key], key
    assert "OPTIMAL" not in measured
    v = layer_arrays(measured["OUTPUT_VERTICES"], ["fid_in", "local_min"])
    assert sorted(v["fid_in"].tolist()) == list(range(1, 401))
    assert v["local_min"].sum() == made["LOCAL_MINIMA"]


def test_tinstatistics_on_qgis_delaunay_output():
    import processing
    xy, z = random_xyz(60, seed=20)
    points = memory_points(xy, z)
    qgis_tin = processing.run("qgis:delaunaytriangulation",
                              {"INPUT": points, "OUTPUT": "TEMPORARY_OUTPUT"})["OUTPUT"]
    assert not QgsWkbTypes.hasZ(qgis_tin.wkbType())
    n, h = 60, len(ConvexHull(xy).vertices)
    feedback = RecordingFeedback()
    r = run("tinstatistics", {"INPUT": qgis_tin}, feedback)
    assert r["NUM_TRIANGLES"] == qgis_tin.featureCount() == euler_triangles(n, h)
    assert r["NUM_POINTS"] == n and r["MAX_ORDER"] == 0
    assert "LOCAL_MINIMA" not in r and any("VERTICES" in w for w in feedback.warnings)
    ours = run("delaunaytin", {"INPUT": points, "OUTPUT": "TEMPORARY_OUTPUT"})
    with_z = run("tinstatistics", {"INPUT": qgis_tin, "VERTICES": points})
    for key in ("NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL",
                "MAX_ORDER"):
        assert with_z[key] == ours[key], key
    assert np.isclose(with_z["TOTAL_LENGTH"], ours["TOTAL_LENGTH"])
    expect_error({"INPUT": qgis_tin, "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"}, "has no Z",
                 "VERTICES", algorithm="tinstatistics")


def test_tinstatistics_rejects_what_is_not_triangles(tmp_path):
    squares = memory_polygons([[(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)],
                               [(2, 0, 0), (3, 0, 0), (2, 1, 0)]])
    expect_error({"INPUT": squares}, "1 feature(s) of INPUT are not triangles",
                 "feature id 1", algorithm="tinstatistics")
    # the same from a GeoPackage (read with OGR's Arrow stream, not through QGIS)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(tmp_path / "polys.gpkg"))
    layer = ds.CreateLayer("polys", None, ogr.wkbPolygon25D)
    for wkt in ("POLYGON Z ((2 0 0, 3 0 0, 2 1 0, 2 0 0))",
                "POLYGON Z ((0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 0))"):
        f = ogr.Feature(layer.GetLayerDefn())
        f.SetGeometry(ogr.CreateGeometryFromWkt(wkt))
        layer.CreateFeature(f)
    ds = None
    expect_error({"INPUT": str(tmp_path / "polys.gpkg")}, "1 feature(s) of INPUT are not triangles",
                 "feature id 2", algorithm="tinstatistics")
    xy, z = random_xyz(10)
    expect_error({"INPUT": memory_points(xy, z)}, "layer of triangles", algorithm="tinstatistics")


def test_tinstatistics_rejects_inconsistent_z_and_unmatched_vertices():
    a, b, c, d = (0, 0), (1, 0), (0, 1), (1, 1)
    tin = memory_polygons([[(*a, 0), (*b, 0), (*c, 0)], [(*b, 1), (*d, 0), (*c, 0)]])
    expect_error({"INPUT": tin}, "has z 0.0 in one triangle and 1.0", algorithm="tinstatistics")
    # with VERTICES the z comes from the points and the layer's own z does not matter
    fixed = run("tinstatistics", {"INPUT": tin, "VERTICES": memory_points([a, b, c, d],
                                                                          [3, 1, 2, 0])})
    assert fixed["NUM_POINTS"] == 4
    flat = memory_polygons([[a, b, c], [b, d, c]], z=False)
    r = run("tinstatistics", {"INPUT": flat, "VERTICES": memory_points([a, b, c, d],
                                                                        [3, 1, 2, 0])})
    assert (r["NUM_TRIANGLES"], r["LOCAL_MINIMA_WITH_HULL"]) == (2, 1)
    expect_error({"INPUT": flat, "VERTICES": memory_points([a, b, c], [3, 1, 2])},
                 "1 TIN vertex(es) have no point in VERTICES", algorithm="tinstatistics")


# ---------------------------------------------------------------------------------------------
# The bundled sample (make demo), with LOCAL_MINIMA recomputed independently


def test_sample_layer_through_delaunaytin(tmp_path):
    assert os.path.exists(SAMPLE)
    out = str(tmp_path / "demo.gpkg")
    uri = "ogr:dbname='{}' table=\"{}\" (geom)"
    r = run("delaunaytin", {"INPUT": SAMPLE, "OUTPUT": uri.format(out, "triangles"),
                            "OUTPUT_EDGES": uri.format(out, "edges"),
                            "OUTPUT_VERTICES": uri.format(out, "vertices")})
    assert r["NUM_POINTS"] == 18_392 and r["MAX_ORDER"] == 0
    tri = ogr_layer(out, "triangles")
    verts = ogr_layer(out, "vertices")
    tri_ids = np.array([row[2][:3] for row in tri["rows"]])
    vertex_ids = np.array([row[2][0] for row in verts["rows"]])
    z = np.array([row[2][1] for row in verts["rows"]])
    without, with_hull, h = independent_minima(tri_ids, vertex_ids, z)
    assert (r["LOCAL_MINIMA"], r["LOCAL_MINIMA_WITH_HULL"]) == (without, with_hull)
    assert r["NUM_TRIANGLES"] == euler_triangles(18_392, h)
    assert verts["epsg"] == "28992"
