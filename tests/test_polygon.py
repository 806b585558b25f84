"""core.polygon_tin against the independent polygon oracle (tests/polygon_oracle.py): optimal
values for both objectives and k = 0..5, feasibility exactly when the oracle finds a
triangulation, valid triangulations (exact check) with orders <= k, reported values recomputed.
"""
import math

import numpy as np
import pytest

import oracle
import polygon_oracle as po
from optimal_tin import core
from optimal_tin.core.errors import InputError

OBJECTIVES = {0: "minima", 1: "length", 2: "min_angle", 3: "max_area", 4: "max_edge"}
CASES = ((0, False), (0, True), (1, False), (2, False), (3, False), (4, False))


def _instances():
    rng = np.random.default_rng(7)
    out = []
    for q in range(12):
        outer = po.random_simple_polygon(rng, 7 + q % 5, radius=(0.15 if q % 2 else 0.4, 1.0))
        out.append((f"star{q}", outer, [], po.points_inside(rng, outer, [], q % 6, margin=0.03)))
    for q in range(4):
        outer = po.convex_polygon(rng, 5 + q)
        out.append((f"convex{q}", outer, [], po.points_inside(rng, outer, [], 3 + q, margin=0.03)))
    for q in range(3):
        outer = po.comb_polygon(rng, 2 + q % 2)
        out.append((f"comb{q}", outer, [], po.points_inside(rng, outer, [], q, margin=0.02)))
    for q in range(3):
        outer = po.collinear_run_polygon(rng, q)
        out.append((f"collinear{q}", outer, [], po.points_inside(rng, outer, [], 2 + q, margin=0.03)))
    for q in range(4):
        outer, holes = po.polygon_with_hole(rng)
        out.append((f"hole{q}", outer, holes, po.points_inside(rng, outer, holes, q, margin=0.03)))
    out.append(("bay", po.bay_polygon(), [], np.zeros((0, 2))))
    return out


INSTANCES = _instances()


def _solve(outer, holes, inner, z_all, k, objective, hull):
    xy, _, _ = po.polygon_points(outer, holes, inner)
    nb = len(xy) - len(inner)
    polygon = core.prepare_polygon(outer, holes, inner, z_all[nb:], z_all[:nb])
    # prepare_polygon may reverse rings; map its vertex order back to the oracle's by position.
    return polygon, core.polygon_tin(polygon, k=k, objective=objective, boundary_minima=hull,
                                     smallest=False)


@pytest.mark.parametrize("name,outer,holes,inner", INSTANCES, ids=[i[0] for i in INSTANCES])
def test_polygon_tin_matches_the_oracle(name, outer, holes, inner):
    rng = np.random.default_rng(len(name) * 31 + len(inner))
    xy, edges, ring_of = po.polygon_points(outer, holes, inner)
    z = np.where(ring_of >= 0, 2 + rng.random(len(xy)), rng.random(len(xy)))
    for k in range(6):
        for objective, hull in CASES:
            expected, _ = po.polygon_ilp_optimum(outer, holes, inner, z, k, OBJECTIVES[objective],
                                                 boundary_minima=hull)
            if expected is None:
                with pytest.raises(core.NoTriangulationError):
                    _solve(outer, holes, inner, z, k, objective, hull)
                continue
            polygon, tin = _solve(outer, holes, inner, z, k, objective, hull)
            assert tin.optimal, (name, k, objective)
            # A valid triangulation of the polygon (exact), with orders <= k by brute force.
            po.check_polygon_triangulation(polygon.xy, polygon.boundary, tin.triangles, k=k)
            assert oracle.brute_force_orders(polygon.xy, tin.triangles).max() <= k
            value = po.polygon_objective_value(polygon.xy, polygon.z, tin.triangles,
                                               OBJECTIVES[objective], polygon.on_boundary, hull)
            assert tin.report.value == pytest.approx(value, rel=1e-12)
            if objective == 0:
                assert value == expected, (name, k, hull)
            elif objective == 1:
                assert math.isclose(value, expected, rel_tol=1e-9), (name, k)
            else:  # bottleneck: exact ranks, so the same triangle measure
                assert math.isclose(value, expected, rel_tol=1e-12), (name, k, objective)


@pytest.mark.parametrize("name,outer,holes,inner", INSTANCES[::3], ids=[i[0] for i in INSTANCES[::3]])
def test_smallest_order_matches_the_oracle(name, outer, holes, inner):
    polygon = core.prepare_polygon(outer, holes, inner)
    assert core.smallest_order(polygon) == po.smallest_order(outer, holes, inner)


def test_no_triangulation_reports_the_smallest_k():
    outer = po.bay_polygon()
    least = po.smallest_order(outer, [], [])
    assert least >= 1
    with pytest.raises(core.NoTriangulationError) as info:
        core.polygon_tin(core.prepare_polygon(outer), k=least - 1, objective=1)
    assert info.value.smallest_k == least and f"smallest K with one is {least}" in str(info.value)


def test_convex_polygon_equals_the_point_set_optimum():
    # A convex polygon of its hull vertices with points inside is the point-set problem.
    rng = np.random.default_rng(3)
    for trial in range(10):
        outer = po.convex_polygon(rng, 8)
        inner = po.points_inside(rng, outer, [], 25, margin=0.02)
        polygon = core.prepare_polygon(outer, [], inner, rng.random(25), rng.random(8))
        for k, objective in ((1, 0), (2, 1), (3, 0)):
            mine = core.polygon_tin(polygon, k=k, objective=objective, boundary_minima=True)
            theirs = core.orderk(polygon.xy, polygon.z, k=k, objective=objective, hull_minima=True)
            assert mine.report.value == pytest.approx(theirs.report.value, rel=1e-12)


@pytest.mark.parametrize("bad,message", [
    ([[0, 0], [1, 1], [1, 0], [0, 1]], "not valid"),
    ([[0, 0], [1, 0], [1, 0], [0, 1]], "repeats a vertex"),
    ([[0, 0], [1, 0], [2, 0]], "zero area|not valid"),
])
def test_invalid_polygons_are_refused(bad, message):
    with pytest.raises(InputError, match=message):
        core.prepare_polygon(bad)


def test_points_outside_or_on_the_boundary_are_dropped():
    polygon = core.prepare_polygon([[0, 0], [4, 0], [4, 4], [0, 4]],
                                   inner=[[1, 1], [5, 5], [4, 2], [2, 3]], inner_z=[1, 2, 3, 4])
    assert polygon.dropped == 2 and len(polygon.z) == 6
    # Ring vertices take the z of the nearest point given when the polygon has none.
    assert polygon.z[:4].tolist() == [1.0, 3.0, 2.0, 4.0]


def test_hole_touching_the_outer_ring_is_refused():
    with pytest.raises(InputError, match="touch|not valid"):
        core.prepare_polygon([[0, 0], [4, 0], [4, 4], [0, 4]], [[[2, 0], [3, 1], [1, 1]]])


def test_cancel_stops_the_run():
    rng = np.random.default_rng(1)
    angles = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    outer = np.column_stack([np.cos(angles), np.sin(angles)])
    inner = (rng.random((4000, 2)) - 0.5) * 1.4  # prepare_polygon drops those outside
    polygon = core.prepare_polygon(outer, [], inner, rng.random(len(inner)))
    with pytest.raises(core.CanceledError):
        core.polygon_tin(polygon, k=3, is_canceled=lambda: True)
    # Also while searching for the smallest K (the boundary is coarse: K = 0 fails).
    calls = []
    with pytest.raises(core.CanceledError):
        core.polygon_tin(polygon, k=0, is_canceled=lambda: calls.append(1) or len(calls) > 3)


def test_point_set_bottleneck_objectives_match_the_oracle():
    # orderktin with objectives 2-4 against the polygon oracle on the convex hull polygon.
    from scipy.spatial import ConvexHull
    rng = np.random.default_rng(5)
    integer_program = 0
    for trial in range(12):
        n = 9 + trial % 9 if trial < 8 else 40  # the larger ones have faces with points inside
        xy, z = rng.random((n, 2)), rng.random(n)
        hull = ConvexHull(xy).vertices
        inner = np.delete(xy, hull, axis=0)
        z_oracle = np.concatenate([z[hull], np.delete(z, hull)])
        for k in (range(4) if n < 40 else (4, 5)):
            for objective in (2, 3, 4):
                tin = core.orderk(xy, z, k=k, objective=objective)
                expected, _ = po.polygon_ilp_optimum(xy[hull], [], inner, z_oracle, k,
                                                     OBJECTIVES[objective])
                assert math.isclose(tin.report.value, expected, rel_tol=1e-12), (trial, k, objective)
                assert tin.optimal
                integer_program += tin.report.exact_fallback_faces
    assert integer_program > 0  # the integer program's bottleneck form was exercised


def test_largest_smallest_angle_is_the_delaunay_angle():
    # The Delaunay triangulation maximizes the smallest angle over all triangulations, and it is
    # order 0: so objective 2 gives its smallest angle for every K.
    rng = np.random.default_rng(11)
    xy, z = rng.random((400, 2)), rng.random(400)
    delaunay = core.delaunay(xy, z).attributes["min_angle_deg"].min()
    for k in (0, 2, 4):
        assert core.orderk(xy, z, k=k, objective=core.OBJECTIVE_MIN_ANGLE).report.value == delaunay


def _exact_pair_measures(xy, z, triangles):
    """(convex interior edges, largest adjacent area ratio as a Fraction) by exact arithmetic,
    written independently of the product."""
    from fractions import Fraction as F
    P = [(F(float(x)), F(float(y)), F(float(h))) for (x, y), h in zip(xy, z)]

    def area2(t):
        (ax, ay, _), (bx, by, _), (cx, cy, _) = (P[i] for i in t)
        return abs((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))

    side = {}
    for t in triangles:
        t = [int(v) for v in t]
        for i in range(3):
            side[(t[i], t[(i + 1) % 3])] = (tuple(t), t[(i + 2) % 3])
    convex, worst = 0, F(1)
    for (x, y), (t, w) in side.items():
        if (y, x) not in side or x > y:
            continue
        u, a = side[(y, x)]
        px, py, pz = P[x]
        rows = [[P[i][0] - px, P[i][1] - py, P[i][2] - pz] for i in (y, w, a)]
        det = (rows[0][0] * (rows[1][1] * rows[2][2] - rows[1][2] * rows[2][1])
               - rows[0][1] * (rows[1][0] * rows[2][2] - rows[1][2] * rows[2][0])
               + rows[0][2] * (rows[1][0] * rows[2][1] - rows[1][1] * rows[2][0]))
        convex += det > 0
        s1, s2 = area2(t), area2(u)
        worst = max(worst, max(s1, s2) / min(s1, s2))
    return convex, worst


def test_pair_objectives_match_enumeration():
    # Theorem 4 on polygons without points inside: the most convex edges and the smallest
    # largest area ratio of adjacent triangles, against all order-k triangulations.
    rng = np.random.default_rng(21)
    checked = 0
    for trial in range(14):
        outer = (po.collinear_run_polygon(rng) if trial % 4 == 3 else
                 po.random_simple_polygon(rng, 6 + trial % 5, radius=(0.3, 1.0)) if trial % 3
                 else po.convex_polygon(rng, 6 + trial % 4))
        xy, _, _ = po.polygon_points(outer)
        z = rng.integers(0, 4, size=len(xy)).astype(float) if trial % 2 else rng.random(len(xy))
        polygon = core.prepare_polygon(outer, vertex_z=z)
        for k in (0, 1, 2, 3, 4, 5, 6):
            all_t = list(po.enumerate_polygon_triangulations(outer, [], [], k))
            if not all_t:
                with pytest.raises(core.NoTriangulationError):
                    core.polygon_tin(polygon, k=k, objective=5, smallest=False)
                continue
            measures = [_exact_pair_measures(xy, z, t) for t in all_t]
            most = max(m[0] for m in measures)
            least_ratio = min(m[1] for m in measures)
            tin = core.polygon_tin(polygon, k=k, objective=5)
            mine = _exact_pair_measures(polygon.xy, polygon.z, tin.triangles)
            assert mine[0] == tin.report.value == most, (trial, k)
            tin = core.polygon_tin(polygon, k=k, objective=6)
            mine = _exact_pair_measures(polygon.xy, polygon.z, tin.triangles)
            assert mine[1] == least_ratio, (trial, k)
            assert tin.report.value == pytest.approx(float(least_ratio), rel=1e-12)
            assert oracle.brute_force_orders(polygon.xy, tin.triangles).max() <= k
            checked += 1
    assert checked > 30


def _max_degree(triangles, n):
    edges = {tuple(sorted(e)) for a, b, c in np.asarray(triangles).tolist()
             for e in ((a, b), (b, c), (c, a))}
    return int(np.bincount(np.array(sorted(edges)).reshape(-1), minlength=n).max())


def test_max_degree_matches_enumeration():
    # Theorem 2 on polygons without points inside: the least largest vertex degree over all
    # order-k triangulations (combs and spiky polygons force fans, so D varies widely).
    rng = np.random.default_rng(23)
    checked, degrees = 0, set()
    for trial in range(30):
        m = 5 + trial % 8
        outer = (po.comb_polygon(rng, 2 + trial % 2) if trial % 5 == 4 else
                 po.collinear_run_polygon(rng) if trial % 5 == 3 else
                 po.random_simple_polygon(rng, m) if trial % 3 else po.convex_polygon(rng, m))
        polygon = core.prepare_polygon(outer)
        n = len(polygon.z)
        for k in (0, 1, 2, 3, 4, 5, 9):
            all_t = list(po.enumerate_polygon_triangulations(outer, [], [], k))
            if not all_t:
                with pytest.raises(core.NoTriangulationError):
                    core.polygon_tin(polygon, k=k, objective=7, smallest=False)
                continue
            best = min(_max_degree(t, n) for t in all_t)
            tin = core.polygon_tin(polygon, k=k, objective=7)
            assert _max_degree(tin.triangles, n) == tin.report.value == best, (trial, k)
            po.check_polygon_triangulation(polygon.xy, polygon.boundary, tin.triangles, k)
            degrees.add(best)
            checked += 1
    assert checked > 150 and len(degrees) >= 4


def _height(xy):
    """Heights as a function of position (so any vertex order gets the same ones), with ties."""
    xy = np.asarray(xy, dtype=np.float64)
    return np.floor(3 * xy[:, 0] + 2 * xy[:, 1] ** 2 + 5 * xy[:, 0] * xy[:, 1])


def _coupled_measures(xy, z, triangles):
    convex, ratio = _exact_pair_measures(xy, z, triangles)
    return {5: -convex, 6: ratio, 7: _max_degree(triangles, len(xy))}  # smaller is better


def test_coupled_objectives_with_points_inside_match_enumeration():
    # Objectives 5-7 where the dynamic programs do not apply (points inside, holes): the integer
    # program over the whole polygon against all order-k triangulations.
    rng = np.random.default_rng(29)
    checked = 0
    for trial in range(16):
        if trial % 4 == 3:
            outer, holes = po.polygon_with_hole(rng)
            inner = po.points_inside(rng, outer, holes, count=trial % 2)
        elif trial % 4 == 2:
            outer, holes = po.collinear_run_polygon(rng), []
            inner = po.points_inside(rng, outer, count=1 + trial % 2)
        else:
            outer, holes = po.random_simple_polygon(rng, 5 + trial % 3), []
            inner = po.points_inside(rng, outer, count=1 + trial % 3)
        xy, _, _ = po.polygon_points(outer, holes, inner)
        polygon = core.prepare_polygon(outer, holes, inner, _height(inner) if len(inner) else None,
                                       vertex_z=_height(np.concatenate([outer, *holes])))
        for k in range(6):
            all_t = list(po.enumerate_polygon_triangulations(outer, holes, inner, k))
            for objective in (5, 6, 7):
                if not all_t:
                    with pytest.raises(core.NoTriangulationError):
                        core.polygon_tin(polygon, k=k, objective=objective, smallest=False)
                    continue
                best = min(_coupled_measures(xy, _height(xy), t)[objective] for t in all_t)
                tin = core.polygon_tin(polygon, k=k, objective=objective)
                po.check_polygon_triangulation(polygon.xy, polygon.boundary, tin.triangles, k)
                mine = _coupled_measures(polygon.xy, polygon.z, tin.triangles)[objective]
                assert mine == best, (trial, k, objective)
                assert tin.report.exact_fallback_faces == 1 and tin.report.optimal
                assert tin.report.value == pytest.approx(float(abs(best)), rel=1e-12)
                checked += 1
    assert checked > 150


def test_coupled_objectives_match_the_oracle_program():
    # Beyond enumeration: polygons with 6-14 points inside, against the oracle's own integer
    # program (a different linearisation), compared by the exact recount of both results.
    rng = np.random.default_rng(37)
    names = {5: "convex_edges", 6: "area_ratio", 7: "max_degree"}
    checked = 0
    for trial in range(12):
        if trial % 3 == 2:
            outer, holes = po.polygon_with_hole(rng, 7, 4)
        else:
            outer, holes = po.random_simple_polygon(rng, 7 + trial % 3), []
        inner = po.points_inside(rng, outer, holes, count=6 + trial)
        xy, _, _ = po.polygon_points(outer, holes, inner)
        polygon = core.prepare_polygon(outer, holes, inner, _height(inner),
                                       vertex_z=_height(np.concatenate([outer, *holes])))
        for k in (0, 1, 2, 4):
            for objective in (5, 6, 7):
                value, theirs = po.polygon_ilp_optimum(outer, holes, inner, _height(xy), k,
                                                       names[objective])
                if value is None:
                    with pytest.raises(core.NoTriangulationError):
                        core.polygon_tin(polygon, k=k, objective=objective, smallest=False)
                    continue
                tin = core.polygon_tin(polygon, k=k, objective=objective)
                po.check_polygon_triangulation(polygon.xy, polygon.boundary, tin.triangles, k)
                mine = _coupled_measures(polygon.xy, polygon.z, tin.triangles)[objective]
                assert mine == _coupled_measures(xy, _height(xy), theirs)[objective], \
                    (trial, k, objective)
                checked += 1
    assert checked > 100


def test_coupled_objectives_on_point_sets_match_enumeration():
    # orderktin objectives 5-7: one integer program over all the order-k triangles, against
    # every order-k triangulation of small point sets (random, with a cocircular square).
    from orderk_oracle import enumerate_triangulations
    rng = np.random.default_rng(31)
    checked = 0
    for trial in range(14):
        xy = rng.random((7 + trial % 3, 2))
        if trial % 4 == 0:
            xy[:4] = [[0, 0], [1, 0], [1, 1], [0, 1]]
        z = _height(xy)
        for k in (0, 1, 2, 4):
            all_t = [np.asarray(t) for t in enumerate_triangulations(xy, k)]
            for objective in (5, 6, 7):
                best = min(_coupled_measures(xy, z, t)[objective] for t in all_t)
                tin = core.orderk(xy, z, k=k, objective=objective)
                assert tin.report.optimal and tin.report.exact_fallback_faces == 1
                assert oracle.brute_force_orders(xy, tin.triangles).max() <= k
                mine = _coupled_measures(tin.xy, tin.z, tin.triangles)[objective]
                assert mine == best, (trial, k, objective)
                assert tin.report.value == pytest.approx(float(abs(best)), rel=1e-12)
                checked += 1
    assert checked == 14 * 4 * 3


def test_a_boundary_edge_without_triangles_is_no_triangulation():
    # The inner edge of an L with a point just below it: every triangle on that edge has a huge
    # circle reaching into the other arm, so at K = 0 the edge has no triangle (the subdivision
    # stops early; reading its arrays then crashed the binding).
    outer = [(0, 0), (60, 0), (60, 25), (25, 25), (25, 60), (0, 60)]
    inner = [(42.953902485981565, 24.58810548383609), (16.615440803585795, 45.50418381358572),
             (8.442454973181572, 53.28509033573784)]
    polygon = core.prepare_polygon(outer, [], inner, [1.0, 2.0, 3.0])
    with pytest.raises(core.NoTriangulationError) as info:
        core.polygon_tin(polygon, k=0)
    assert info.value.smallest_k == po.smallest_order(outer, [], np.array(inner))


def test_area_ratio_with_equal_areas_matches_enumeration():
    # Lattice polygons: many adjacent triangles have equal areas, so ratios tie at 1 and the
    # larger area of a pair must be decided exactly (not by the order of the doubles).
    for outer in ([(0, 0), (2, 0), (3, 1), (3, 3), (2, 4), (0, 4), (-1, 3), (-1, 1)],
                  [(0, 0), (1, 0), (2, 0), (3, 1), (2, 2), (1, 2), (0, 2), (-1, 1)]):
        xy, _, _ = po.polygon_points(outer)
        z = np.arange(len(xy), dtype=float)
        polygon = core.prepare_polygon(outer, vertex_z=z)
        for k in (0, 2, 5):
            all_t = list(po.enumerate_polygon_triangulations(outer, [], [], k))
            least = min(_exact_pair_measures(xy, z, t)[1] for t in all_t)
            tin = core.polygon_tin(polygon, k=k, objective=6)
            assert _exact_pair_measures(polygon.xy, polygon.z, tin.triangles)[1] == least


def test_bottleneck_faces_have_no_tiling_of_lower_rank():
    # HiGHS called a min-max optimum of rank 74 proven on this face, where a tiling of rank 73
    # exists (smallest largest area, K = 4): the face's integer program checks for lower ranks.
    outer = [[-0.5616335521900289, 0.5903809235108458], [-0.6820108049317662, -0.016473687995600284],
             [0.01699731980865049, -0.8206652542918501], [0.72680315153165, 0.08432010916050516],
             [0.4514834770018901, 0.5039511762264708]]
    inner = [[-0.4255645914925965, -0.2811682891294264], [0.22251526012003975, -0.14989517256110063],
             [-0.26709876451857745, -0.0187370070032562], [0.6083821963050703, -0.010806082012885798],
             [-0.09506302013058465, 0.07571482974600408], [0.2859727043349163, 0.2510512679783258],
             [-0.2305738414075016, -0.012461876447805276], [-0.5489350125393704, 0.14413895466177795],
             [0.11297702483252137, 0.480381491196204]]
    p = core.prepare_polygon(outer, [], inner)
    expected, _ = po.enumerate_polygon_optimum(p.xy[:5], [], p.xy[5:], p.z, 4, "max_area",
                                               max_n=14)
    tin = core.polygon_tin(p, k=4, objective=3, smallest=False)
    assert tin.optimal and tin.report.value == expected


def test_sliver_angles_do_not_fail_the_value_check():
    # Points of a 0.05 grid are nearly collinear in binary: smallest angles of about 1e-15
    # degrees, whose two floating-point computations differ by their rounding.
    outer = [[-0.2, -0.9], [-0.1, -0.8], [0.8, -0.6], [0.4, 0.3], [-0.1, 0.6]]
    holes = [[[-0.05, 0.15], [0.1, 0.05], [0.25, 0.2], [0.0, 0.3], [0.0, 0.25]]]
    inner = [[-0.15, -0.75], [-0.1, -0.65], [-0.1, -0.05], [-0.0, -0.65], [0.25, -0.45],
             [0.3, 0.0], [0.35, -0.7], [0.35, -0.35], [0.5, -0.65]]
    p = core.prepare_polygon(outer, holes, inner)
    for k in (1, 2):
        tin = core.polygon_tin(p, k=k, objective=2, smallest=False)
        assert tin.optimal and 0 <= tin.report.value < 1e-9
