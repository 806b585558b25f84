"""optimaltin:orderktin through ``processing.run`` and ``qgis_process.bin``.

Outputs are read back and checked against independent counts (orders by brute force, local
minima from the triangles alone) and against the Python façade on the same points.
"""
import os
import subprocess

import numpy as np
import pytest
from qgis.core import QgsProcessingException

import oracle
from qgis_helpers import RecordingFeedback, gpkg_points, independent_minima, layer_arrays, memory_points, run
from test_qgis_process import QGIS_PROCESS, env, results  # noqa: F401 (env is a fixture)

VERTEX_FIELDS = ["fid_in", "z", "degree", "on_hull", "local_min"]


def terrain_points(n, seed=0):
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2)) * 100
    z = np.sin(xy[:, 0] / 9) + np.cos(xy[:, 1] / 7) + 0.3 * rng.random(n)
    return xy, z


def outputs():
    return {"OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"}


@pytest.mark.parametrize("k,objective", [(0, 0), (2, 0), (3, 1), (5, 0)])
def test_orderktin_outputs_agree_with_the_tin(k, objective):
    from optimal_tin import core
    xy, z = terrain_points(400, seed=k)
    layer = memory_points(xy, z)
    feedback = RecordingFeedback()
    r = run("orderktin", {"INPUT": layer, "K": k, "OBJECTIVE": objective, **outputs()}, feedback)
    assert r["OPTIMAL"] is True and r["MAX_ORDER"] <= k
    assert r["NUM_POLYGONS"] >= 1 and r["MAX_POLYGON_TRIANGLES"] >= 1
    assert r["EXACT_FALLBACK_FACES"] >= 0
    triangles, vertices = r["OUTPUT"], r["OUTPUT_VERTICES"]
    tri = layer_arrays(triangles, ["v0", "v1", "v2", "order"])
    v = layer_arrays(vertices, VERTEX_FIELDS)
    corners = np.stack([tri["v0"], tri["v1"], tri["v2"]], 1)
    assert v["local_min"].sum() == r["LOCAL_MINIMA"]
    expected = independent_minima(corners, v["fid_in"], v["z"])
    assert (r["LOCAL_MINIMA"], r["LOCAL_MINIMA_WITH_HULL"]) == expected[:2]
    # The order field is what a brute force count gives, and at most K.
    index = {int(fid): i for i, fid in enumerate(v["fid_in"])}
    local = np.vectorize(index.get)(corners)
    xy_by_vertex = np.column_stack([[f.geometry().constGet().x() for f in vertices.getFeatures()],
                                    [f.geometry().constGet().y() for f in vertices.getFeatures()]])
    assert np.array_equal(tri["order"], oracle.brute_force_orders(xy_by_vertex, local))
    assert tri["order"].max() <= k
    # Same result as the façade on the same points (the memory layer keeps input order).
    tin = core.orderk(xy, z, k=k, objective=objective)
    assert r["DELAUNAY_LOCAL_MINIMA"] == tin.report.delaunay_local_minima
    if objective == 0:
        assert r["LOCAL_MINIMA"] == tin.report.value <= r["DELAUNAY_LOCAL_MINIMA"]
    else:
        assert r["TOTAL_LENGTH"] == pytest.approx(tin.report.value, rel=1e-12)
    assert any("polygons" in line for line in feedback.infos)


def test_hull_minima_counts_the_hull_in_the_objective():
    xy, z = terrain_points(300, seed=4)
    layer = memory_points(xy, z)
    with_hull = run("orderktin", {"INPUT": layer, "K": 2, "HULL_MINIMA": True, **outputs()})
    without = run("orderktin", {"INPUT": layer, "K": 2, "HULL_MINIMA": False, **outputs()})
    assert with_hull["LOCAL_MINIMA_WITH_HULL"] <= without["LOCAL_MINIMA_WITH_HULL"]
    assert without["LOCAL_MINIMA"] <= with_hull["LOCAL_MINIMA"]


def test_negative_k_is_refused():
    xy, z = terrain_points(50)
    with pytest.raises(QgsProcessingException):
        run("orderktin", {"INPUT": memory_points(xy, z), "K": -1, **outputs()})


def test_orderktin_end_to_end_with_qgis_process(env, tmp_path):
    xy, z = terrain_points(3000, seed=9)
    xyz = np.column_stack([xy + [612_000, 5_734_000], z])
    source = gpkg_points(tmp_path / "points.gpkg", xyz, epsg=32631)
    out = tmp_path / "tin.gpkg"
    done = subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:orderktin", "--json", f"--INPUT={source}", "--K=3",
         f"--OUTPUT={out}", f"--OUTPUT_VERTICES=ogr:dbname='{out}' table=\"vertices\" (geom)"],
        env=env, capture_output=True, text=True, timeout=300)
    r = results(done)
    assert r["OPTIMAL"] is True and r["MAX_ORDER"] <= 3
    assert r["LOCAL_MINIMA"] <= r["DELAUNAY_LOCAL_MINIMA"]
    for key in ("NUM_POLYGONS", "MAX_POLYGON_TRIANGLES", "EXACT_FALLBACK_FACES"):
        assert isinstance(r[key], (int, float)), key
    assert os.path.exists(out)
    again = results(subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:tinstatistics", "--json",
         f"--INPUT={out}|layername=triangles"], env=env, capture_output=True, text=True,
        timeout=300))
    assert again["LOCAL_MINIMA"] == r["LOCAL_MINIMA"] and again["MAX_ORDER"] == r["MAX_ORDER"]


def test_cancel_inside_the_optimizer_leaves_no_output(tmp_path):
    from test_processing import CancelAfter
    rng = np.random.default_rng(3)
    xyz = np.column_stack([rng.random((200_000, 2)) * 1000, rng.random(200_000)])
    source = gpkg_points(tmp_path / "in.gpkg", xyz)
    out = tmp_path / "out"
    out.mkdir()
    feedback = CancelAfter(30.0)  # 25-50 % is the triangulation step: inside the native sweeps
    with pytest.raises(QgsProcessingException, match="[Cc]anceled"):
        run("orderktin", {"INPUT": source, "K": 3, "OUTPUT": str(out / "tin.gpkg")}, feedback)
    assert feedback.canceled_at is not None
    assert os.listdir(out) == []
