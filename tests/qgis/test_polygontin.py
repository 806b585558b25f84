"""optimaltin:polygontin through ``processing.run`` and ``qgis_process.bin``: one TIN per
polygon feature with its boundary, fields checked against independent recounts."""
import json
import subprocess

import numpy as np
import pytest
from qgis.core import QgsFeature, QgsGeometry, QgsProcessingException, QgsVectorLayer

import oracle
from qgis_helpers import RecordingFeedback, independent_minima, layer_arrays, memory_points, run
from test_qgis_process import QGIS_PROCESS, env  # noqa: F401 (env is a fixture)


def polygon_layer(wkts, z=False):
    layer = QgsVectorLayer(f"{'PolygonZ' if z else 'Polygon'}?crs=EPSG:28992", "polys", "memory")
    features = []
    for wkt in wkts:
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromWkt(wkt))
        features.append(f)
    assert layer.dataProvider().addFeatures(features)[0]
    return layer


def wkt(outer, holes=()):
    def ring(r):
        return "(" + ", ".join(f"{x!r} {y!r}" for x, y in list(r) + [r[0]]) + ")"
    return "Polygon (" + ", ".join(ring(r) for r in [outer, *holes]) + ")"


def points_in_box(rng, n, lo, hi):
    xy = lo + rng.random((n, 2)) * (hi - lo)
    return xy, np.sin(xy[:, 0] / 7) + np.cos(xy[:, 1] / 5) + 0.2 * rng.random(n)


def densify(ring, step):
    """Vertices every ``step`` along each side: long boundary edges with points close to them
    only have triangles with large circumcircles (so large orders)."""
    out = []
    for (x0, y0), (x1, y1) in zip(ring, ring[1:] + ring[:1]):
        parts = max(1, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / step)))
        out += [(x0 + (x1 - x0) * i / parts, y0 + (y1 - y0) * i / parts) for i in range(parts)]
    return out


L_SHAPE = densify([(0, 0), (60, 0), (60, 25), (25, 25), (25, 60), (0, 60)], 3)
SQUARE = densify([(100, 0), (150, 0), (150, 50), (100, 50)], 3)
HOLE = densify([(115, 15), (115, 35), (135, 35), (135, 15)], 3)


@pytest.mark.parametrize("k,objective", [(0, 1), (2, 0), (3, 1)])
def test_polygontin_one_tin_per_feature_with_its_boundary(k, objective):
    from optimal_tin import core
    rng = np.random.default_rng(k)
    xy, z = points_in_box(rng, 300, np.array([-5.0, -5.0]), np.array([155.0, 65.0]))
    polygons = polygon_layer([wkt(L_SHAPE), wkt(SQUARE, [HOLE])])
    feedback = RecordingFeedback()
    r = run("polygontin", {"POLYGON": polygons, "INPUT": memory_points(xy, z), "K": k,
                           "OBJECTIVE": objective, "OUTPUT": "TEMPORARY_OUTPUT",
                           "OUTPUT_VERTICES": "TEMPORARY_OUTPUT", "OUTPUT_EDGES": "TEMPORARY_OUTPUT"},
            feedback)
    assert r["POLYGONS_TRIANGULATED"] == 2 and r["POLYGONS_WITHOUT_TRIANGULATION"] == 0
    assert r["OPTIMAL"] is True and r["MAX_ORDER"] <= k
    tri = layer_arrays(r["OUTPUT"], ["v0", "v1", "v2", "order", "polygon_id"])
    v = layer_arrays(r["OUTPUT_VERTICES"], ["fid_in", "z", "on_hull", "local_min", "polygon_id"])
    assert sorted(set(tri["polygon_id"].tolist())) == [1, 2]
    # Every point strictly inside a polygon is a vertex; the others are dropped.
    inside = 0
    for outer, holes in ((L_SHAPE, []), (SQUARE, [HOLE])):
        polygon = core.prepare_polygon(outer, holes, xy, z)
        inside += len(polygon.z) - polygon.num_boundary
        # Same value as the façade on the same polygon.
        tin = core.polygon_tin(polygon, k=k, objective=objective)
        pid = 1 if outer is L_SHAPE else 2
        mine = tri["polygon_id"] == pid
        assert mine.sum() == len(tin.triangles)
        # Triangle count of a polygon with h holes and p points inside: b + 2p + 2h - 2.
        assert len(tin.triangles) == polygon.num_boundary + 2 * (len(polygon.z) - polygon.num_boundary) \
            + 2 * len(holes) - 2
        # Boundary edges are TIN edges.
        corners = np.stack([tri["v0"][mine], tri["v1"][mine], tri["v2"][mine]], 1)
        edges = {tuple(sorted(e)) for t in corners.tolist() for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
        ring_ids = -1 - np.arange(polygon.num_boundary)
        start = 0
        for ring in [outer, *holes]:
            ids = ring_ids[start:start + len(ring)]
            for a, b in zip(ids, np.roll(ids, -1)):
                assert tuple(sorted((int(a), int(b)))) in edges
            start += len(ring)
    assert r["DROPPED_POINTS"] == len(xy) - inside
    assert (v["on_hull"] == (v["fid_in"] < 0)).all()
    assert v["local_min"].sum() == r["LOCAL_MINIMA"]
    # Orders: recount by brute force per polygon (each counts its own points).
    for pid in (1, 2):
        mine_v = v["polygon_id"] == pid
        index = {int(f): i for i, f in enumerate(v["fid_in"][mine_v])}
        coords = np.array([[f.geometry().constGet().x(), f.geometry().constGet().y()]
                           for f in r["OUTPUT_VERTICES"].getFeatures() if f["polygon_id"] == pid])
        mine = tri["polygon_id"] == pid
        local = np.vectorize(index.get)(np.stack([tri["v0"][mine], tri["v1"][mine], tri["v2"][mine]], 1))
        assert np.array_equal(tri["order"][mine], oracle.brute_force_orders(coords, local))


def test_polygontin_skips_a_polygon_without_order_k_triangulation():
    # The oracle's bay: a vertex across the bay lies in the circle of every triangle that can
    # close the far edge of the lower arm, so K = 0 has no triangulation (smallest order 1).
    import polygon_oracle as po
    comb = [tuple(v) for v in po.bay_polygon().tolist()]
    from optimal_tin import core
    polygon = core.prepare_polygon(comb)
    least = core.smallest_order(polygon)
    assert least > 0
    feedback = RecordingFeedback()
    layer = polygon_layer([wkt(comb), wkt(SQUARE)])
    r = run("polygontin", {"POLYGON": layer, "K": least - 1, "OBJECTIVE": 1,
                           "OUTPUT": "TEMPORARY_OUTPUT"}, feedback)
    assert r["POLYGONS_TRIANGULATED"] == 1 and r["POLYGONS_WITHOUT_TRIANGULATION"] == 1
    assert r["SMALLEST_FEASIBLE_K"] == least
    r = run("polygontin", {"POLYGON": polygon_layer([wkt(comb)]), "K": least, "OBJECTIVE": 1,
                           "OUTPUT": "TEMPORARY_OUTPUT"})
    assert r["POLYGONS_TRIANGULATED"] == 1 and r["MAX_ORDER"] <= least


def test_polygontin_rejects_an_invalid_polygon_naming_the_feature():
    bow_tie = "Polygon ((0 0, 10 10, 10 0, 0 10, 0 0))"
    layer = polygon_layer([wkt(SQUARE), bow_tie])
    with pytest.raises(QgsProcessingException, match=r"POLYGON feature 2: .*not valid"):
        run("polygontin", {"POLYGON": layer, "K": 1, "OBJECTIVE": 1, "OUTPUT": "TEMPORARY_OUTPUT"})


def test_polygontin_minima_needs_elevations():
    with pytest.raises(QgsProcessingException, match="fewest local minima needs elevations"):
        run("polygontin", {"POLYGON": polygon_layer([wkt(SQUARE)]), "K": 1, "OBJECTIVE": 0,
                           "OUTPUT": "TEMPORARY_OUTPUT"})


def test_polygontin_qgis_process_polygon_z(tmp_path, env):  # noqa: F811
    from osgeo import ogr, osr
    path = tmp_path / "area.gpkg"
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(path))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(28992)
    layer = ds.CreateLayer("area", srs, ogr.wkbPolygon25D)
    ring = [(0, 0, 5.0), (40, 0, 4.0), (40, 30, 3.0), (20, 35, 6.0), (0, 30, 2.0)]
    geometry = ogr.CreateGeometryFromWkt(
        "POLYGON Z ((" + ", ".join(f"{x} {y} {z}" for x, y, z in ring + [ring[0]]) + "))")
    feature = ogr.Feature(layer.GetLayerDefn())
    feature.SetGeometry(geometry)
    layer.CreateFeature(feature)
    ds = None
    out = tmp_path / "tin.gpkg"
    proc = subprocess.run([QGIS_PROCESS, "--json", "run", "optimaltin:polygontin", "--",
                           f"POLYGON={path}", "K=2", "OBJECTIVE=0", "HULL_MINIMA=true",
                           f"OUTPUT={out}"], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = json.loads(proc.stdout)["results"]
    assert results["NUM_TRIANGLES"] == 3 and results["POLYGONS_TRIANGULATED"] == 1
    # The ring's z are kept. Corner (40, 30) (z = 3) has only higher ring neighbours, so it is a
    # minimum unless joined to (0, 30) (z = 2); that diagonal's triangle with (20, 35) has
    # order 2 ((0, 0) and (40, 0) are in its circle), the rectangle's triangles order 1: at
    # K = 2 the lowest corner is the only minimum.
    assert results["LOCAL_MINIMA_WITH_HULL"] == 1 and results["OPTIMAL"] is True


@pytest.mark.parametrize("algorithm", ["orderktin", "polygontin"])
def test_bottleneck_objective_runs_and_reports(algorithm):
    rng = np.random.default_rng(4)
    xy, z = points_in_box(rng, 200, np.array([101.0, 1.0]), np.array([149.0, 49.0]))
    parameters = {"INPUT": memory_points(xy, z), "K": 3, "OBJECTIVE": 3, "OUTPUT": "TEMPORARY_OUTPUT"}
    if algorithm == "polygontin":
        parameters["POLYGON"] = polygon_layer([wkt(SQUARE)])
    feedback = RecordingFeedback()
    r = run(algorithm, parameters, feedback)
    assert r["OPTIMAL"] is True and r["MAX_ORDER"] <= 3
    area = layer_arrays(r["OUTPUT"], ["area"])["area"]
    assert any("Largest triangle area" in m or "value" in m for m in feedback.infos)
    from optimal_tin import core
    if algorithm == "orderktin":
        expected = core.orderk(xy, z, k=3, objective=3).report.value
    else:
        expected = core.polygon_tin(core.prepare_polygon(SQUARE, [], xy, z), k=3, objective=3).report.value
    assert area.max() == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("algorithm", ["orderktin", "polygontin"])
def test_coupled_objectives_run_and_report(algorithm):
    # Objectives 5 and 7 with points inside: one integer program over all order-k triangles.
    from optimal_tin import core
    rng = np.random.default_rng(6)
    xy, z = points_in_box(rng, 60, np.array([101.0, 1.0]), np.array([149.0, 49.0]))
    for objective in (5, 7):
        parameters = {"INPUT": memory_points(xy, z), "K": 2, "OBJECTIVE": objective,
                      "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"}
        if algorithm == "polygontin":
            parameters["POLYGON"] = polygon_layer([wkt(SQUARE)])
            tin = core.polygon_tin(core.prepare_polygon(SQUARE, [], xy, z), k=2,
                                   objective=objective)
        else:
            tin = core.orderk(xy, z, k=2, objective=objective)
        feedback = RecordingFeedback()
        r = run(algorithm, parameters, feedback)
        assert r["OPTIMAL"] is True and r["MAX_ORDER"] <= 2 and r["EXACT_FALLBACK_FACES"] == 1
        assert tin.report.exact_fallback_faces == 1
        if objective == 7:
            degree = layer_arrays(r["OUTPUT_VERTICES"], ["degree"])["degree"]
            assert degree.max() == tin.report.value
        else:
            assert r["NUM_TRIANGLES"] == len(tin.triangles)


def test_polygontin_pair_objective_on_a_polygon_z():
    # A PolygonZ without points inside: most convex edges (objective 5), the area ratio (6) and
    # the largest vertex degree (7), by the dynamic programs.
    from optimal_tin import core
    rng = np.random.default_rng(8)
    angles = np.sort(rng.random(12)) * 2 * np.pi
    ring = [(float(50 + 30 * np.cos(a)), float(50 + 30 * np.sin(a)), float(rng.random() * 10))
            for a in angles]
    text = "Polygon Z ((" + ", ".join(f"{x!r} {y!r} {h!r}" for x, y, h in ring + ring[:1]) + "))"
    for objective in (5, 6, 7):
        r = run("polygontin", {"POLYGON": polygon_layer([text], z=True), "K": 3,
                               "OBJECTIVE": objective, "OUTPUT": "TEMPORARY_OUTPUT"})
        polygon = core.prepare_polygon([p[:2] for p in ring], vertex_z=[p[2] for p in ring])
        tin = core.polygon_tin(polygon, k=3, objective=objective)
        assert r["NUM_TRIANGLES"] == 10 and r["OPTIMAL"] is True
        assert r["TOTAL_LENGTH"] == pytest.approx(float(np.sum(tin.edge_lengths)), rel=1e-12)
