"""The order-k optimizer on every real terrain sample against the flip heuristic baseline.

The exact result can never have more local minima than the heuristic (both are order-k
triangulations of the same points); every triangle's order (recomputed independently) is at most
K, and the reported count is recounted from the output. The 402k-point Meuse grid runs at K = 1..3.

Exact grids are the known limit (docs/algorithms/orderktin.md): on the Maungawhau grid from K = 4
the fixed edges vanish, the whole grid is one face of ~61 000 order-k triangles that the integer
program does not solve in time, the flip heuristic's TIN is kept and OPTIMAL is false, which the
log states. The test asserts exactly that behaviour.
"""
import glob
import os

import numpy as np
import pytest

from optimal_tin import core
from optimal_tin.core import _native
from optimal_tin.core.order_k import vertex_rank

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TERRAIN = os.path.normpath(os.path.join(REPO, "..", "shared", "data", "terrain"))
FILES = {os.path.basename(os.path.dirname(p)): p for p in glob.glob(os.path.join(TERRAIN, "*", "*.xyz"))}
SMALL = ["autzen_urban_lidar", "delft_ahn_flat_urban", "kinzel_springs_vip_mountain",
         "maungawhau_volcano"]


def _points(name):
    assert name in FILES, f"terrain sample {name} missing under {TERRAIN}"
    data = np.loadtxt(FILES[name])
    return core.prepare_points(data[:, :2], data[:, 2], duplicates=core.DUPLICATES_LOWEST)


def _heuristic_minima(points, k):
    dt_tri, dt_he = _native.delaunay(points.xy)
    tri, _ = _native.flip_minima_heuristic(points.xy, vertex_rank(points.z), dt_tri, dt_he, k,
                                           False)
    return int(core.tin_from_triangles(points, tri).local_min.sum())


@pytest.mark.parametrize("name", SMALL + ["meuse_floodplain_ahn5m"])
def test_exact_never_worse_than_the_flip_heuristic(name):
    points = _points(name)
    for k in range(1, 6 if name in SMALL else 4):
        notes = []
        tin = core.orderk(points, k=k, time_limit=10, log=notes.append)
        heuristic = _heuristic_minima(points, k)
        assert tin.report.value == tin.local_min.sum()
        assert tin.report.value <= heuristic <= tin.report.delaunay_value, (name, k)
        if name == "maungawhau_volcano" and k >= 4:
            assert not tin.optimal and tin.report.max_polygon_triangles > 10_000
            assert any("kept the flip heuristic's triangles" in n for n in notes)
        else:
            assert tin.optimal, (name, k, [f["message"] for f in tin.report.faces
                                           if not f["optimal"]])
        orders = _native.triangle_orders(points.xy, tin.triangles)
        assert orders.max() <= k and orders.min() >= 0
