"""optimaltin:minstabbing through ``processing.run`` and ``qgis_process.bin``.

Outputs are read back: the stabbing number is recounted from the edges layer, the stab lines
are checked against it, and tinstatistics reports the same number for the written TIN.
"""
import os
import subprocess

import numpy as np
import pytest
from qgis.core import QgsProcessingException

from qgis_helpers import RecordingFeedback, gpkg_points, layer_arrays, memory_points, ogr_layer, run
from test_qgis_process import QGIS_PROCESS, env, results  # noqa: F401 (env is a fixture)


def points(n, seed=0):
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2)) * 100
    return xy, rng.random(n)


def recount(edges_layer, vertices_xy):
    """Stabbing number from an edges layer: per axis, the lines midway between distinct
    coordinates, counting edges with ends on opposite sides."""
    ends = []
    for f in edges_layer.getFeatures():
        line = f.geometry().constGet()
        ends.append([(line.xAt(0), line.yAt(0)), (line.xAt(1), line.yAt(1))])
    ends = np.array(ends)
    best = 0
    for a in (0, 1):
        values = np.unique(vertices_xy[:, a])
        lines = 0.5 * (values[:-1] + values[1:])
        lo, hi = np.minimum(ends[:, 0, a], ends[:, 1, a]), np.maximum(ends[:, 0, a], ends[:, 1, a])
        best = max(best, max(int(np.count_nonzero((lo < s) & (hi > s))) for s in lines))
    return best


@pytest.mark.parametrize("method,n", [(0, 25), (1, 400), (2, 40)])
def test_minstabbing_outputs_agree(method, n):
    xy, z = points(n, seed=method)
    feedback = RecordingFeedback()
    r = run("minstabbing", {"INPUT": memory_points(xy, z), "METHOD": method,
                            "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_EDGES": "TEMPORARY_OUTPUT",
                            "OUTPUT_STAB": "TEMPORARY_OUTPUT"}, feedback)
    assert r["STABBING_NUMBER"] == recount(r["OUTPUT_EDGES"], xy)
    assert r["LOWER_BOUND"] <= r["STABBING_NUMBER"] <= r["DELAUNAY_STABBING_NUMBER"]
    assert r["OPTIMAL"] == (r["STABBING_NUMBER"] == r["LOWER_BOUND"])
    if method != 1:
        assert r["OPTIMAL"] is True
    stab = layer_arrays(r["OUTPUT_STAB"], ["axis", "position", "crossings", "lower_bound"])
    assert len(stab["axis"]) >= 1 and set(stab["axis"]) <= {"vertical", "horizontal"}
    assert np.all(stab["crossings"] == r["STABBING_NUMBER"])
    assert np.all(stab["lower_bound"] <= r["LOWER_BOUND"])
    assert any("Stabbing number" in line for line in feedback.infos)


def test_order_restriction_is_kept():
    xy, z = points(150, seed=5)
    r = run("minstabbing", {"INPUT": memory_points(xy, z), "METHOD": 1, "K": 1,
                            "OUTPUT": "TEMPORARY_OUTPUT"})
    assert r["MAX_ORDER"] <= 1


def test_bad_k_is_refused():
    xy, z = points(30)
    with pytest.raises(QgsProcessingException):
        run("minstabbing", {"INPUT": memory_points(xy, z), "K": -2, "OUTPUT": "TEMPORARY_OUTPUT"})


def test_minstabbing_end_to_end_with_qgis_process(env, tmp_path):
    xy, z = points(2000, seed=9)
    source = gpkg_points(tmp_path / "points.gpkg", np.column_stack([xy + [612_000, 5_734_000], z]),
                         epsg=32631)
    out = tmp_path / "tin.gpkg"
    done = subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:minstabbing", "--json", f"--INPUT={source}",
         "--METHOD=1", f"--OUTPUT={out}",
         f"--OUTPUT_STAB=ogr:dbname='{out}' table=\"stab_lines\" (geom)"],
        env=env, capture_output=True, text=True, timeout=300)
    r = results(done)
    assert r["LOWER_BOUND"] <= r["STABBING_NUMBER"] < r["DELAUNAY_STABBING_NUMBER"]
    info = ogr_layer(out, "stab_lines")
    assert info["count"] >= 1 and info["epsg"] == "32631"
    again = results(subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:tinstatistics", "--json",
         f"--INPUT={out}|layername=triangles"], env=env, capture_output=True, text=True,
        timeout=300))
    assert again["STABBING_NUMBER"] == r["STABBING_NUMBER"]
    assert os.path.exists(out)
