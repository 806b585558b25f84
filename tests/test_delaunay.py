"""Delaunay triangulation through the façade (``core.delaunay``) and the native module, checked
against the independent exact oracle (tests/oracle.py) on inputs aimed at degeneracies."""
import math
import os
import subprocess
import sys
import time
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay as ScipyDelaunay

from optimal_tin import core
from optimal_tin.core import _native

import oracle
import strategies as S

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.filter_too_much,
                                                      HealthCheck.data_too_large])

#: Examples per strategy for the full validity check.
EXAMPLES = {"integer_grid": 60, "scaled_grid": 50, "collinear_heavy": 50, "cocircular": 60,
            "ulp_perturbed": 80, "clustered": 40, "extreme_scale": 50, "uniform": 30, "tiny": 60,
            "astronomic": 30}


def triangulate(xy, z=None, **kwargs):
    xy = np.asarray(xy, dtype=np.float64)
    z = np.zeros(len(xy)) if z is None else z
    return core.delaunay(core.prepare_points(xy, z), **kwargs)


def check_halfedges(tin):
    tris, he = tin.triangles, tin.halfedges
    m = len(tris)
    assert he is not None and he.dtype == np.int32 and he.shape == (3 * m,)
    start = tris.reshape(-1)
    end = tris[:, [1, 2, 0]].reshape(-1)
    e = np.arange(3 * m)
    inner = he >= 0
    assert (he[inner] < 3 * m).all()
    assert (he[he[inner]] == e[inner]).all(), "halfedges is not an involution"
    assert (start[he[inner]] == end[inner]).all() and (end[he[inner]] == start[inner]).all(), \
        "twin half-edges do not join the same two vertices in opposite directions"
    assert (he[inner] != e[inner]).all()
    # A hull half-edge (-1) has no reverse half-edge anywhere.
    key = {(a, b) for a, b in zip(start.tolist(), end.tolist())}
    for a, b in zip(start[~inner].tolist(), end[~inner].tolist()):
        assert (b, a) not in key, f"half-edge {a}->{b} marked hull but its twin exists"
    return int((~inner).sum())


_ISOLATED_CHILD = r"""
import resource, sys
import numpy as np
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # a runaway allocation fails fast
sys.path.insert(0, sys.argv[1])
from optimal_tin.core import _native
data = np.load(sys.argv[2])
for k in range(int(data["count"])):
    print("start", k, flush=True)
    out = _native.triangle_orders(data[f"xy{k}"], data[f"tris{k}"], None, None)
    print("orders", k, " ".join(map(str, out.tolist())), flush=True)
"""


def isolated_triangle_orders(cases, tmp_dir):
    """``_native.triangle_orders`` on each (xy, triangles) in a child process with a 3 GB address
    space limit, so that a crash or a runaway allocation becomes a test failure naming the input
    instead of killing the test run. Returns the list of order arrays."""
    path = os.path.join(str(tmp_dir), "cases.npz")
    arrays = {"count": np.array(len(cases))}
    for k, (xy, tris) in enumerate(cases):
        arrays[f"xy{k}"] = np.ascontiguousarray(xy, dtype=np.float64)
        arrays[f"tris{k}"] = np.ascontiguousarray(tris, dtype=np.int32)
    np.savez(path, **arrays)
    plugins = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build",
                           "plugins")
    proc = subprocess.run([sys.executable, "-c", _ISOLATED_CHILD, plugins, path],
                          capture_output=True, text=True, timeout=300)
    results, started = {}, None
    for line in proc.stdout.splitlines():
        word, k, *rest = line.split(" ")
        if word == "start":
            started = int(k)
        else:
            results[int(k)] = np.array(rest, dtype=np.int64)
    if proc.returncode != 0 or len(results) != len(cases):
        xy, tris = cases[started] if started is not None else (None, None)
        raise AssertionError(
            f"_native.triangle_orders died (exit code {proc.returncode}) on case {started}: "
            f"xy={None if xy is None else xy.tolist()!r} triangles={None if tris is None else tris.tolist()!r}"
            f"\nstderr: {proc.stderr[-800:]}")
    return [results[k] for k in range(len(cases))]


def full_check(xy, tin, direct_orders=True):
    tris = tin.triangles
    assert tris.dtype == np.int32 and tris.ndim == 2 and tris.shape[1] == 3
    pts = oracle.ExactPoints(xy)
    info = oracle.check_triangulation(xy, tris, require_delaunay=True, pts=pts)
    hull_halfedges = check_halfedges(tin)
    assert hull_halfedges == info["h"], "number of hull half-edges != points on the hull"
    expected_hull = np.zeros(len(xy), dtype=bool)
    expected_hull[info["hull"]] = True
    on_hull = np.asarray(tin.on_hull)
    assert on_hull.dtype == bool and on_hull.shape == (len(xy),)
    assert np.array_equal(on_hull, expected_hull), (
        f"on_hull differs from the exact hull at rows {np.flatnonzero(on_hull != expected_hull)[:10]}")
    order = np.asarray(tin.order)
    assert order.shape == (len(tris),)
    assert (order == 0).all(), f"tin.order > 0 for triangles {np.flatnonzero(order)[:10]}"
    # tin.order may be certified by the Delaunay lemma; run the circle searches too.
    if direct_orders:
        searched = _native.triangle_orders(xy, tris, None, None)
        assert (searched == 0).all(), \
            f"triangle_orders > 0 for triangles {np.flatnonzero(searched)[:10]}"
    assert _native.locally_delaunay(xy, tris, tin.halfedges)
    assert (oracle.brute_force_orders(xy, tris, pts=pts) == 0).all()
    oracle.check_perturbed_delaunay(xy, tris, pts=pts)
    return info


# ----------------------------------------------------------------------------------------------
# The oracle itself (so that a passing test means something)
# ----------------------------------------------------------------------------------------------
def _scipy_ccw(xy):
    t = ScipyDelaunay(xy).simplices.astype(np.int64)
    a, b, c = xy[t[:, 0]], xy[t[:, 1]], xy[t[:, 2]]
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    t[cw] = t[cw][:, [0, 2, 1]]
    return t


@pytest.mark.parametrize("n", [3, 5, 50, 500, 2000])
@pytest.mark.parametrize("scale", [1.0, 1e-9, 1e9])
def test_oracle_accepts_scipy_on_general_position(n, scale):
    xy = np.random.default_rng(n).random((n, 2)) * scale
    info = oracle.check_triangulation(xy, _scipy_ccw(xy))
    from scipy.spatial import ConvexHull
    assert set(info["hull"]) == set(ConvexHull(xy).vertices.tolist())


def test_oracle_rejects_broken_triangulations():
    xy = np.random.default_rng(7).random((200, 2))
    t = _scipy_ccw(xy)
    with pytest.raises(AssertionError, match="boundary|Euler|not vertices|area"):
        oracle.check_triangulation(xy, t[1:])
    with pytest.raises(AssertionError, match="clockwise"):
        oracle.check_triangulation(xy, t[:, [0, 2, 1]])
    with pytest.raises(AssertionError, match="directed edge"):
        oracle.check_triangulation(xy, np.concatenate([t, t[:1]]))
    # Flip one interior edge of a convex quadrilateral: still a triangulation, not Delaunay.
    apex = {}
    for k, (i, j, l) in enumerate(t.tolist()):
        apex[(i, j)], apex[(j, l)], apex[(l, i)] = (k, l), (k, i), (k, j)
    for (i, j), (k, a) in apex.items():
        if (j, i) in apex:
            k2, b = apex[(j, i)]
            if oracle.orient(xy[a], xy[i], xy[b]) > 0 and oracle.orient(xy[b], xy[j], xy[a]) > 0:
                t2 = t.copy()
                t2[k], t2[k2] = (a, i, b), (b, j, a)
                break
    oracle.check_triangulation(xy, t2, require_delaunay=False)
    with pytest.raises(AssertionError, match="not Delaunay"):
        oracle.check_triangulation(xy, t2)
    orders = oracle.brute_force_orders(xy, t2, prefilter=False)
    assert orders.sum() >= 2 and np.array_equal(orders, oracle.brute_force_orders(xy, t2, prefilter=True))
    # Overlapping but locally consistent: two triangles covering the same square twice.
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    with pytest.raises(AssertionError):
        oracle.check_triangulation(sq, np.array([[0, 1, 2], [0, 2, 3], [0, 1, 3]]))


def test_oracle_predicates():
    assert oracle.orient((0, 0), (1, 0), (0, 1)) == 1
    assert oracle.orient((0, 0), (0, 1), (1, 0)) == -1
    assert oracle.orient((0, 0), (0.1, 0.7), (0.3, 2.1)) != 0  # decimals are not exact
    assert oracle.orient((0, 0), (1, 7), (3, 21)) == 0
    assert oracle.orient((1, 1), (2, 2), (3, 3)) == 0
    assert oracle.in_circumcircle((0, 0), (1, 0), (0, 1), (0.5, 0.5))
    assert not oracle.in_circumcircle((0, 0), (1, 0), (0, 1), (1, 1))  # on the circle
    assert not oracle.in_circumcircle((0, 0), (0, 1), (1, 0), (2, 2))
    assert oracle.in_circumcircle((0, 0), (0, 1), (1, 0), (0.5, 0.5))  # clockwise input
    assert oracle.segments_cross((0, 0), (2, 2), (0, 2), (2, 0))
    assert not oracle.segments_cross((0, 0), (2, 2), (1, 1), (3, 0))  # touching
    assert not oracle.segments_cross((0, 0), (2, 2), (1, 1), (3, 3))  # overlapping
    assert not oracle.segments_cross((0, 0), (1, 0), (0, 0), (0, 1))  # shared endpoint
    sq = [(0, 0), (1, 0), (0, 1), (1, 1)]
    assert not oracle.perturbed_inside(sq[0], sq[1], sq[2], sq[3])
    assert oracle.perturbed_inside(sq[0], sq[1], sq[3], sq[2])
    grid = np.array([(i, j) for i in range(5) for j in range(4)], float)
    hull = oracle.convex_hull(grid)
    assert len(hull) == 2 * (5 + 4) - 4 and oracle.hull_mask(grid).sum() == 14
    with pytest.raises(ValueError):
        oracle.convex_hull(np.array([[0, 0], [1, 1], [2, 2], [5, 5]], float))
    z = np.array([1.0, 1.0, 2.0, 0.0])
    tris = np.array([[0, 1, 2], [1, 3, 2]])
    # Vertex 3 (z 0) is a minimum; 0 (z 1) has neighbours 1 (z 1, higher index) and 2: minimum.
    assert oracle.local_minima_bruteforce(z, tris).tolist() == [True, False, False, True]
    assert oracle.local_minima_bruteforce(z, tris, np.array([1, 0, 0, 0], bool)).tolist() == \
        [False, False, False, True]


# ----------------------------------------------------------------------------------------------
# Validity on every strategy
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(S.STRATEGIES))
def test_delaunay_valid(name, tmp_path):
    # At astronomic magnitudes the circle searches run in a child process (see
    # isolated_triangle_orders), smallest inputs first, so that a native crash is reported with
    # its input.
    isolated = name == "astronomic"
    cases = []

    @settings(max_examples=S.examples(EXAMPLES[name]), **SETTINGS)
    @given(S.STRATEGIES[name])
    def run(xy):
        tin = triangulate(xy)
        full_check(xy, tin, direct_orders=not isolated)
        if isolated:
            cases.append((xy, tin.triangles))

    run()
    if cases:
        cases.sort(key=lambda c: len(c[0]))
        for orders in isolated_triangle_orders(cases, tmp_path):
            assert (orders == 0).all()


@pytest.mark.parametrize("scale", [2.0 ** -1000, 2.0 ** -660, 2.0 ** -530, 2.0 ** -1060, 2.0 ** 660,
                                   2.0 ** 1000], ids=lambda s: f"2^{int(np.log2(s))}")
def test_triangle_orders_at_extreme_magnitudes(scale, tmp_path):
    """Circle searches on tiny / huge coordinates (run isolated: see isolated_triangle_orders)."""
    unit = np.array([[0, 0], [1, 0], [0, 1]], dtype=np.float64)
    grid = np.array([(i, j) for i in range(5) for j in range(4)], dtype=np.float64)
    cases = []
    for base in (unit, grid):
        xy = base * scale
        assert np.array_equal(xy / scale, base)  # exact (power of two): same combinatorics
        tris = core.delaunay(core.prepare_points(base, np.zeros(len(base)))).triangles
        cases.append((xy, tris))
    flipped = np.array([[0, 4, 5], [0, 5, 1], [4, 8, 5]], np.int32)  # arbitrary, overlapping ok
    cases.append((grid * scale, flipped))
    results = isolated_triangle_orders(cases, tmp_path)
    for (xy, tris), got in zip(cases, results):
        assert np.array_equal(got, oracle.brute_force_orders(xy, tris, prefilter=False))


@settings(max_examples=S.examples(12), **SETTINGS)
@given(S.large_grids)
def test_delaunay_valid_large_grids(xy):
    full_check(xy, triangulate(xy))


@settings(max_examples=S.examples(60), **SETTINGS)
@given(st.one_of(S.point_sets, S.astronomic))
def test_convex_hull_mask_matches_the_oracle(xy):
    """The exact hull without a triangulation (used for TINs without half-edges): collinear
    boundary points included, on grids, circles, collinear-heavy and tiny sets."""
    assert np.array_equal(_native.convex_hull_mask(np.ascontiguousarray(xy)), oracle.hull_mask(xy))


def test_native_module_directly():
    xy = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0.5], [2, 0]], float)
    tris, he = _native.delaunay(xy, None, None)
    assert tris.dtype == np.int32 and he.dtype == np.int32 and he.shape == (3 * len(tris),)
    oracle.check_triangulation(xy, tris)
    assert (_native.triangle_orders(xy, tris, None, None) == 0).all()
    assert np.array_equal(_native.convex_hull_mask(xy), oracle.hull_mask(xy))
    tris2, _ = _native.delaunay(xy)  # callbacks optional
    assert oracle.canonical_triangles(tris) == oracle.canonical_triangles(tris2)


@pytest.mark.parametrize("shape", [(30, 30), (64, 17), (2, 200), (100, 100)])
def test_large_exact_grids(shape):
    nx, ny = shape
    xy = np.stack(np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float),
                              indexing="ij"), -1).reshape(-1, 2)
    xy = xy[np.random.default_rng(nx).permutation(len(xy))]
    full_check(xy, triangulate(xy))


def test_many_lattice_points_on_one_circle():
    parts = [S.lattice_circle(r) for r in (1105, 65)] + [np.zeros((1, 2), np.int64)]
    xy = S.dedupe(np.concatenate(parts).astype(float), np.random.default_rng(3))
    full_check(xy, triangulate(xy))
    circle = S.lattice_circle(1105).astype(float)  # all 108 points cocircular
    tin = triangulate(circle)
    full_check(circle, tin)
    assert len(tin.triangles) == len(circle) - 2


def test_unit_square_diagonal_follows_the_perturbation():
    # (1, 1) is the lexicographically largest point, raised most: it lies outside the circle of
    # the other three, so the diagonal is (0, 1)-(1, 0) whatever the row order.
    sq = np.array([[0, 0], [0, 1], [1, 0], [1, 1]], float)
    for perm in ([0, 1, 2, 3], [3, 2, 1, 0], [2, 0, 3, 1], [1, 3, 0, 2]):
        tin = triangulate(sq[perm])
        edges = {tuple(sorted(map(tuple, sq[perm][list(e)].tolist()))) for e in tin.edges}
        assert ((0.0, 1.0), (1.0, 0.0)) in edges and ((0.0, 0.0), (1.0, 1.0)) not in edges


def test_nearly_collinear_by_one_ulp():
    for n in (3, 4, 10, 100):
        line = np.stack([np.arange(n, dtype=float), np.arange(n, dtype=float) * 3 + 1], 1)
        for k in {0, n // 2, n - 1}:
            for direction in (np.inf, -np.inf):
                xy = line.copy()
                xy[k, 1] = np.nextafter(xy[k, 1], direction)
                tin = triangulate(xy)
                full_check(xy, tin)
                assert len(tin.triangles) == n - 2


# ----------------------------------------------------------------------------------------------
# Independence of row order and of exact translation
# ----------------------------------------------------------------------------------------------
@settings(max_examples=S.examples(60), **SETTINGS)
@given(S.point_sets, S.seeds)
def test_independent_of_row_order(xy, seed):
    perm = np.random.default_rng(seed).permutation(len(xy))
    base = triangulate(xy)
    permuted = triangulate(xy[perm])
    mapped = perm[permuted.triangles]
    assert oracle.canonical_triangles(mapped) == oracle.canonical_triangles(base.triangles)
    assert np.array_equal(np.asarray(permuted.on_hull), np.asarray(base.on_hull)[perm])


def _exact_sum(a, b):
    """True when the float sum a + b (arrays) equals the exact sum (TwoSum error is zero)."""
    s = a + b
    bb = s - a
    err = (a - (s - bb)) + (b - bb)
    return bool(np.all(err == 0) and np.all(np.isfinite(s)))


def _exact_offsets(col):
    out = []
    for j in range(-80, 60):
        for c in (1, -1, 3, -3, 5):
            off = c * 2.0 ** j
            if _exact_sum(col, np.full_like(col, off)):
                out.append(off)
    return out


@settings(max_examples=S.examples(60), **SETTINGS)
@given(S.point_sets, st.data())
def test_independent_of_exact_translation(xy, data):
    ox_all, oy_all = _exact_offsets(xy[:, 0]), _exact_offsets(xy[:, 1])
    assume(ox_all or oy_all)
    ox = data.draw(st.sampled_from(ox_all)) if ox_all else 0.0
    oy = data.draw(st.sampled_from(oy_all)) if oy_all else 0.0
    shifted = xy + np.array([ox, oy])
    # The shift is exact: every shifted coordinate is the exact rational sum.
    for (x, y), (sx, sy) in zip(xy.tolist(), shifted.tolist()):
        assert Fraction(sx) == Fraction(x) + Fraction(ox) and Fraction(sy) == Fraction(y) + Fraction(oy)
    base = triangulate(xy)
    moved = triangulate(shifted)
    assert oracle.canonical_triangles(moved.triangles) == oracle.canonical_triangles(base.triangles)


@st.composite
def _utm_sets(draw):
    """Points at UTM magnitude on a 1/8 m raster (so the shift to the origin is exact) or general
    doubles within a window where subtracting the window origin is exact (Sterbenz)."""
    rng = np.random.default_rng(draw(S.seeds))
    n = draw(st.integers(3, 300))
    raster = draw(st.booleans())
    if raster:
        local = rng.integers(0, draw(st.sampled_from([8, 40, 8000])), size=(n, 2)) / 8.0
    else:
        local = rng.random((n, 2)) * draw(st.sampled_from([1.0, 100.0, 5000.0]))
    origin = np.array([float(draw(st.integers(166000, 834000))),
                       float(draw(st.integers(1000000, 9000000)))])
    return S.dedupe(local + origin, rng), origin


@settings(max_examples=S.examples(40), **SETTINGS)
@given(_utm_sets())
def test_utm_coordinates_same_as_shifted_to_origin(case):
    xy, origin = case
    assume(S.spans_area(xy))
    local = xy - origin
    back = local + origin
    assert np.array_equal(back, xy)
    for (x, y), (lx, ly) in zip(xy.tolist(), local.tolist()):  # the shift is exact
        assert Fraction(lx) == Fraction(x) - Fraction(origin[0])
        assert Fraction(ly) == Fraction(y) - Fraction(origin[1])
    big = triangulate(xy)
    small = triangulate(local)
    assert oracle.canonical_triangles(big.triangles) == oracle.canonical_triangles(small.triangles)
    full_check(xy, big)


# ----------------------------------------------------------------------------------------------
# Errors
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [0, 1, 2])
def test_too_few_points(n):
    xy = np.arange(2 * n, dtype=float).reshape(n, 2)
    with pytest.raises(core.InputError, match=rf"\b{n}\b|no points"):
        core.prepare_points(xy, np.zeros(n))
    with pytest.raises(core.InputError):
        core.delaunay(xy, z=np.zeros(n))


def test_z_required_and_shapes():
    with pytest.raises(core.InputError):
        core.delaunay([[0, 0], [1, 0], [0, 1]])
    with pytest.raises(core.InputError):
        core.prepare_points(np.zeros((4, 3)), np.zeros(4))
    with pytest.raises(core.InputError):
        core.prepare_points(np.random.random((4, 2)), np.zeros(3))


@pytest.mark.parametrize("xy", [
    [[0, 0], [1, 0], [2, 0]],
    [[0, 0], [0, 1], [0, 2], [0, 3], [0, -7]],
    [[i, 2 * i + 1] for i in range(50)],
    [[i * 0.5, -i * 0.25] for i in range(-20, 20)],
    [[600000 + i, 5000000 + 3 * i] for i in range(1000)],
    [[1e-9 * i, 1e-9 * i] for i in range(10)],
], ids=["3-horizontal", "vertical", "diagonal", "binary-fractions", "utm", "tiny"])
def test_all_collinear(xy):
    xy = np.asarray(xy, dtype=float)
    assert not S.spans_area(xy)
    with pytest.raises(core.CollinearPointsError):
        triangulate(xy)
    with pytest.raises(core.InputError):  # it is an InputError too
        triangulate(xy[::-1].copy())
    with pytest.raises(_native.CollinearError):
        _native.delaunay(np.ascontiguousarray(xy), None, None)


@pytest.mark.parametrize("where", ["x", "y", "z"])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite(where, value):
    xy = np.random.default_rng(1).random((10, 2))
    z = np.zeros(10)
    if where == "z":
        z[4] = value
    else:
        xy[4, "xy".index(where)] = value
    with pytest.raises(core.InputError):
        core.prepare_points(xy, z)
    with pytest.raises(core.InputError):
        core.delaunay(xy, z=z)
    if where != "z":
        with pytest.raises(ValueError):
            _native.delaunay(xy, None, None)


def test_coordinates_whose_differences_overflow_are_refused():
    xy = np.random.default_rng(1).random((10, 2)) * 2.0 ** 1022
    core.delaunay(xy, z=np.zeros(10))  # the largest taken: differences stay finite
    xy[3, 1] = -np.nextafter(2.0 ** 1022, np.inf)
    with pytest.raises(core.InputError, match="feature id 3"):
        core.prepare_points(xy, np.zeros(10))


@settings(max_examples=300, **SETTINGS)
@given(S.astronomic)
def test_astronomic_inputs_stay_within_the_coordinate_limit(xy):
    # The strategy's largest magnitudes must be ones the input checks accept: circles of radius
    # 65 scaled by 1e306 were refused, failing test_delaunay_valid on some random draws.
    from optimal_tin.core.points import MAX_COORDINATE
    assert np.abs(xy).max(initial=0.0) <= MAX_COORDINATE


def test_duplicates_rejected_with_count():
    rng = np.random.default_rng(5)
    xy = rng.random((20, 2))
    dup = np.concatenate([xy, xy[[3, 3, 7]]])  # 3 extra points in 2 groups
    dup = dup[rng.permutation(len(dup))]
    with pytest.raises(core.DuplicatePointsError) as info:
        core.prepare_points(dup, np.zeros(len(dup)))
    assert info.value.count == 3
    assert "3" in str(info.value)
    with pytest.raises(core.DuplicatePointsError) as info:
        core.delaunay(dup, z=np.zeros(len(dup)))
    assert info.value.count == 3
    # Bypassing prepare_points, the native core rejects duplicates itself.
    with pytest.raises(_native.DuplicateError):
        _native.delaunay(dup, None, None)
    raw = core.PointSet(dup, np.zeros(len(dup)), np.arange(len(dup), dtype=np.int64))
    with pytest.raises(core.DuplicatePointsError):
        core.delaunay(raw)


def test_duplicate_merge_rules_by_hand():
    xy = [[0, 0], [1, 0], [0, 1], [1, 0], [1, 1], [1, 0], [0, 1]]
    z = [5.0, 3.0, 7.0, 1.0, 2.0, 3.0, 9.0]
    ids = [10, 11, 12, 13, 14, 15, 16]
    expected_xy = [[0, 0], [1, 0], [0, 1], [1, 1]]
    cases = {
        core.DUPLICATES_LOWEST: ([5, 1, 7, 2], [10, 13, 12, 14]),
        core.DUPLICATES_HIGHEST: ([5, 3, 9, 2], [10, 11, 16, 14]),  # z tie 3, 3: first (id 11)
        core.DUPLICATES_MEAN: ([5, 7 / 3, 8, 2], [10, 11, 12, 14]),
    }
    for rule, (ez, eids) in cases.items():
        p = core.prepare_points(xy, z, ids, duplicates=rule)
        assert p.xy.tolist() == expected_xy
        assert np.allclose(p.z, ez, rtol=1e-15, atol=0) and p.z.dtype == np.float64
        assert p.ids.tolist() == eids and p.ids.dtype == np.int64
        assert p.merged == 3
        tin = core.delaunay(p)
        oracle.check_triangulation(p.xy, tin.triangles)
    with pytest.raises(core.InputError):
        core.prepare_points(xy, z, ids, duplicates=7)
    # Merging can leave fewer than 3 points.
    with pytest.raises(core.InputError):
        core.prepare_points([[0, 0], [0, 0], [1, 1]], [1, 2, 3], duplicates=core.DUPLICATES_MEAN)


@settings(max_examples=S.examples(40), **SETTINGS)
@given(S.point_sets, S.seeds, st.sampled_from([core.DUPLICATES_LOWEST, core.DUPLICATES_HIGHEST,
                                               core.DUPLICATES_MEAN]))
def test_duplicate_merge_rules_match_independent_grouping(xy, seed, rule):
    rng = np.random.default_rng(seed)
    n = len(xy)
    rows = np.concatenate([np.arange(n), rng.integers(0, n, size=rng.integers(1, n + 1))])
    rows = rows[rng.permutation(len(rows))]
    pxy = xy[rows]
    z = rng.integers(0, 4, size=len(rows)).astype(float)  # many ties
    ids = rng.permutation(10 * len(rows))[:len(rows)].astype(np.int64)
    groups = {}
    for r, key in enumerate(map(tuple, pxy.tolist())):
        groups.setdefault(key, []).append(r)
    ordered = sorted(groups.values(), key=lambda g: g[0])  # by first member in input order
    exp_xy, exp_z, exp_ids = [], [], []
    for g in ordered:
        exp_xy.append(pxy[g[0]].tolist())
        if rule == core.DUPLICATES_MEAN:
            exp_z.append(math.fsum(z[g]) / len(g))
            exp_ids.append(ids[g[0]])
        else:
            pick = min(g, key=lambda r: (z[r] if rule == core.DUPLICATES_LOWEST else -z[r], r))
            exp_z.append(z[pick])
            exp_ids.append(ids[pick])
    p = core.prepare_points(pxy, z, ids, duplicates=rule)
    assert p.xy.tolist() == exp_xy
    assert np.allclose(p.z, exp_z, rtol=1e-14, atol=0)
    assert p.ids.tolist() == exp_ids
    assert p.merged == len(rows) - len(groups)
    with pytest.raises(core.DuplicatePointsError) as info:
        core.prepare_points(pxy, z, ids)
    assert info.value.count == len(rows) - len(groups)


# ----------------------------------------------------------------------------------------------
# Progress and cancel
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def big_points():
    rng = np.random.default_rng(2024)
    xy = rng.random((300_000, 2)) * 1000.0 + np.array([S.UTM_X, S.UTM_Y])
    return core.prepare_points(xy, rng.random(len(xy)))


class _CancelAfter:
    def __init__(self, calls):
        self.calls = 0
        self.after = calls
        self.requested_at = None

    def __call__(self):
        self.calls += 1
        if self.calls >= self.after:
            if self.requested_at is None:
                self.requested_at = time.perf_counter()
            return True
        return False


def test_cancel_delaunay(big_points):
    cancel = _CancelAfter(2)
    with pytest.raises(core.CanceledError):
        core.delaunay(big_points, is_canceled=cancel)
    done = time.perf_counter()
    assert cancel.requested_at is not None, f"is_canceled called only {cancel.calls} time(s)"
    assert done - cancel.requested_at < 1.0, f"took {done - cancel.requested_at:.3f} s after cancel"
    # Canceled at the very first poll.
    with pytest.raises(core.CanceledError):
        core.delaunay(big_points, is_canceled=lambda: True)
    # Still works afterwards, and a callback that never cancels changes nothing.
    small = core.prepare_points(big_points.xy[:2000], big_points.z[:2000])
    tin = core.delaunay(small, is_canceled=lambda: False, progress=lambda f: None)
    oracle.check_triangulation(small.xy, tin.triangles)


def test_cancel_triangle_orders(big_points):
    tin = core.delaunay(big_points)
    cancel = _CancelAfter(2)
    measured = core.tin_from_triangles(big_points, tin.triangles, is_canceled=cancel)
    with pytest.raises(core.CanceledError):
        measured.order
    done = time.perf_counter()
    assert cancel.requested_at is not None, f"is_canceled called only {cancel.calls} time(s)"
    assert done - cancel.requested_at < 1.0


def test_progress(big_points):
    seen = []

    def progress(fraction):
        seen.append(fraction)

    tin = core.delaunay(big_points, progress=progress)
    assert seen, "progress never called on 300k points"
    f = np.asarray(seen, dtype=float)
    assert np.isfinite(f).all() and (f >= 0).all() and (f <= 1).all(), f
    assert (np.diff(f) >= 0).all(), f"progress went backwards: {f.tolist()}"
    assert len(tin.triangles) == 2 * len(big_points) - int(np.asarray(tin.on_hull).sum()) - 2
    seen.clear()
    order = core.tin_from_triangles(big_points, tin.triangles, progress=progress).order
    assert (np.asarray(order) == 0).all()
    if seen:
        f = np.asarray(seen, dtype=float)
        assert (f >= 0).all() and (f <= 1).all() and (np.diff(f) >= 0).all(), f
