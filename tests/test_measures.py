"""plugin/core/measures.py and the Tin measures, against independent computations."""
import math
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optimal_tin import core
from optimal_tin.core import _native, measures

import oracle
import stabbing_oracle as so
import strategies as S

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.filter_too_much,
                                                      HealthCheck.data_too_large])


def random_flips(xy, triangles, rng, count):
    """Flip ``count`` random interior edges whose quadrilateral is strictly convex (exact test):
    a valid, usually non-Delaunay triangulation of the same points."""
    tris = [list(t) for t in np.asarray(triangles).tolist()]
    pts = oracle.ExactPoints(xy)
    for _ in range(count):
        apex = {}
        for k, (i, j, l) in enumerate(tris):
            apex[(i, j)], apex[(j, l)], apex[(l, i)] = (k, l), (k, i), (k, j)
        inner = [e for e in apex if (e[1], e[0]) in apex and e[0] < e[1]]
        rng.shuffle(inner)
        for i, j in inner:
            (k, a), (k2, b) = apex[(i, j)], apex[(j, i)]
            if (oracle._orient_exact(pts[a], pts[i], pts[b]) > 0
                    and oracle._orient_exact(pts[b], pts[j], pts[a]) > 0):
                tris[k], tris[k2] = [a, i, b], [b, j, a]
                break
        else:
            break
    return np.array(tris, dtype=np.int32)


def halfedges_of(triangles):
    """Twin of each half-edge 3t+i (from vertex i to i+1 of triangle t), -1 on the hull."""
    tris = np.asarray(triangles)
    index = {}
    for t, tri in enumerate(tris.tolist()):
        for i in range(3):
            index[(tri[i], tri[(i + 1) % 3])] = 3 * t + i
    he = np.full(3 * len(tris), -1, dtype=np.int32)
    for (a, b), e in index.items():
        he[e] = index.get((b, a), -1)
    return he


def independent_edges(triangles):
    return {tuple(sorted(p)) for t in np.asarray(triangles).tolist()
            for p in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}


def angles_deg(p, q, r):
    """All three interior angles of a triangle (float, atan2 of cross and dot at each vertex)."""
    out = []
    for a, b, c in ((p, q, r), (q, r, p), (r, p, q)):
        u = (b[0] - a[0], b[1] - a[1])
        v = (c[0] - a[0], c[1] - a[1])
        out.append(math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]),
                                           u[0] * v[0] + u[1] * v[1])))
    return out


@st.composite
def tins(draw):
    """(points, triangles, tin) with z of few distinct values (many ties); triangulation is the
    Delaunay one or a randomly flipped one."""
    xy = draw(S.point_sets)
    rng = np.random.default_rng(draw(S.seeds))
    levels = draw(st.sampled_from([1, 2, 3, 5, 1000]))
    z = rng.integers(0, levels, len(xy)).astype(float) * draw(st.sampled_from([1.0, 0.1, -3.0]))
    points = core.prepare_points(xy, z)
    tin = core.delaunay(points)
    if draw(st.booleans()):
        flipped = random_flips(xy, tin.triangles, rng, draw(st.integers(1, 30)))
        tin = core.tin_from_triangles(points, flipped)
    return points, tin


# ----------------------------------------------------------------------------------------------
# Local minima
# ----------------------------------------------------------------------------------------------
@settings(max_examples=S.examples(120), **SETTINGS)
@given(tins())
def test_local_minima_match_bruteforce(case):
    points, tin = case
    z, tris = points.z, tin.triangles
    hull = oracle.hull_mask(points.xy)
    with_hull = oracle.local_minima_bruteforce(z, tris)
    without = oracle.local_minima_bruteforce(z, tris, exclude_hull=hull)
    assert np.array_equal(tin.local_min_with_hull, with_hull), \
        f"rows {np.flatnonzero(tin.local_min_with_hull != with_hull)[:10]}"
    assert np.array_equal(tin.local_min, without)
    assert np.array_equal(measures.local_minima(z, tin.edges), with_hull)
    assert np.array_equal(measures.local_minima(z, tin.edges, exclude=hull), without)
    s = tin.summary()
    assert s["LOCAL_MINIMA"] == int(without.sum())
    assert s["LOCAL_MINIMA_WITH_HULL"] == int(with_hull.sum())
    assert with_hull.sum() >= 1  # the lowest vertex in (z, index) order is always a minimum
    lowest = min(range(len(z)), key=lambda v: (z[v], v))
    assert with_hull[lowest]


def test_local_minima_of_edges_in_either_direction():
    # (z, index) order: 2 < 0 < 1 < 3; vertex 4 has no edge, so it is no minimum.
    z = np.array([1.0, 1.0, 0.0, 2.0, -1.0])
    edges = np.array([[1, 0], [0, 3], [3, 1]], dtype=np.int32)
    assert measures.local_minima(z, edges).tolist() == [True, False, False, False, False]
    assert measures.local_minima(z, edges[:, ::-1]).tolist() == [True, False, False, False, False]
    with_pit = np.vstack([edges, [[2, 1]]]).astype(np.int32)
    assert measures.local_minima(z, with_pit).tolist() == [True, False, True, False, False]
    rank = np.array([1, 2, 0, 3, 4], dtype=np.int32)  # the same order as integer heights
    assert measures.local_minima(rank, with_pit).tolist() == [True, False, True, False, False]
    with pytest.raises(ValueError, match="out of range"):
        measures.local_minima(z, np.array([[0, 5]], dtype=np.int32))


def test_flat_pit_counts_once_at_lowest_index():
    # 5 x 5 grid rising away from a 2 x 2 flat pit at z = 0, and one lower hull corner.
    xy = np.array([(i, j) for i in range(5) for j in range(5)], float)
    rng = np.random.default_rng(0)
    perm = rng.permutation(len(xy))
    xy = xy[perm]
    z = 10.0 + (xy[:, 0] - 1.5) ** 2 + (xy[:, 1] - 1.5) ** 2  # rises away from the pit
    pit = [k for k, (x, y) in enumerate(xy.tolist()) if x in (1, 2) and y in (1, 2)]
    z[pit] = 0.0
    corner = [k for k, p in enumerate(xy.tolist()) if p == [4.0, 4.0]][0]
    z[corner] = -1.0
    tin = core.delaunay(core.prepare_points(xy, z))
    assert np.flatnonzero(tin.local_min).tolist() == [min(pit)]
    assert sorted(np.flatnonzero(tin.local_min_with_hull).tolist()) == sorted([min(pit), corner])
    assert tin.summary()["LOCAL_MINIMA"] == 1
    assert tin.summary()["LOCAL_MINIMA_WITH_HULL"] == 2
    # All flat: the order is the index alone, so the minima are the vertices all of whose
    # neighbours have a higher index (vertex 0 always among them).
    flat = core.delaunay(core.prepare_points(xy, np.zeros(len(xy))))
    nbrs = {}
    for a, b in independent_edges(flat.triangles):
        nbrs.setdefault(a, set()).add(b)
        nbrs.setdefault(b, set()).add(a)
    expected = [v for v in range(len(xy)) if min(nbrs[v]) > v]
    assert expected[0] == 0
    assert np.flatnonzero(flat.local_min_with_hull).tolist() == expected


def test_local_minima_vertex_without_neighbours():
    z = np.array([0.0, 1.0, 2.0, 3.0, -5.0])
    edges = measures.edges_from_triangles(np.array([[0, 1, 2], [1, 3, 2]], np.int32))
    assert measures.local_minima(z, edges).tolist() == [True, False, False, False, False]


def test_local_minima_handmade():
    # Square split by the diagonal 1-2; z ties between 0 and 3 broken by index.
    z = np.array([1.0, 2.0, 2.0, 1.0])
    tris = np.array([[0, 1, 2], [1, 3, 2]], np.int32)
    edges = measures.edges_from_triangles(tris)
    # 0's neighbours 1, 2 (z 2): min. 3's neighbours 1, 2 (z 2): min (0 is not adjacent).
    assert measures.local_minima(z, edges).tolist() == [True, False, False, True]
    z = np.array([2.0, 1.0, 1.0, 3.0])
    # 1 and 2 are adjacent and tie: only the lower index, 1.
    assert measures.local_minima(z, edges).tolist() == [False, True, False, False]
    assert measures.local_minima(z, edges, exclude=np.array([0, 1, 0, 0], bool)).tolist() == \
        [False, False, False, False]


# ----------------------------------------------------------------------------------------------
# Edges and degrees
# ----------------------------------------------------------------------------------------------
@settings(max_examples=S.examples(80), **SETTINGS)
@given(tins())
def test_edges_and_degrees(case):
    points, tin = case
    n = len(points)
    expected = independent_edges(tin.triangles)
    for edges in (tin.edges, measures.edges_from_triangles(tin.triangles)):
        assert edges.dtype == np.int32 and edges.ndim == 2 and edges.shape[1] == 2
        assert (edges[:, 0] < edges[:, 1]).all()
        as_set = set(map(tuple, edges.tolist()))
        assert len(as_set) == len(edges), "repeated edge"
        assert as_set == expected
    h = int(oracle.hull_mask(points.xy).sum())
    assert len(tin.edges) == 3 * n - h - 3
    count = Counter(v for e in expected for v in e)
    assert tin.degree.tolist() == [count[v] for v in range(n)]
    assert measures.vertex_degrees(n, tin.edges).dtype == np.int32
    assert tin.degree.sum() == 2 * len(expected)
    lengths = tin.edge_lengths
    e = tin.edges
    for k in range(0, len(e), max(1, len(e) // 50)):
        (x0, y0), (x1, y1) = points.xy[e[k, 0]], points.xy[e[k, 1]]
        exact = math.sqrt(float((Fraction(x1) - Fraction(x0)) ** 2 + (Fraction(y1) - Fraction(y0)) ** 2))
        assert lengths[k] == pytest.approx(exact, rel=1e-14)


def test_edges_with_halfedges_equal_deduplicated():
    rng = np.random.default_rng(11)
    xy = rng.random((3000, 2))
    tin = core.delaunay(core.prepare_points(xy, np.zeros(len(xy))))
    with_he = measures.edges_from_triangles(tin.triangles, tin.halfedges)
    without = measures.edges_from_triangles(tin.triangles)
    assert set(map(tuple, with_he.tolist())) == set(map(tuple, without.tolist())) == \
        independent_edges(tin.triangles)


# ----------------------------------------------------------------------------------------------
# Triangle attributes
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("offset", [(0.0, 0.0), (S.UTM_X, S.UTM_Y), (-1e6, 3e6)])
@pytest.mark.parametrize("plane, aspect", [
    ((-1, 0), 90.0),   # descends to the east
    ((1, 0), 270.0),   # descends to the west
    ((0, -1), 0.0),    # descends to the north
    ((0, 1), 180.0),   # descends to the south
    ((-1, -1), 45.0),  # north-east
    ((1, -1), 315.0),  # north-west
    ((-1, 1), 135.0),  # south-east
    ((1, 1), 225.0),   # south-west
    ((-2, 0), 90.0),
    ((0, -0.5), 0.0),
])
def test_aspect_and_slope_of_known_planes(plane, aspect, offset):
    gx, gy = plane
    local = np.array([[0, 0], [4, 0], [0, 4], [4, 4], [2, 1], [1, 3]], float)
    xy = local + np.array(offset)
    z = 100.0 + gx * local[:, 0] + gy * local[:, 1]  # exact: small integers and halves
    tin = core.delaunay(core.prepare_points(xy, z))
    att = tin.attributes
    assert np.allclose(att["aspect_deg"], aspect, atol=1e-9), att["aspect_deg"]
    slope = math.degrees(math.atan(math.hypot(gx, gy)))
    assert np.allclose(att["slope_deg"], slope, atol=1e-9)
    assert ((att["aspect_deg"] >= 0) & (att["aspect_deg"] < 360)).all()


def test_flat_triangles():
    xy = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)
    tin = core.delaunay(core.prepare_points(xy, np.full(4, 7.0)))
    att = tin.attributes
    assert (att["slope_deg"] == 0).all() and (att["aspect_deg"] == -1).all()


def test_slope_45_and_steep():
    xy = np.array([[0, 0], [1, 0], [0, 1]], float)
    att = measures.triangle_attributes(xy, np.array([0.0, 1.0, 0.0]), np.array([[0, 1, 2]]))
    assert att["slope_deg"][0] == pytest.approx(45.0, abs=1e-12)
    assert att["aspect_deg"][0] == pytest.approx(270.0, abs=1e-12)
    att = measures.triangle_attributes(xy, np.array([0.0, 0.0, -1e6]), np.array([[0, 1, 2]]))
    assert att["slope_deg"][0] == pytest.approx(math.degrees(math.atan(1e6)), abs=1e-9)
    assert att["aspect_deg"][0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("tri, expected", [
    ([[0, 0], [2, 0], [1, math.sqrt(3)]], 60.0),
    ([[0, 0], [1, 0], [0, 1]], 45.0),
    ([[0, 0], [math.sqrt(3), 0], [0, 1]], 30.0),
    ([[0, 0], [1000, 0], [500, 1]], math.degrees(math.atan2(1, 500))),
    ([[0, 0], [1, 0], [1e6, 1]], None),  # very obtuse sliver: compare with the reference
])
@pytest.mark.parametrize("offset", [(0.0, 0.0), (S.UTM_X, S.UTM_Y)])
@pytest.mark.parametrize("rotation", [0, 1, 2])
def test_min_angle_known_triangles(tri, expected, offset, rotation):
    tri = np.roll(np.array(tri, float), rotation, axis=0)
    xy = tri + np.array(offset)
    # Reference on the exact local differences of the stored doubles.
    d = [(float(Fraction(p[0]) - Fraction(xy[0, 0])), float(Fraction(p[1]) - Fraction(xy[0, 1])))
         for p in xy.tolist()]
    ref = min(angles_deg(*d))
    if expected is not None and offset == (0.0, 0.0):
        assert ref == pytest.approx(expected, abs=1e-9)
    att = measures.triangle_attributes(xy, np.zeros(3), np.array([[0, 1, 2]]))
    assert att["min_angle_deg"][0] == pytest.approx(ref, rel=1e-9, abs=1e-12)
    assert att["area"][0] == pytest.approx(abs(float(_exact_cross(xy, 0, 1, 2))) / 2, rel=1e-12)


def _exact_cross(xy, i, j, k):
    (ax, ay), (bx, by), (cx, cy) = [[Fraction(v) for v in xy[q]] for q in (i, j, k)]
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@settings(max_examples=S.examples(60), **SETTINGS)
@given(S.point_sets, S.seeds)
def test_attributes_of_random_tins(xy, seed):
    rng = np.random.default_rng(seed)
    a, b = rng.integers(-3, 4, 2)
    # z on the plane z = a (x - x0) + b (y - y0) (up to rounding of z).
    z = a * (xy[:, 0] - xy[0, 0]) + b * (xy[:, 1] - xy[0, 1])
    slope = math.degrees(math.atan(math.hypot(a, b)))
    aspect = math.degrees(math.atan2(-a, -b)) % 360 if (a or b) else -1.0
    tin = core.delaunay(core.prepare_points(xy, z))
    att = tin.attributes
    m = len(tin.triangles)
    for key in ("area", "slope_deg", "aspect_deg", "min_angle_deg"):
        assert att[key].shape == (m,) and att[key].dtype == np.float64
    for t in range(0, m, max(1, m // 40)):
        i, j, k = tin.triangles[t]
        cross = _exact_cross(xy, i, j, k)
        assert cross > 0
        if cross < 1e-280:  # subnormal-scale triangle (1-ulp moves around 0): floats underflow
            continue
        # Float area of a sliver: cancellation of the cross product is relative to |u| |v|.
        lu, lv = (math.hypot(xy[q, 0] - xy[i, 0], xy[q, 1] - xy[i, 1]) for q in (j, k))
        assert att["area"][t] == pytest.approx(float(cross) / 2, rel=1e-12, abs=1e-14 * lu * lv)
        d = [(float(Fraction(xy[q, 0]) - Fraction(xy[i, 0])),
              float(Fraction(xy[q, 1]) - Fraction(xy[i, 1]))) for q in (i, j, k)]
        ang = angles_deg(*d)
        assert sum(ang) == pytest.approx(180.0, abs=1e-6)
        assert att["min_angle_deg"][t] == pytest.approx(min(ang), rel=1e-6, abs=1e-9)
        if min(ang) > 10 and (a or b):  # well shaped: z rounding tilts the facet only slightly
            shortest = min(math.hypot(*d[1]), math.hypot(*d[2]),
                           math.hypot(d[2][0] - d[1][0], d[2][1] - d[1][1]))
            # An error of a few ulps of z over the shortest side, relative to the gradient.
            tol = 1e-7 + math.degrees(1e-13 * float(np.abs(z[[i, j, k]]).max())
                                      / (shortest * math.hypot(a, b)))
            assert att["slope_deg"][t] == pytest.approx(slope, abs=tol)
            diff = (att["aspect_deg"][t] - aspect + 180) % 360 - 180
            assert abs(diff) < tol, (att["aspect_deg"][t], aspect, tol)
        if not (a or b):
            assert att["slope_deg"][t] == 0 and att["aspect_deg"][t] == -1
    assert tin.summary()["MIN_ANGLE"] == pytest.approx(float(att["min_angle_deg"].min()))


# ----------------------------------------------------------------------------------------------
# Triangle orders (native, exact) and summary()
# ----------------------------------------------------------------------------------------------
@settings(max_examples=S.examples(60), **SETTINGS)
@given(S.point_sets, S.seeds, st.integers(1, 40))
def test_triangle_orders_of_flipped_tins_match_oracle(xy, seed, flips):
    rng = np.random.default_rng(seed)
    points = core.prepare_points(xy, np.zeros(len(xy)))
    flipped = random_flips(xy, core.delaunay(points).triangles, rng, flips)
    oracle.check_triangulation(xy, flipped, require_delaunay=False)
    tin = core.tin_from_triangles(points, flipped)
    expected = oracle.brute_force_orders(xy, flipped)
    got = np.asarray(tin.order)
    assert got.dtype == np.int32 and got.shape == (len(flipped),)
    bad = np.flatnonzero(got != expected)
    assert not len(bad), (f"triangle_orders differ at {bad[:5].tolist()}: got {got[bad[:5]].tolist()}"
                          f" expected {expected[bad[:5]].tolist()}")
    assert tin.summary()["MAX_ORDER"] == int(expected.max())
    assert tin.summary()["OPTIMAL"] is False
    # The same TIN with half-edges: the Delaunay-lemma shortcut must not hide positive orders.
    he = halfedges_of(flipped)
    assert _native.locally_delaunay(xy, flipped, he) == bool((expected == 0).all())
    with_he = core.Tin(points, flipped, he)
    assert np.array_equal(np.asarray(with_he.order), expected)


def test_triangle_orders_grid_cocircular_not_counted():
    # On an exact grid both diagonals of a cell are order 0; a long sliver has order > 0.
    xy = np.array([(i, j) for i in range(4) for j in range(4)], float)
    cell = np.array([[0, 4, 5], [0, 5, 1], [0, 4, 1], [4, 5, 1]], np.int32)  # both diagonals
    assert _native.triangle_orders(xy, cell, None, None).tolist() == [0, 0, 0, 0]
    sliver = np.array([[0, 12, 1]], np.int32)  # (0,0), (3,0), (0,1)
    assert _native.triangle_orders(xy, sliver, None, None).tolist() == \
        oracle.brute_force_orders(xy, sliver).tolist()


def test_triangle_orders_degenerate_triangle_is_minus_one():
    xy = np.array([[0, 0], [1, 1], [2, 2], [0, 1]], float)
    assert _native.triangle_orders(xy, np.array([[0, 1, 2]], np.int32), None, None).tolist() == [-1]


@settings(max_examples=S.examples(60), **SETTINGS)
@given(tins())
def test_summary_recomputed(case):
    points, tin = case
    xy, z = points.xy, points.z
    s = tin.summary()
    expected_keys = {"NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL",
                     "TOTAL_LENGTH", "MAX_ORDER", "MIN_ANGLE", "STABBING_NUMBER", "OPTIMAL"}
    assert set(s) == expected_keys
    assert s["STABBING_NUMBER"] == so.stabbing_number(xy, tin.triangles)
    assert s["NUM_POINTS"] == len(xy)
    assert s["NUM_TRIANGLES"] == len(tin.triangles) == 2 * len(xy) - int(oracle.hull_mask(xy).sum()) - 2
    hull = oracle.hull_mask(xy)
    assert s["LOCAL_MINIMA"] == int(oracle.local_minima_bruteforce(z, tin.triangles, hull).sum())
    assert s["LOCAL_MINIMA_WITH_HULL"] == int(oracle.local_minima_bruteforce(z, tin.triangles).sum())
    total = math.fsum(math.hypot(*(xy[b] - xy[a])) for a, b in independent_edges(tin.triangles))
    assert s["TOTAL_LENGTH"] == pytest.approx(total, rel=1e-12)
    assert s["MAX_ORDER"] == int(oracle.brute_force_orders(xy, tin.triangles).max())
    ref = min(min(angles_deg(*[(float(Fraction(xy[q, 0]) - Fraction(xy[t[0], 0])),
                                float(Fraction(xy[q, 1]) - Fraction(xy[t[0], 1]))) for q in t]))
              for t in tin.triangles.tolist())
    assert s["MIN_ANGLE"] == pytest.approx(ref, rel=1e-6, abs=1e-9)
    assert isinstance(s["OPTIMAL"], bool)
    for key in ("NUM_POINTS", "NUM_TRIANGLES", "LOCAL_MINIMA", "LOCAL_MINIMA_WITH_HULL", "MAX_ORDER"):
        assert type(s[key]) is int
    assert type(s["TOTAL_LENGTH"]) is float and type(s["MIN_ANGLE"]) is float


def test_summary_optimal_flag():
    xy = np.random.default_rng(3).random((50, 2))
    p = core.prepare_points(xy, np.zeros(50))
    tin = core.delaunay(p)
    assert tin.summary()["OPTIMAL"] is True and tin.summary()["MAX_ORDER"] == 0
    assert core.tin_from_triangles(p, tin.triangles).summary()["OPTIMAL"] is False


def test_tin_from_triangles_validates():
    p = core.prepare_points(np.random.default_rng(3).random((10, 2)), np.zeros(10))
    with pytest.raises(core.InputError):
        core.tin_from_triangles(p, np.zeros((3, 2), np.int32))
    with pytest.raises(core.InputError):
        core.tin_from_triangles(p, np.array([[0, 1, 10]]))
    with pytest.raises(core.InputError):
        core.tin_from_triangles(p, np.array([[0, -1, 2]]))


@settings(max_examples=S.examples(25), **SETTINGS)
@given(st.one_of(S.ulp_perturbed, S.scaled_grids, S.cocircular, S.extreme_scales), S.seeds)
def test_oracle_order_filters_are_conservative(xy, seed):
    """The oracle's float prefilters (bounding boxes, in-circle with error bound) never change
    an order: compare with testing every point exactly."""
    points = core.prepare_points(xy, np.zeros(len(xy)))
    flipped = random_flips(xy, core.delaunay(points).triangles, np.random.default_rng(seed), 25)
    fast = oracle.brute_force_orders(xy, flipped, prefilter=True)
    slow = oracle.brute_force_orders(xy, flipped, prefilter=False)
    assert np.array_equal(fast, slow)


@pytest.mark.parametrize("scale", [2.0 ** k for k in (-1000, -600, -500, -100, 0, 100, 500, 600, 1000)],
                         ids=lambda s: f"2^{int(np.log2(s))}")
def test_shape_measures_are_scale_invariant(scale):
    """Slope, aspect and minimum angle do not depend on the unit (x, y and z scaled together by a
    power of two: the same shapes exactly); the area scales by scale^2 where that is finite and
    normal."""
    xy = np.array([[0, 0], [1, 0], [0, 1], [3, 2]], float)
    tris = np.array([[0, 1, 2], [1, 3, 2]], np.int32)
    for z in ([0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 2.0], [5.0, 4.0, 3.0, 2.0]):
        z = np.array(z)
        ref = measures.triangle_attributes(xy, z, tris)
        got = measures.triangle_attributes(xy * scale, z * scale, tris)
        for key in ("slope_deg", "aspect_deg", "min_angle_deg"):
            assert np.allclose(got[key], ref[key], rtol=1e-12, atol=1e-12), \
                f"{key} at scale {scale!r}, z={z.tolist()}: {got[key].tolist()} != {ref[key].tolist()}"
        if 1e-300 < scale * scale < 1e300:
            assert np.allclose(got["area"], ref["area"] * scale * scale, rtol=1e-12, atol=0)


def test_tin_from_triangles_orients_exactly_and_flags_zero_area():
    # A near-degenerate sliver given clockwise, a plain clockwise triangle and an exactly
    # collinear one: the first two come back counter-clockwise (checked with Fractions), the
    # third is flagged.
    eps = 2.0 ** -52
    xy = np.array([[0.5, 0.5], [12.0, 12.0], [24.0, 24.0 + 24 * eps], [0.0, 1.0], [2.0, 2.0]])
    pts = core.PointSet(xy, np.zeros(5), np.arange(5))
    clockwise = [[0, 2, 1], [0, 3, 4]]  # the second is genuinely clockwise
    flat = [[0, 1, 4]]  # exactly collinear: zero area
    tin = core.tin_from_triangles(pts, clockwise + flat)
    for row in tin.triangles[:2]:
        assert oracle.orient(*(tuple(xy[i]) for i in row)) > 0
    assert tin.zero_area.tolist() == [False, False, True]
    assert tin.order[2] == -1


def test_summary_reports_progress_and_stops_on_cancel():
    rng = np.random.default_rng(5)
    tin = core.delaunay(core.prepare_points(rng.random((200, 2)), rng.random(200)))
    seen = []
    tin.summary(progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0
    fresh = core.delaunay(core.prepare_points(rng.random((200, 2)), rng.random(200)))
    with pytest.raises(core.CanceledError):
        fresh.summary(is_canceled=lambda: True)


def _edges_by_numpy(triangles):
    """Reference: distinct edges (a < b) in the order of their first side, by np.unique."""
    a = triangles.reshape(-1)
    b = triangles[:, [1, 2, 0]].reshape(-1)
    edges = np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1).astype(np.int32)
    _, first = np.unique(edges[:, 0].astype(np.int64) << 32 | edges[:, 1], return_index=True)
    return edges[np.sort(first)]


def test_edges_of_any_triangles_match_the_numpy_reference():
    # Any triangle list: repeated triangles and sides, either orientation, isolated ids, and a
    # fan of 5000 triangles around one vertex (its bucket is sorted, not scanned pairwise).
    rng = np.random.default_rng(5)
    for trial in range(30):
        m, n = int(rng.integers(1, 400)), int(rng.integers(3, 60))
        tris = np.array([rng.choice(n, size=3, replace=False) for _ in range(m)], dtype=np.int32)
        if trial % 3 == 0:
            tris = np.concatenate([tris, tris[::-1][:, [0, 2, 1]]])
        np.testing.assert_array_equal(measures.edges_from_triangles(tris), _edges_by_numpy(tris))
    fan = np.array([[0, i, i + 1] for i in range(1, 5001)] + [[0, 1, 2]], dtype=np.int32)
    got = measures.edges_from_triangles(fan)
    np.testing.assert_array_equal(got, _edges_by_numpy(fan))
    assert len(got) == 2 * 5000 + 1
    # Disjoint triangles with large ids: every side is a new edge (the set grows past half full).
    ids = np.arange(3 * 4000, dtype=np.int64) * 170_000  # up to 2.04e9
    disjoint = ids.reshape(-1, 3)[rng.permutation(4000)].astype(np.int32)
    got = measures.edges_from_triangles(disjoint)
    assert len(got) == 3 * 4000
    np.testing.assert_array_equal(got, _edges_by_numpy(disjoint))


finite_doubles = st.floats(allow_nan=False, allow_infinity=False, width=64)


def _check_sum_like_fsum(values):
    try:
        expected = math.fsum(values)
    except OverflowError:
        with pytest.raises(OverflowError):
            measures.exact_sum(values)
        return
    assert measures.exact_sum(values) == expected, values


@settings(max_examples=S.examples(300), **SETTINGS)
@given(st.lists(finite_doubles, max_size=40))
def test_exact_sum_is_fsum(values):
    _check_sum_like_fsum(values)


def test_exact_sum_ties_and_specials():
    # Round-half-even cases: the rest exactly half an ulp of the result, with a tiny tail of
    # either sign deciding the direction; cancellation to zero; subnormals; specials.
    half = 2.0 ** -53
    for values in ([1.0, half], [1.0, half, 2.0 ** -106], [1.0, half, -2.0 ** -106],
                   [1.0 + 2 * half, half], [1e16, 1.0, 1e-16], [1e100, 1.0, -1e100],
                   [5e-324] * 7, [0.1] * 10, [-0.5, 0.25, 0.25], [], [1e308, 1e308, -1e308]):
        _check_sum_like_fsum(values)
    assert measures.exact_sum([math.inf, 1.0]) == math.inf
    assert math.isnan(measures.exact_sum([math.nan, 1.0]))
    with pytest.raises(ValueError):
        measures.exact_sum([math.inf, -math.inf])
    lengths = np.random.default_rng(3).random(200_000)
    assert measures.exact_sum(lengths) == math.fsum(lengths)


def test_edge_lengths_are_numpy_hypot():
    rng = np.random.default_rng(8)
    xy = np.concatenate([rng.random((500, 2)), rng.random((500, 2)) * 1e3 + [5e5, 6e6]])
    edges = rng.integers(0, len(xy), (4000, 2)).astype(np.int32)
    d = xy[edges[:, 1]] - xy[edges[:, 0]]
    np.testing.assert_array_equal(measures.edge_lengths(xy, edges), np.hypot(d[:, 0], d[:, 1]))
    assert len(measures.edge_lengths(xy, np.zeros((0, 2), np.int32))) == 0
    with pytest.raises(ValueError, match="out of range"):
        measures.edge_lengths(xy, np.array([[0, len(xy)]], np.int32))
