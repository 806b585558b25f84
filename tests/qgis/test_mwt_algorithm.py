"""optimaltin:mwt through ``processing.run`` and ``qgis_process.bin``.

The written TIN is read back: its edge lengths sum to TOTAL_LENGTH, it matches the reference
weight of an outside instance, z is carried (or 0 without it), and tinstatistics agrees.
"""
import math
import os
import subprocess

import numpy as np
import pytest
from qgis.core import QgsProcessingException

from qgis_helpers import (RecordingFeedback, euler_triangles, gpkg_points, layer_arrays,
                          memory_points, ogr_layer, run)
from test_qgis_process import QGIS_PROCESS, env, results  # noqa: F401 (env is a fixture)

MWT_DATA = os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data", "mwt")


def reference(name):
    with open(os.path.join(MWT_DATA, "reference.csv")) as f:
        for line in f:
            if line.startswith(name + ".txt,"):
                return float(line.split(",")[2])
    raise KeyError(name)


@pytest.mark.parametrize("name", ["circle_center_24", "grid_exact_5x5", "uniform_1000_s106"])
def test_mwt_matches_the_reference_weight(name):
    xy = np.loadtxt(os.path.join(MWT_DATA, name + ".txt"), ndmin=2)
    feedback = RecordingFeedback()
    r = run("mwt", {"INPUT": memory_points(xy), "OUTPUT": "TEMPORARY_OUTPUT",
                    "OUTPUT_EDGES": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"},
            feedback)
    assert r["OPTIMAL"] is True
    assert math.isclose(r["TOTAL_LENGTH"], reference(name), rel_tol=1e-12)
    assert r["LOWER_BOUND"] == r["TOTAL_LENGTH"]
    lengths = layer_arrays(r["OUTPUT_EDGES"], ["length"])["length"]
    assert math.isclose(math.fsum(lengths), r["TOTAL_LENGTH"], rel_tol=1e-12)
    hull = int(layer_arrays(r["OUTPUT_VERTICES"], ["on_hull"])["on_hull"].sum())
    assert r["NUM_TRIANGLES"] == r["OUTPUT"].featureCount() == euler_triangles(len(xy), hull)
    assert r["LMT_CERTAIN"] <= r["DIAMOND_EDGES"] and r["FACES"] >= 1
    assert any("diamond edges" in line for line in feedback.infos)
    # The layer has no elevation: accepted with z = 0.
    assert set(layer_arrays(r["OUTPUT_VERTICES"], ["z"])["z"]) == {0.0}
    assert any("z = 0" in line for line in feedback.infos)


def test_z_is_carried_onto_the_tin():
    rng = np.random.default_rng(2)
    xy, z = rng.random((300, 2)) * 50, rng.random(300) * 10
    r = run("mwt", {"INPUT": memory_points(xy, z), "LMT_PLUS": False, "THREADS": 1,
                    "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_VERTICES": "TEMPORARY_OUTPUT"})
    assert r["OPTIMAL"] is True
    assert sorted(layer_arrays(r["OUTPUT_VERTICES"], ["z"])["z"]) == sorted(z)


def test_collinear_input_is_refused():
    xy = np.column_stack([np.arange(10.0), np.arange(10.0)])
    with pytest.raises(QgsProcessingException, match="collinear"):
        run("mwt", {"INPUT": memory_points(xy), "OUTPUT": "TEMPORARY_OUTPUT"})


def test_mwt_end_to_end_with_qgis_process(env, tmp_path):
    rng = np.random.default_rng(9)
    xy = rng.random((5000, 2)) * 1000 + [612_000, 5_734_000]
    source = gpkg_points(tmp_path / "points.gpkg", np.column_stack([xy, rng.random(5000)]),
                         epsg=32631)
    out = tmp_path / "tin.gpkg"
    done = subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:mwt", "--json", f"--INPUT={source}",
         f"--OUTPUT={out}"], env=env, capture_output=True, text=True, timeout=300)
    r = results(done)
    assert r["OPTIMAL"] is True and r["NONSIMPLE_FACES"] >= 0
    info = ogr_layer(out, "tin")
    assert info["count"] == r["NUM_TRIANGLES"] and info["epsg"] == "32631"
    again = results(subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:tinstatistics", "--json",
         f"--INPUT={out}|layername=tin"], env=env, capture_output=True, text=True,
        timeout=300))
    assert math.isclose(again["TOTAL_LENGTH"], r["TOTAL_LENGTH"], rel_tol=1e-12)
    delaunay = results(subprocess.run(
        [QGIS_PROCESS, "run", "optimaltin:delaunaytin", "--json", f"--INPUT={source}",
         f"--OUTPUT={tmp_path / 'dt.gpkg'}"], env=env, capture_output=True, text=True,
        timeout=300))
    assert r["TOTAL_LENGTH"] < delaunay["TOTAL_LENGTH"]
