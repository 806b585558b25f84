"""Real terrain point sets (``<repo>/../shared/data/terrain/*/*.xyz``) through ``core.delaunay``.

Full exact validity (oracle) on the smaller sets and on windows of the large ones; on every set the
Euler count against the exact hull, an exact order-0 check of a random sample of triangles against
all points, and the local minima recomputed independently.
"""
import glob
import os
import re

import numpy as np
import pytest
import scipy.sparse

from optimal_tin import core
from optimal_tin.core import _native

import oracle

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TERRAIN = os.path.normpath(os.path.join(REPO, "..", "shared", "data", "terrain"))
FILES = sorted(glob.glob(os.path.join(TERRAIN, "*", "*.xyz")))
#: Data sets known to be there (SOURCE.md of each); a missing one is a failure, not a skip.
EXPECTED = {"autzen_urban_lidar", "delft_ahn_flat_urban", "kinzel_springs_vip_mountain",
            "maungawhau_volcano", "meuse_floodplain_ahn5m"}
FULL_CHECK_MAX = 30_000  # points; larger sets get windows
SAMPLE = 2000  # triangles per set for the exact order-0 spot check

MISSING = "<no terrain data>"
PARAMS = FILES or [MISSING]


def _name(path):
    return os.path.basename(os.path.dirname(path)) if path != MISSING else path


def test_terrain_data_present():
    assert os.path.isdir(TERRAIN), (
        f"terrain data directory {TERRAIN} not found: the tests expect the shared data checked "
        "out next to the repository (<repo>/../shared/data/terrain)")
    found = {_name(f) for f in FILES}
    assert EXPECTED <= found, f"missing terrain data sets: {sorted(EXPECTED - found)} in {TERRAIN}"


_cache = {}


def load(path):
    """(points, tin) for one file, computed once per test session."""
    if path == MISSING:
        pytest.fail(f"no *.xyz files under {TERRAIN}: the terrain data is missing")
    if path not in _cache:
        data = np.loadtxt(path, dtype=np.float64, ndmin=2)
        assert data.shape[1] == 3, f"{path}: expected 'x y z' per line, got {data.shape[1]} columns"
        expected_n = _documented_count(path)
        if expected_n is not None:
            assert len(data) == expected_n, f"{path}: {len(data)} points, SOURCE.md says {expected_n}"
        points = core.prepare_points(data[:, :2], data[:, 2])
        _cache[path] = (points, core.delaunay(points))
    return _cache[path]


def _documented_count(path):
    source = os.path.join(os.path.dirname(path), "SOURCE.md")
    if not os.path.exists(source):
        return None
    m = re.search(r"xyz stats:\*\*\s*n\s*=\s*([\d,]+)", open(source, encoding="utf-8").read())
    return int(m.group(1).replace(",", "")) if m else None


def neighbour_minimum_sparse(n, z, triangles, exclude=None):
    """Local minima via a sparse adjacency matrix: a vertex is a minimum when its rank in the
    (z, index) order is below the smallest rank among its neighbours."""
    order = np.lexsort((np.arange(n), z))  # by z, then index
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    t = np.asarray(triangles, dtype=np.int64)
    src = np.concatenate([t[:, 0], t[:, 1], t[:, 2], t[:, 1], t[:, 2], t[:, 0]])
    dst = np.concatenate([t[:, 1], t[:, 2], t[:, 0], t[:, 0], t[:, 1], t[:, 2]])
    pair = np.unique(src * n + dst)  # each directed adjacency once (csr would sum duplicates)
    src, dst = pair // n, pair % n
    # Store n - rank (>= 1) so that the row maximum is n - (lowest neighbour rank); rows without
    # entries give 0, i.e. "no neighbour".
    adj = scipy.sparse.csr_matrix(((n - rank[dst]).astype(np.float64), (src, dst)), shape=(n, n))
    best = np.asarray(adj.max(axis=1).todense()).ravel()
    has_neighbour = best > 0
    lowest_neighbour_rank = n - best
    result = has_neighbour & (rank < lowest_neighbour_rank)
    if exclude is not None:
        result &= ~exclude
    return result


def _windows(points, size):
    """Up to three square windows (side chosen to hold about ``size`` points) in the data."""
    xy = points.xy
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    area = float(np.prod(hi - lo))
    side = np.sqrt(area * size / len(xy))
    out = []
    for fx, fy in ((0.5, 0.5), (0.0, 0.0), (0.8, 0.3)):
        x0 = lo[0] + fx * max(0.0, (hi - lo)[0] - side)
        y0 = lo[1] + fy * max(0.0, (hi - lo)[1] - side)
        inside = ((xy[:, 0] >= x0) & (xy[:, 0] <= x0 + side)
                  & (xy[:, 1] >= y0) & (xy[:, 1] <= y0 + side))
        out.append(np.flatnonzero(inside))
    return out


@pytest.mark.parametrize("path", PARAMS, ids=_name)
def test_valid_delaunay(path):
    points, tin = load(path)
    if len(points) <= FULL_CHECK_MAX:
        info = oracle.check_triangulation(points.xy, tin.triangles)
        assert np.array_equal(np.asarray(tin.on_hull), np.isin(np.arange(len(points)), info["hull"]))
        oracle.check_perturbed_delaunay(points.xy, tin.triangles)
    # Windows: the window's own triangulation is valid, and every triangle of the whole TIN with
    # all three vertices in the window is one of the window's triangles (an empty circumcircle in
    # the whole set is empty in the subset; the perturbation only depends on the (x, y) order).
    full = tin.triangles
    for rows in _windows(points, 12_000):
        if len(rows) < 3:
            continue
        sub = core.prepare_points(points.xy[rows], points.z[rows])
        wtin = core.delaunay(sub)
        oracle.check_triangulation(sub.xy, wtin.triangles)
        oracle.check_perturbed_delaunay(sub.xy, wtin.triangles)
        local = np.full(len(points), -1, dtype=np.int64)
        local[rows] = np.arange(len(rows))
        mapped = local[full]
        inner = (mapped >= 0).all(axis=1)
        assert inner.sum() > len(rows)  # the window is not trivial
        missing = oracle.canonical_triangles(mapped[inner]) - oracle.canonical_triangles(wtin.triangles)
        assert not missing, (f"{len(missing)} triangle(s) of the whole TIN inside a window are not "
                             f"Delaunay triangles of the window, e.g. {sorted(missing)[:3]}")


@pytest.mark.parametrize("path", PARAMS, ids=_name)
def test_euler_count_and_hull(path):
    points, tin = load(path)
    n, m = len(points), len(tin.triangles)
    hull = oracle.hull_mask(points.xy)
    h = int(hull.sum())
    assert np.array_equal(np.asarray(tin.on_hull), hull), \
        f"on_hull differs at rows {np.flatnonzero(np.asarray(tin.on_hull) != hull)[:10]}"
    assert m == 2 * n - h - 2, f"m = {m}, 2n - h - 2 = {2 * n - h - 2}"
    used = np.zeros(n, dtype=bool)
    used[tin.triangles.reshape(-1)] = True
    assert used.all(), f"{int((~used).sum())} points are not vertices"
    assert len(tin.edges) == 3 * n - h - 3
    # Twins in halfedges match the triangles (the structure the measures rely on).
    he = tin.halfedges
    e = np.flatnonzero(he >= 0)
    start, end = tin.triangles.reshape(-1), tin.triangles[:, [1, 2, 0]].reshape(-1)
    assert (he[he[e]] == e).all() and (start[he[e]] == end[e]).all()
    assert int((he < 0).sum()) == h


@pytest.mark.parametrize("path", PARAMS, ids=_name)
def test_order_zero_sample(path):
    points, tin = load(path)
    rng = np.random.default_rng(len(points))
    m = len(tin.triangles)
    sample = rng.choice(m, size=min(SAMPLE, m), replace=False)
    # Include triangles at the hull too (long slivers along the boundary are the risky ones).
    hull_tris = np.flatnonzero((tin.halfedges.reshape(-1, 3) < 0).any(axis=1))
    sample = np.union1d(sample, rng.choice(hull_tris, size=min(200, len(hull_tris)), replace=False))
    orders = oracle.brute_force_orders(points.xy, tin.triangles[sample])
    bad = sample[orders > 0]
    assert not len(bad), (f"{len(bad)} sampled triangles have points strictly inside their "
                          f"circumcircle, e.g. {tin.triangles[bad[:3]].tolist()}")
    native = np.asarray(tin.order)
    assert native.shape == (m,) and (native == 0).all(), \
        f"tin.order > 0 for {int((native != 0).sum())} triangles"
    # tin.order of a Delaunay TIN is certified by the Delaunay lemma; run the circle searches.
    searched = _native.triangle_orders(points.xy, tin.triangles, None, None)
    assert (searched == 0).all(), f"triangle_orders > 0 for {int((searched != 0).sum())} triangles"


@pytest.mark.parametrize("path", PARAMS, ids=_name)
def test_local_minima(path):
    points, tin = load(path)
    n = len(points)
    hull = oracle.hull_mask(points.xy)
    sparse_min = neighbour_minimum_sparse(n, points.z, tin.triangles, exclude=hull)
    sparse_min_all = neighbour_minimum_sparse(n, points.z, tin.triangles)
    summary = tin.summary()
    assert summary["LOCAL_MINIMA"] == int(sparse_min.sum())
    assert summary["LOCAL_MINIMA_WITH_HULL"] == int(sparse_min_all.sum())
    assert np.array_equal(tin.local_min, sparse_min)
    if n <= FULL_CHECK_MAX:  # the definition, literally (slow in pure Python for 400k)
        brute = oracle.local_minima_bruteforce(points.z, tin.triangles, exclude_hull=hull)
        assert np.array_equal(brute, sparse_min)
        assert summary["LOCAL_MINIMA"] == int(brute.sum())
    assert summary["NUM_POINTS"] == n and summary["NUM_TRIANGLES"] == len(tin.triangles)
    assert summary["MAX_ORDER"] == 0 and summary["OPTIMAL"] is True
