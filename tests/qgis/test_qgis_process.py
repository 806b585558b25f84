"""End to end through ``qgis_process.bin``: the staged plugin in an isolated QGIS profile.

QGIS_PLUGINPATH points at ``<repo>/build/plugins`` (what ``make build`` stages) and
QGIS_CUSTOM_CONFIG_PATH at a temporary profile in which the plugin is enabled first, exactly as
a pipeline on a fresh machine would do it. Outputs are read back with OGR.
"""
import json
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
from osgeo import ogr

from qgis_helpers import euler_triangles, gpkg_points, ogr_layer

QGIS_PROCESS = "/usr/bin/qgis_process.bin"
QGIS_DIR = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(QGIS_DIR))
BUILD_PLUGINS = os.environ.get("OPTIMAL_TIN_PLUGINS", os.path.join(REPO, "build", "plugins"))


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    profile = tmp_path_factory.mktemp("profile")
    environment = dict(os.environ, QGIS_PLUGINPATH=BUILD_PLUGINS,
                       QGIS_CUSTOM_CONFIG_PATH=str(profile), QT_QPA_PLATFORM="offscreen")
    done = subprocess.run([QGIS_PROCESS, "plugins", "enable", "optimal_tin"], env=environment,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    listed = subprocess.run([QGIS_PROCESS, "list"], env=environment, capture_output=True,
                            text=True, timeout=120)
    assert "optimaltin:delaunaytin" in listed.stdout and "optimaltin:tinstatistics" in listed.stdout
    return environment


def qgis_process(env, algorithm, *arguments, timeout=300):
    return subprocess.run([QGIS_PROCESS, "run", f"optimaltin:{algorithm}", "--json", *arguments],
                          env=env, capture_output=True, text=True, timeout=timeout)


def results(done):
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return json.loads(done.stdout)["results"]


def test_delaunaytin_writes_a_geopackage(env, tmp_path):
    rng = np.random.default_rng(30)
    n = 2000
    xyz = np.column_stack([rng.random((n, 2)) * 500 + [612_000, 5_734_000], rng.random(n) * 20])
    source = gpkg_points(tmp_path / "points.gpkg", xyz, epsg=32631)
    out = tmp_path / "tin.gpkg"
    r = results(qgis_process(env, "delaunaytin", f"--INPUT={source}", f"--OUTPUT={out}",
                             f"--OUTPUT_VERTICES=ogr:dbname='{out}' table=\"nodes\" (geom)"))
    assert r["NUM_POINTS"] == n and r["OPTIMAL"] is True and r["MAX_ORDER"] == 0
    assert r["OUTPUT"] == f"{out}|layername=triangles"
    tri = ogr_layer(out, "triangles")
    assert sorted(tri["layers"]) == ["nodes", "triangles"]
    assert tri["geometry"] == "3D Polygon"
    assert [f for f, _ in tri["fields"]] == ["v0", "v1", "v2", "order", "area", "slope_deg",
                                             "aspect_deg", "min_angle_deg"]
    assert tri["epsg"] == "32631"
    nodes = ogr_layer(out, "nodes")
    assert nodes["geometry"] == "3D Point" and nodes["count"] == n and nodes["epsg"] == "32631"
    hull = sum(row[2][3] for row in nodes["rows"])
    assert tri["count"] == r["NUM_TRIANGLES"] == euler_triangles(n, hull)
    assert sum(row[2][4] for row in nodes["rows"]) == r["LOCAL_MINIMA"]
    # corners are the input points, exactly
    by_fid = {i + 1: tuple(p) for i, p in enumerate(xyz.tolist())}
    for _, ring, values in tri["rows"][:50]:
        assert [tuple(p) for p in ring[:3]] == [by_fid[v] for v in values[:3]]
    # the spatial index is there (GDAL sees it)
    ds = ogr.Open(str(out))
    assert ds.GetLayerByName("triangles").TestCapability(ogr.OLCFastSpatialFilter)
    # and tinstatistics reads the result back to the same figures
    again = results(qgis_process(env, "tinstatistics", f"--INPUT={out}|layername=triangles"))
    for key in ("NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL",
                "TOTAL_LENGTH", "MAX_ORDER", "MIN_ANGLE"):
        assert again[key] == r[key], key


def test_bad_input_exits_1_with_the_message(env, tmp_path):
    xyz = np.column_stack([np.arange(20.0), np.arange(20.0), np.zeros(20)])
    source = gpkg_points(tmp_path / "line.gpkg", xyz)
    out = tmp_path / "never.gpkg"
    done = qgis_process(env, "delaunaytin", f"--INPUT={source}", f"--OUTPUT={out}")
    assert done.returncode == 1
    assert "collinear" in done.stdout + done.stderr
    assert not out.exists()
    done = qgis_process(env, "delaunaytin", f"--INPUT={source}", "--Z_FIELD=elevation",
                        f"--OUTPUT={out}")
    assert done.returncode == 1 and "'elevation' is not a field" in done.stdout + done.stderr


def test_sigint_cancels_and_leaves_nothing(env, tmp_path):
    rng = np.random.default_rng(31)
    n = 1_000_000
    source = gpkg_points(tmp_path / "big.gpkg",
                         np.column_stack([rng.random((n, 2)) * 1e4, rng.random(n)]))
    out = tmp_path / "out" / "big_tin.gpkg"
    out.parent.mkdir()
    process = subprocess.Popen(
        [QGIS_PROCESS, "run", "optimaltin:delaunaytin", f"--INPUT={source}", f"--OUTPUT={out}",
         f"--OUTPUT_EDGES={out}", f"--OUTPUT_VERTICES={out}"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=0)
    # Signal once the algorithm runs: qgis_process ignores SIGINT while it starts up (~1.5 s,
    # longer on a busy machine), and the triangulation then has ~30 s of work left.
    printed = []
    reader = threading.Thread(target=lambda: printed.extend(iter(lambda: process.stdout.read(1),
                                                                 "")))
    reader.start()
    deadline = time.monotonic() + 120
    while "Triangulating" not in "".join(printed) and time.monotonic() < deadline:
        assert process.poll() is None, "finished before the signal: make the input larger"
        time.sleep(0.05)
    assert process.poll() is None, "finished before the signal: make the input larger"
    sent = time.monotonic()
    process.send_signal(signal.SIGINT)
    process.wait(timeout=60)
    elapsed = time.monotonic() - sent
    reader.join(timeout=10)
    stdout, stderr = "".join(printed), process.stderr.read()
    assert process.returncode == 1, stdout[-2000:] + stderr[-2000:]
    assert "Canceled" in stdout + stderr
    assert elapsed < 2.5  # the algorithm stops within ~1 s; QGIS's exit takes the rest
    assert os.listdir(out.parent) == []
