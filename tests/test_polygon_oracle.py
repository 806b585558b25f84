"""Self-checks of the polygon order-k oracle (tests/polygon_oracle.py): the ILP against exhaustive
enumeration for all objectives, the fast admissible set against the one from the definitions,
the convex case against tests/orderk_oracle.py, k = 0 against scipy's Delaunay, smallest_order,
and hand-made cases whose numbers are derived in the comments.

Pure Python; nothing from optimal_tin / plugin is imported.
"""
import itertools
import math
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial import Delaunay
from shapely.geometry import Point, Polygon

import oracle
import orderk_oracle as ko
import polygon_oracle as po

CASES = (("minima", False), ("minima", True), ("length", False), ("max_area", False),
         ("min_angle", False), ("max_edge", False))
NEW_OBJECTIVES = ("max_degree",) + po.PAIR_OBJECTIVES
TERRAINS = ("maungawhau_volcano", "kinzel_springs_vip_mountain", "delft_ahn_flat_urban",
            "autzen_urban_lidar")


def _heights(rng, ring_of, kind):
    n = len(ring_of)
    if kind == 0:
        return rng.random(n)
    if kind == 1:  # few distinct values: the index tie-break matters
        return rng.integers(0, 3, size=n).astype(np.float64)
    if kind == 2:  # flat: the order is the index order
        return np.zeros(n)
    # boundary high, inner low with ties: the number of inner minima depends on the triangulation
    return np.where(ring_of >= 0, 5 + rng.random(n), rng.integers(0, 3, size=n)).astype(float)


def _spiky_star_with_positive_order(rng):
    """A star polygon with very uneven radii whose smallest order is >= 1 (about one in five)."""
    while True:
        outer = po.random_simple_polygon(rng, 9, radius=(0.1, 1.0))
        if po.smallest_order(outer, [], []) > 0:
            return outer


def _instances():
    """(id, outer, holes, inner, z) with n <= 12, deterministic; 0-3 inner points."""
    rng = np.random.default_rng(20240917)
    out = []

    def add(name, outer, holes=(), inner=(), z=None):
        q = len(out)
        inner = np.asarray(inner, dtype=np.float64).reshape(-1, 2)
        _, _, ring_of = po.polygon_points(outer, holes, inner)
        if z is None:  # with >= 2 inner points mostly heights that make inner minima vary
            z = _heights(rng, ring_of, 3 if len(inner) >= 2 and q % 3 else q % 3)
        out.append((f"{q:02d}-{name}", outer, list(holes), inner, z))

    def inside(outer, holes, q, margin=0.03):
        count = min(q % 4, 12 - len(outer) - sum(len(h) for h in holes))
        return po.points_inside(rng, outer, holes, count, margin=margin)

    for q in range(4):
        outer = po.convex_polygon(rng, 4 + q % 3)
        add("convex", outer, inner=inside(outer, (), q))
    for q in range(4):
        outer = po.random_simple_polygon(rng, 5 + q % 4)
        add("star", outer, inner=inside(outer, (), q + 2))
    for q in range(3):
        outer = _spiky_star_with_positive_order(rng)
        add("spiky", outer, inner=inside(outer, (), q + 1, margin=0.02))
    for q in range(3):
        outer = po.comb_polygon(rng, 2)
        add("comb", outer, inner=inside(outer, (), q + 1, margin=0.02))
    for q in range(6):
        outer = po.collinear_run_polygon(rng, q % 3)
        add("collinear", outer, inner=inside(outer, (), q + 1))
    for q in range(5):
        outer, holes = po.polygon_with_hole(rng)
        add("hole", outer, holes, inner=inside(outer, holes, q))
    for q in range(3):
        outer = po.bay_polygon(rng)
        add("bay", outer, inner=inside(outer, (), q + 1, margin=0.02))
    add("bay-exact", po.bay_polygon())
    for q, name in enumerate(TERRAINS):
        outer, holes, inner, z = po.terrain_polygon(name, rng, 2 + q % 2)
        add(name.split("_")[0], outer, holes, inner, z)
    return out


INSTANCES = _instances()
IDS = [i[0] for i in INSTANCES]


def _hull_instances():
    """(id, outer, holes, inner, z): point sets given as their convex hull (collinear hull points
    as ring vertices) with the other points inside; random floats and small lattices (collinear
    and cocircular points), integer heights with ties on most."""
    rng = np.random.default_rng(20250311)
    out = []
    while len(out) < 8:
        q = len(out)
        n = 7 + q % 5
        if q % 2:
            grid = np.array([(x, y) for x in range(4) for y in range(3 + q % 3)], dtype=float)
            xy = grid[rng.choice(len(grid), size=n, replace=False)]
        else:
            xy = rng.random((n, 2))
        try:
            hull = oracle.convex_hull(xy)
        except ValueError:  # all collinear
            continue
        rest = [i for i in range(n) if i not in set(hull)]
        if not rest:
            continue
        z = rng.integers(0, 3, size=n).astype(float) if q % 4 != 2 else rng.random(n)
        # z follows the polygon order of P: ring, then the inner points
        out.append((f"{q:02d}-hull{'-lattice' if q % 2 else ''}", xy[hull], [], xy[rest],
                    z))
    return out


HULL_INSTANCES = _hull_instances()
HULL_IDS = [i[0] for i in HULL_INSTANCES]


def test_enough_instances():
    assert len(INSTANCES) >= 30
    assert all(len(z) <= 12 for *_, z in INSTANCES)
    orders = [po.smallest_order(o, h, i) for _, o, h, i, _ in INSTANCES]
    assert sum(s > 0 for s in orders) >= 5  # enough cases where small k is infeasible


@pytest.mark.parametrize("name,outer,holes,inner,z", INSTANCES, ids=IDS)
def test_ilp_equals_enumeration(name, outer, holes, inner, z):
    xy, edges, ring_of = po.polygon_points(outer, holes, inner)
    # The fast admissible set (centroid test) equals the one from the definitions (corner-cone
    # test), here with every triangle allowed (k = n).
    tris, orders = po.admissible_polygon_triangles(outer, holes, inner, len(xy))
    naive_tris, naive_orders = po.naive_admissible_polygon_triangles(outer, holes, inner, len(xy))
    np.testing.assert_array_equal(tris, naive_tris)
    np.testing.assert_array_equal(orders, naive_orders)
    np.testing.assert_array_equal(orders, oracle.brute_force_orders(xy, tris, prefilter=False))

    for k in range(4):
        for objective, boundary_minima in CASES:
            e_value, e_tris = po.enumerate_polygon_optimum(outer, holes, inner, z, k, objective,
                                                           boundary_minima)
            i_value, i_tris = po.polygon_ilp_optimum(outer, holes, inner, z, k, objective,
                                                     boundary_minima)
            assert (e_value is None) == (i_value is None), (k, objective, e_value, i_value)
            if e_value is None:
                assert e_tris is None and i_tris is None
                continue
            for value, tris in ((e_value, e_tris), (i_value, i_tris)):
                po.check_polygon_triangulation(xy, edges, tris, k=k)
                assert po.polygon_objective_value(xy, z, tris, objective, ring_of >= 0,
                                                  boundary_minima) == value
            if objective == "length":
                assert i_value == pytest.approx(e_value, rel=1e-9)
            else:  # integers, or floats converted from equal exact keys
                assert i_value == e_value, (k, objective, boundary_minima)


def test_hull_instances_have_collinear_ring_vertices():
    # The ring of a lattice hull keeps its collinear points, and they are exactly the hull points.
    collinear = 0
    for name, outer, holes, inner, z in HULL_INSTANCES:
        xy, _, ring_of = po.polygon_points(outer, holes, inner)
        np.testing.assert_array_equal(ring_of >= 0, oracle.hull_mask(xy))
        pts, m = oracle.exact_points(outer), len(outer)
        collinear += any(oracle._orient_exact(pts[q - 1], pts[q], pts[(q + 1) % m]) == 0
                         for q in range(m))
    assert collinear >= 2


@pytest.mark.parametrize("name,outer,holes,inner,z", INSTANCES + HULL_INSTANCES,
                         ids=IDS + HULL_IDS)
def test_new_objectives_ilp_equals_enumeration(name, outer, holes, inner, z):
    # max_degree and the pair objectives: the ILP's linearisations against the best key over all
    # triangulations; convex_edges also with 0/1 heights (many coplanar, so non-convex, pairs).
    xy, edges, ring_of = po.polygon_points(outer, holes, inner)
    ties = np.random.default_rng(len(xy)).integers(0, 2, size=len(xy)).astype(np.float64)
    runs = [(objective, z) for objective in NEW_OBJECTIVES] + [("convex_edges", ties)]
    for k in range(5):
        for objective, heights in runs:
            e_value, e_tris = po.enumerate_polygon_optimum(outer, holes, inner, heights, k,
                                                           objective)
            i_value, i_tris = po.polygon_ilp_optimum(outer, holes, inner, heights, k, objective)
            assert (e_value is None) == (i_value is None), (k, objective, e_value, i_value)
            if e_value is None:
                assert e_tris is None and i_tris is None
                continue
            keys = []
            for value, tris in ((e_value, e_tris), (i_value, i_tris)):
                po.check_polygon_triangulation(xy, edges, tris, k=k)
                assert po.polygon_objective_value(xy, heights, tris, objective,
                                                  ring_of >= 0) == value
                keys.append(po.polygon_objective_key(xy, heights, tris, objective, ring_of >= 0))
            assert keys[0] == keys[1] and i_value == e_value, (k, objective, keys)
            if objective != "area_ratio":
                assert type(i_value) is int and type(e_value) is int


def _recount(xy, z, triangles):
    """(largest degree, convex interior edges, largest adjacent area ratio), written apart from
    the oracle: Fractions of the floats, degrees from the set of undirected edges, convexity as
    the opposite vertex above the plane's height there (barycentric interpolation)."""
    F = [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(xy).tolist()]
    Z = [Fraction(float(h)) for h in z]
    tris = [tuple(int(v) for v in t) for t in np.asarray(triangles).tolist()]

    def area2(a, b, c):
        return ((F[b][0] - F[a][0]) * (F[c][1] - F[a][1])
                - (F[b][1] - F[a][1]) * (F[c][0] - F[a][0]))

    undirected = {frozenset(e) for a, b, c in tris for e in ((a, b), (b, c), (c, a))}
    degree = Counter(v for e in undirected for v in e)
    owner = {(t[i], t[(i + 1) % 3]): t for t in tris for i in range(3)}
    convex, worst = 0, Fraction(1)
    for (x, y), t in owner.items():
        if x > y or (y, x) not in owner:
            continue
        u = owner[(y, x)]
        (w,) = set(t) - {x, y}
        (a,) = set(u) - {x, y}
        whole = area2(x, y, w)
        plane = (area2(a, y, w) * Z[x] + area2(x, a, w) * Z[y] + area2(x, y, a) * Z[w]) / whole
        convex += Z[a] > plane
        r = Fraction(abs(area2(*t))) / abs(area2(*u))
        worst = max(worst, r, 1 / r)
    return max(degree.values()), convex, worst


def test_new_objective_keys_recounted_independently():
    checked = 0
    for name, outer, holes, inner, z in INSTANCES[::3] + HULL_INSTANCES[::2]:
        xy, _, ring_of = po.polygon_points(outer, holes, inner)
        ties = np.random.default_rng(len(xy)).integers(0, 2, size=len(xy)).astype(np.float64)
        for tris in itertools.islice(po.enumerate_polygon_triangulations(outer, holes, inner, 3),
                                     60):
            for heights in (z, ties):
                degree, convex, ratio = _recount(xy, heights, tris)
                keys = [po.polygon_objective_key(xy, heights, tris, objective, ring_of >= 0)
                        for objective in NEW_OBJECTIVES]
                assert keys == [degree, -convex, ratio], name
                assert po.polygon_objective_value(xy, heights, tris, "area_ratio",
                                                  ring_of >= 0) == float(ratio)
            checked += 1
    assert checked > 200


def test_new_objectives_by_hand():
    canon = oracle.canonical_triangles

    def values(outer, holes, inner, z, tris, objective):
        xy, _, ring_of = po.polygon_points(outer, holes, inner)
        return po.polygon_objective_value(xy, z, tris, objective, ring_of >= 0)

    def optimum(outer, holes, inner, z, k, objective):
        i_value, i_tris = po.polygon_ilp_optimum(outer, holes, inner, z, k, objective)
        e_value, _ = po.enumerate_polygon_optimum(outer, holes, inner, z, k, objective)
        assert i_value == e_value
        return i_value, oracle.canonical_triangles(i_tris)

    # Unit square 0 (0,0) 1 (1,0) 2 (1,1) 3 (0,1): cocircular, so both diagonals have order 0.
    sq = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)
    d02, d13 = [(0, 1, 2), (0, 2, 3)], [(0, 1, 3), (1, 2, 3)]
    z = np.array([0, 1, 0, 1], dtype=np.float64)
    # Diagonal 0-2: the plane through 0 (0,0,0), 2 (1,1,0), 3 (0,1,1) is z = y - x, -1 at
    # 1 (1,0), below its height 1: convex. Diagonal 1-3: the plane through 1 (1,0,1),
    # 3 (0,1,1), 0 (0,0,0) is z = x + y, 2 at 2 (1,1), above its height 0: not convex.
    assert values(sq, [], [], z, d02, "convex_edges") == 1
    assert values(sq, [], [], z, d13, "convex_edges") == 0
    assert optimum(sq, [], [], z, 0, "convex_edges") == (1, canon(d02))
    # Heights negated: the planes become z = x - y (1 at vertex 1, above -1) and z = -x - y
    # (-2 at vertex 2, below 0): now only 1-3 is convex.
    assert optimum(sq, [], [], -z, 0, "convex_edges") == (1, canon(d13))
    # Flat: four coplanar points, the determinant is 0, not > 0.
    assert values(sq, [], [], np.zeros(4), d02, "convex_edges") == 0
    assert optimum(sq, [], [], np.zeros(4), 0, "convex_edges")[0] == 0
    # Either diagonal: two corners of degree 3 (two sides and the diagonal), equal halves.
    for tris in (d02, d13):
        assert values(sq, [], [], z, tris, "max_degree") == 3
        assert values(sq, [], [], z, tris, "area_ratio") == 1.0

    # The same square doubled with its centre 4 (1,1): the fan is the only triangulation; the
    # centre has degree 4, each corner 3 (two sides and a spoke); equal triangles, ratio 1. A pit
    # (centre -1, corners 0): across the spoke 0-4 the plane of (0, 1, 4) is z = -y, -2 at
    # 3 (0,2), below its height 0, and so on by symmetry: 4 convex spokes. A peak: none.
    inner = np.array([(1, 1)], dtype=np.float64)
    fan = [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)]
    pit = np.array([0, 0, 0, 0, -1], dtype=np.float64)
    assert optimum(2 * sq, [], inner, pit, 0, "max_degree") == (4, canon(fan))
    assert optimum(2 * sq, [], inner, pit, 0, "area_ratio") == (1.0, canon(fan))
    assert optimum(2 * sq, [], inner, pit, 0, "convex_edges") == (4, canon(fan))
    assert optimum(2 * sq, [], inner, -pit, 0, "convex_edges") == (0, canon(fan))

    # Kite 0 (0,0) 1 (1,-1) 2 (3,0) 3 (1,1). Diagonal 1-3: areas 1 (0, 1, 3) and 2 (1, 2, 3),
    # ratio 2; it is the Delaunay edge (the circle of 0, 1, 3 has centre (1,0), radius 1, and 2
    # is at distance 2; the circle of 1, 2, 3 has centre (7/4, 0), r^2 = 25/16, and 0 is at
    # 49/16). Diagonal 0-2: areas 3/2 and 3/2, ratio 1, but (0, 1, 2) has 3 in its circle
    # (centre (3/2, 1/2), r^2 = 5/2, 3 at 1/2): order 1.
    kite = np.array([(0, 0), (1, -1), (3, 0), (1, 1)], dtype=np.float64)
    zk = np.zeros(4)
    assert values(kite, [], [], zk, [(0, 1, 3), (1, 2, 3)], "area_ratio") == 2.0
    assert values(kite, [], [], zk, [(0, 1, 2), (0, 2, 3)], "area_ratio") == 1.0
    assert optimum(kite, [], [], zk, 0, "area_ratio") == (2.0, canon([(0, 1, 3), (1, 2, 3)]))
    assert optimum(kite, [], [], zk, 1, "area_ratio") == (1.0, canon([(0, 1, 2), (0, 2, 3)]))
    for q in range(8):  # the same kite from every start vertex, both orientations
        ring = np.roll(kite, q, axis=0)[::1 if q < 4 else -1]
        assert optimum(ring, [], [], zk, 0, "area_ratio")[0] == 2.0
        assert optimum(ring, [], [], zk, 1, "area_ratio")[0] == 1.0
    # Ratios are exact: with 1 moved to (1, -1 - 2^-40) the 0-2 halves have areas
    # 3 (1 + 2^-40) / 2 and 3 / 2, ratio exactly 1 + 2^-40.
    kite2 = kite.copy()
    kite2[1, 1] -= 2.0 ** -40
    key = po.polygon_objective_key(kite2, zk, [(0, 1, 2), (0, 2, 3)], "area_ratio",
                                   np.ones(4, dtype=bool))
    assert key == 1 + Fraction(1, 2 ** 40)

    # A single triangle has no interior edge: degree 2, no convex edge, ratio 1.
    tri = np.array([(0, 0), (2, 0), (0, 1)], dtype=np.float64)
    for objective, expected in (("max_degree", 2), ("convex_edges", 0), ("area_ratio", 1.0)):
        assert optimum(tri, [], [], np.arange(3.0), 0, objective) == (expected,
                                                                       canon([(0, 1, 2)]))

    # Square 4 x 4 with the square hole (1,1)-(3,3): 4 trapezoids, each cut by a diagonal
    # (16 triangulations). Each vertex has degree 3 (two ring sides and a trapezoid side) plus
    # its diagonals; a vertex takes two diagonals unless all four trapezoids turn the same way,
    # so the least largest degree is 4, reached by exactly 2 triangulations, else 5.
    outer = np.array([(0, 0), (4, 0), (4, 4), (0, 4)], dtype=np.float64)
    hole = [np.array([(1, 1), (3, 1), (3, 3), (1, 3)], dtype=np.float64)]
    found = list(po.enumerate_polygon_triangulations(outer, hole, [], 9))
    zh = np.array([0, 0, 0, 0, -1, -1, -1, -1], dtype=np.float64)
    degrees = [values(outer, hole, [], zh, t, "max_degree") for t in found]
    assert len(found) == 16 and sorted(degrees) == [4, 4] + [5] * 14
    assert optimum(outer, hole, [], zh, 9, "max_degree")[0] == 4
    # Each trapezoid has areas 2 (on the outer side) and 1 (on the hole side): ratio 2 inside it,
    # and at most 2 across the trapezoid sides.
    assert {values(outer, hole, [], zh, t, "area_ratio") for t in found} == {2.0}
    # A pit (hole ring at -1): each trapezoid is planar (the bottom one lies in z = -y), so its
    # diagonal is not convex, and the 4 trapezoid sides are convex creases (the surface is the
    # maximum of the 4 planes). A plateau (+1): the minimum of the planes, nothing convex.
    assert {values(outer, hole, [], zh, t, "convex_edges") for t in found} == {4}
    assert {values(outer, hole, [], -zh, t, "convex_edges") for t in found} == {0}
    assert optimum(outer, hole, [], zh, 9, "convex_edges")[0] == 4


def test_every_triangulation_is_valid_and_counted_once():
    for name, outer, holes, inner, z in INSTANCES[::3]:
        xy, edges, _ = po.polygon_points(outer, holes, inner)
        found = list(po.enumerate_polygon_triangulations(outer, holes, inner, 3))
        canon = {frozenset(oracle.canonical_triangles(t)) for t in found}
        assert len(canon) == len(found), name
        for t in found[:20]:
            po.check_polygon_triangulation(xy, edges, np.array(t), k=3)


def test_known_triangulation_counts():
    rng = np.random.default_rng(3)
    # Generic convex m-gon, every triangle allowed: Catalan(m - 2).
    for m, catalan in ((5, 5), (6, 14), (7, 42)):
        outer = po.convex_polygon(rng, m)
        assert sum(1 for _ in po.enumerate_polygon_triangulations(outer, [], [], m)) == catalan
    # Square with one extra vertex in the middle of a side: of the 5 triangulations of a convex
    # pentagon, the 2 that cut off the flat vertex's degenerate ear are impossible.
    square = np.array([(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)], dtype=np.float64)
    assert sum(1 for _ in po.enumerate_polygon_triangulations(square, [], [], 9)) == 3
    # Concave quadrilateral (dart): only the diagonal through the reflex vertex is inside.
    dart = np.array([(0, 4), (-2, -1), (0, 1), (2, -1)], dtype=np.float64)
    found = list(po.enumerate_polygon_triangulations(dart, [], [], 9))
    assert len(found) == 1 and oracle.canonical_triangles(found[0]) == {(0, 1, 2), (0, 2, 3)}
    # Square with a square hole (same centre, axis-parallel): the ring between them is 4
    # trapezoids, each cut by one of its 2 diagonals: 2^4 = 16 triangulations of 8 triangles.
    outer = np.array([(0, 0), (4, 0), (4, 4), (0, 4)], dtype=np.float64)
    hole = np.array([(1, 1), (3, 1), (3, 3), (1, 3)], dtype=np.float64)
    found = list(po.enumerate_polygon_triangulations(outer, [hole], [], 9))
    assert len(found) == 16 and all(len(t) == 8 for t in found)


def test_orientation_is_normalised():
    rng = np.random.default_rng(11)
    outer, holes = po.polygon_with_hole(rng)
    inner = po.points_inside(rng, outer, holes, 2)
    xy, edges, ring_of = po.polygon_points(outer, holes, inner)
    n_outer = len(outer)
    # Reversed input rings: same point set, the vertices of each ring in reverse order.
    r_outer, r_holes = outer[::-1], [h[::-1] for h in holes]
    r_xy, r_edges, _ = po.polygon_points(r_outer, r_holes, inner)
    perm = np.concatenate([np.arange(n_outer)[::-1], n_outer + np.arange(len(holes[0]))[::-1],
                           np.arange(n_outer + len(holes[0]), len(xy))])
    np.testing.assert_array_equal(r_xy, xy[perm])
    assert {tuple(perm[e]) for e in r_edges.tolist()} == {tuple(e) for e in edges.tolist()}
    pts = oracle.exact_points(xy)
    for u, v in edges.tolist():
        assert ring_of[u] == ring_of[v] >= 0
    for q in range(1 + len(holes)):  # region on the left: exact signed area of each ring
        ring_edges = [e for e in edges.tolist() if ring_of[e[0]] == q]
        area2 = sum(pts[u][0] * pts[v][1] - pts[v][0] * pts[u][1] for u, v in ring_edges)
        assert (area2 > 0) == (q == 0)  # outer counter-clockwise, holes clockwise
    z = rng.random(len(xy))  # distinct heights: minima do not depend on the index order
    for objective, boundary_minima in CASES:
        a = po.polygon_ilp_optimum(outer, holes, inner, z, 3, objective, boundary_minima)[0]
        b = po.polygon_ilp_optimum(r_outer, r_holes, inner, z[perm], 3, objective,
                                   boundary_minima)[0]
        assert a == pytest.approx(b, rel=1e-12)
    for objective in NEW_OBJECTIVES:  # exact: none depends on the index order
        a = po.polygon_ilp_optimum(outer, holes, inner, z, 3, objective)[0]
        assert a == po.polygon_ilp_optimum(r_outer, r_holes, inner, z[perm], 3, objective)[0]


def test_convex_polygon_matches_point_set_oracle():
    # With a convex outer ring (collinear side vertices allowed) the region is the convex hull
    # of P and the ring vertices are exactly its hull points: both oracles solve the same problem.
    rng = np.random.default_rng(17)
    polygons = [po.convex_polygon(rng, 4 + q) for q in range(4)]
    polygons += [po.collinear_run_polygon(rng, 0) for _ in range(3)]
    for q, outer in enumerate(polygons):
        inner = po.points_inside(rng, outer, (), 2 + q % 3, margin=0.03)
        xy, _, ring_of = po.polygon_points(outer, [], inner)
        np.testing.assert_array_equal(ring_of >= 0, oracle.hull_mask(xy))
        z = _heights(rng, ring_of, 3 if q % 2 else 1)
        for k in range(4):
            for objective, boundary_minima in CASES[:3]:
                value, _ = po.polygon_ilp_optimum(outer, [], inner, z, k, objective,
                                                  boundary_minima)
                expected, _ = ko.ilp_optimum(xy, z, k, objective, boundary_minima)
                assert value == pytest.approx(expected, rel=1e-12), (q, k, objective)


def test_order0_is_the_delaunay_triangulation_inside():
    # Generic points: an order-0 triangulation uses Delaunay triangles of P only, so it exists
    # exactly when every boundary edge is a Delaunay edge, and then it is the set of Delaunay
    # triangles inside the region.
    rng = np.random.default_rng(23)
    seen = {True: 0, False: 0}
    for q in range(16):
        outer = po.random_simple_polygon(rng, 9, radius=(0.1, 1.0))
        inner = po.points_inside(rng, outer, (), q % 3, margin=0.02)
        xy, edges, _ = po.polygon_points(outer, [], inner)
        delaunay = [tuple(t) if oracle.orient(*xy[t]) > 0 else (t[0], t[2], t[1])
                    for t in Delaunay(xy).simplices.tolist()]
        directed = {d for a, b, c in delaunay for d in ((a, b), (b, c), (c, a))}
        conforming = all(tuple(e) in directed for e in edges.tolist())
        value, tris = po.polygon_ilp_optimum(outer, [], inner, np.zeros(len(xy)), 0, "length")
        assert (value is not None) == conforming
        seen[conforming] += 1
        if conforming:  # the Delaunay triangles whose centroid shapely finds inside
            region = Polygon(outer)
            expected = [t for t in delaunay if region.contains(Point(xy[list(t)].mean(axis=0)))]
            assert oracle.canonical_triangles(tris) == oracle.canonical_triangles(expected)
    assert seen[True] and seen[False]


@pytest.mark.parametrize("name,outer,holes,inner,z", INSTANCES[::2], ids=IDS[::2])
def test_smallest_order(name, outer, holes, inner, z):
    s = po.smallest_order(outer, holes, inner)
    assert 0 <= s <= len(z) - 3
    # Lower bound: every boundary edge needs a triangle on its inner side.
    _, edges, _ = po.polygon_points(outer, holes, inner)
    tris, orders = po.admissible_polygon_triangles(outer, holes, inner, len(z))
    sides = [{(t[0], t[1]), (t[1], t[2]), (t[2], t[0])} for t in tris.tolist()]
    assert s >= max(min(o for side, o in zip(sides, orders.tolist()) if tuple(e) in side)
                    for e in edges.tolist())
    assert po.polygon_ilp_optimum(outer, holes, inner, z, s, "max_area")[0] is not None
    assert next(po.enumerate_polygon_triangulations(outer, holes, inner, s), None) is not None
    if s > 0:
        assert po.polygon_ilp_optimum(outer, holes, inner, z, s - 1, "minima")[0] is None
        assert next(po.enumerate_polygon_triangulations(outer, holes, inner, s - 1), None) is None


def test_bay_has_no_order0_triangulation():
    # The C-shaped hook of bay_polygon(): vertices
    #   0 (0,0)  1 (8,0)  2 (8,1)  3 (1,1)  4 (1,2)  5 (4,2)  6 (8,2)  7 (8,3)  8 (0,3).
    # The lower arm is y in [0, 1], the upper arm y in [2, 3], the bay 1 < y < 2 opens to the
    # right. Vertex 5 sits in the middle of the upper arm's lower side, across the bay.
    outer = po.bay_polygon()
    np.testing.assert_array_equal(outer, [(0, 0), (8, 0), (8, 1), (1, 1), (1, 2), (4, 2),
                                          (8, 2), (8, 3), (0, 3)])
    # Boundary edge 1 -> 2 (the lower arm's far end) needs a triangle on its left. Third vertex
    # 0: right angle at 1, circumcentre (4, 0.5), r^2 = 16.25; inside are 3 (d^2 9.25), 4 (11.25)
    # and 5 (2.25), not 6 (18.25), 7, 8: order 3. Third vertex 3: centre (4.5, 0.5), r^2 = 12.5;
    # only 5 (2.5) is inside (0: 20.5, 4 and 6: 14.5): order 1. Any other third vertex is
    # collinear (6, 7), makes a side through the bay (4, 5) or has 5 on a side (8).
    tris, orders = po.admissible_polygon_triangles(outer, [], [], 6)
    on_far_end = {tuple(t): int(o) for t, o in zip(tris.tolist(), orders.tolist())
                  if any((t[i], t[(i + 1) % 3]) == (1, 2) for i in range(3))}
    assert on_far_end == {(0, 1, 2): 3, (1, 2, 3): 1}
    # Hence no order-0 triangulation.
    z = np.arange(9, dtype=np.float64)
    assert po.polygon_ilp_optimum(outer, [], [], z, 0, "length") == (None, None)
    assert po.enumerate_polygon_optimum(outer, [], [], z, 0, "length") == (None, None)
    # At k = 1: (1, 2, 3) is forced, and then the bottom edge 0 -> 1 takes (0, 1, 3): its other
    # third vertices are 2 (order 3, as above) or have a side crossing the boundary. The column
    # (0, 3, 4, 8) is a convex quadrilateral, cut by 0-4 or 3-8. The upper arm 4 5 6 7 8 (5 flat
    # between 4 and 6) has 3 triangulations (fans at 5, 7 and 8); the fan at 8 has (6, 7, 8),
    # circumcentre (4, 2.5), r^2 = 16.25, with 3 (d^2 11.25), 4 (9.25) and 5 (0.25) inside:
    # order 3. So 2 x 2 = 4 order-1 triangulations, of 9 - 2 = 7 triangles each.
    assert po.smallest_order(outer, [], []) == 1
    found = list(po.enumerate_polygon_triangulations(outer, [], [], 1))
    assert len(found) == 4 and all(len(t) == 7 for t in found)
    assert all({(0, 1, 3), (1, 2, 3)} <= oracle.canonical_triangles(t) for t in found)
    # Largest area: (0, 1, 3) (base 8, height 1) has 4, and nothing is larger: the triangles on
    # the long sides 0 -> 1 and 7 -> 8 have height <= 1, all others lie in smaller pieces.
    value, best = po.polygon_ilp_optimum(outer, [], [], z, 1, "max_area")
    assert value == 4.0
    assert value == po.enumerate_polygon_optimum(outer, [], [], z, 1, "max_area")[0]


def test_objective_values_by_hand():
    # Square 2 x 2 with its centre 4: the fan has four right isosceles triangles.
    outer = np.array([(0, 0), (2, 0), (2, 2), (0, 2)], dtype=np.float64)
    inner = np.array([(1, 1)], dtype=np.float64)
    xy, _, ring_of = po.polygon_points(outer, [], inner)
    fan = [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)]
    mask = ring_of >= 0
    z = np.array([1, 2, 3, 4, 0], dtype=np.float64)
    assert po.polygon_objective_value(xy, z, fan, "minima", mask) == 1  # the centre
    assert po.polygon_objective_value(xy, z + [0, 0, 0, 0, 9], fan, "minima", mask) == 0
    assert po.polygon_objective_value(xy, z + [0, 0, 0, 0, 9], fan, "minima", mask, True) == 1
    assert po.polygon_objective_value(xy, z, fan, "length", mask) == \
        pytest.approx(8 + 4 * math.sqrt(2), rel=1e-15)
    assert po.polygon_objective_value(xy, z, fan, "max_area", mask) == 1.0
    assert po.polygon_objective_value(xy, z, fan, "max_edge", mask) == 2.0
    assert po.polygon_objective_value(xy, z, fan, "min_angle", mask) == pytest.approx(45.0)
    # The fan is the only triangulation (the centre is on both diagonals), also at k = 0.
    for objective in po.OBJECTIVES:
        value, tris = po.polygon_ilp_optimum(outer, [], inner, z, 0, objective)
        assert oracle.canonical_triangles(tris) == oracle.canonical_triangles(fan)
    # Without the centre: the two diagonals give equal values except for minima ties.
    assert po.polygon_ilp_optimum(outer, [], [], z[:4], 0, "min_angle")[0] == \
        pytest.approx(45.0)
    assert po.polygon_ilp_optimum(outer, [], [], z[:4], 0, "max_area")[0] == 2.0
    # A 30-60-90 triangle: the smallest angle is exactly 30 degrees.
    tri = np.array([(0, 0), (math.sqrt(3), 0), (0, 1)])
    value = po.polygon_ilp_optimum(tri, [], [], np.zeros(3), 0, "min_angle")[0]
    assert value == pytest.approx(30.0, rel=1e-12)


def test_invalid_input_is_rejected():
    square = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)
    with pytest.raises(ValueError):  # bow tie
        po.polygon_points(np.array([(0, 0), (1, 1), (1, 0), (0, 1)], dtype=np.float64))
    with pytest.raises(ValueError):  # inner point on the boundary
        po.polygon_points(square, [], [(0.5, 0)])
    with pytest.raises(ValueError):  # inner point in the hole
        po.polygon_points(4 * square, [square + 1], [(1.5, 1.5)])
    with pytest.raises(ValueError):  # hole outside
        po.polygon_points(square, [square + 3])
    with pytest.raises(ValueError):  # ring folding back on itself
        po.polygon_points(np.array([(0, 0), (2, 0), (1, 0), (1, 1)], dtype=np.float64))


def test_generators():
    rng = np.random.default_rng(5)
    for variant in range(3):
        ring = po.collinear_run_polygon(rng, variant)
        pts = oracle.exact_points(ring)
        m = len(ring)
        runs = [q for q in range(m)
                if oracle._orient_exact(pts[q - 1], pts[q], pts[(q + 1) % m]) == 0]
        assert runs, f"variant {variant} has no three consecutive collinear vertices"
    comb = po.comb_polygon(rng, 3)
    assert len(comb) == 12
    pts = oracle.exact_points(comb)
    assert any(oracle._orient_exact(pts[q - 1], pts[q], pts[(q + 1) % 12]) < 0
               for q in range(12))  # a reflex vertex
    outer, holes = po.polygon_with_hole(rng)
    inner = po.points_inside(rng, outer, holes, 5, margin=0.05)
    region = Polygon(outer, holes)
    diag = float(np.hypot(*(outer.max(axis=0) - outer.min(axis=0))))
    assert all(region.boundary.distance(Point(p)) > 0.049 * diag for p in inner)
    for name in TERRAINS[:2]:
        outer, holes, inner, z = po.terrain_polygon(name, rng, 4)
        xy, _, _ = po.polygon_points(outer, holes, inner)
        assert len(z) == len(xy) and len(inner) == 4 and np.isfinite(z).all()


def test_terrain_medium_k_only_improves():
    # ILP only (too large to enumerate): a terrain polygon with 16 inner points.
    rng = np.random.default_rng(31)
    outer, holes, inner, z = po.terrain_polygon("kinzel_springs_vip_mountain", rng, 16)
    xy, edges, _ = po.polygon_points(outer, holes, inner)
    s = po.smallest_order(outer, holes, inner)
    for objective, boundary_minima in CASES:
        base, _ = po.polygon_ilp_optimum(outer, holes, inner, z, s, objective, boundary_minima)
        value, tris = po.polygon_ilp_optimum(outer, holes, inner, z, s + 2, objective,
                                             boundary_minima, time_limit=20)
        po.check_polygon_triangulation(xy, edges, tris, k=s + 2)
        if objective == "min_angle":  # maximised
            assert value >= base
        else:
            assert value <= base + 1e-9 * abs(base)
    # The new objectives on the same polygon (convex_edges only to s + 1: at s + 2 HiGHS takes
    # seconds); larger k only improves.
    for objective, step in (("max_degree", 2), ("area_ratio", 2), ("convex_edges", 1)):
        base, _ = po.polygon_ilp_optimum(outer, holes, inner, z, s, objective)
        value, tris = po.polygon_ilp_optimum(outer, holes, inner, z, s + step, objective,
                                             time_limit=20)
        po.check_polygon_triangulation(xy, edges, tris, k=s + step)
        assert (value >= base) if objective == "convex_edges" else (value <= base)
