"""The order-k optimizer (optimal_tin.core.orderk) against the independent oracle.

Every instance: the output is a triangulation of the points (exact check), every triangle has
order <= k (brute force), the reported value equals the value recomputed by the oracle from the
output, and it equals the oracle's optimum (integer program over all admissible triangles, or
exhaustive enumeration for n <= 9).
"""
import math

import numpy as np
import pytest

import oracle
import orderk_oracle as ko
from optimal_tin.core import CanceledError, InputError, _native
from optimal_tin.core import delaunay as core_delaunay
from optimal_tin.core.order_k import OBJECTIVE_LENGTH, OBJECTIVE_MINIMA, orderk

CASES = (("minima", False), ("minima", True), ("length", False))
OBJECTIVE = {"minima": OBJECTIVE_MINIMA, "length": OBJECTIVE_LENGTH}


def _instances():
    """(name, xy, z) of many kinds; deterministic."""
    rng = np.random.default_rng(20261212)
    out = []
    for i in range(10):
        xy = ko.random_points(rng, int(rng.integers(8, 60)))
        out.append((f"random{i}", xy, rng.integers(0, 6, len(xy)).astype(float)))
    for i in range(8):
        xy = ko.grid_points(int(rng.integers(3, 8)), int(rng.integers(3, 7)),
                            holes=int(rng.integers(0, 4)), rng=rng)
        out.append((f"grid{i}", xy, rng.integers(0, 4, len(xy)).astype(float)))
    for i in range(6):
        xy = ko.cocircular_points(12, centre=bool(i % 2), extra=int(rng.integers(0, 10)), rng=rng)
        out.append((f"circle{i}", xy, rng.random(len(xy))))
    for i in range(6):
        xy = ko.clustered_points(rng, int(rng.integers(15, 60)))
        out.append((f"clustered{i}", xy, rng.integers(0, 8, len(xy)).astype(float)))
    for name in ko.terrain_datasets():
        for i in range(2):
            xy, z = ko.terrain_window(name, int(rng.integers(20, 60)), rng)
            out.append((f"{name}{i}", xy, z))
    return out


INSTANCES = _instances()


def _check(xy, z, k, objective, hull, tin, reference):
    oracle.check_triangulation(xy, tin.triangles, require_delaunay=False)
    assert max(oracle.brute_force_orders(xy, tin.triangles)) <= k
    recomputed = ko.objective_value(xy, z, tin.triangles, objective, hull_minima=hull)
    if objective == "minima":
        assert tin.report.value == recomputed == reference
    else:
        assert math.isclose(tin.report.value, recomputed, rel_tol=1e-12)
        assert math.isclose(tin.report.value, reference, rel_tol=1e-9)
    assert tin.optimal


@pytest.mark.parametrize("name,xy,z", INSTANCES, ids=[i[0] for i in INSTANCES])
def test_matches_integer_program_oracle(name, xy, z):
    for k in range(6):
        for objective, hull in CASES:
            tin = orderk(xy, z, k=k, objective=OBJECTIVE[objective], hull_minima=hull)
            reference, _ = ko.ilp_optimum(xy, z, k, objective, hull_minima=hull)
            _check(xy, z, k, objective, hull, tin, reference)


def test_matches_enumeration_of_all_triangulations():
    rng = np.random.default_rng(9)
    for trial in range(40):
        kind = trial % 3
        if kind == 0:
            xy = ko.random_points(rng, int(rng.integers(4, 10)))
        elif kind == 1:
            xy = ko.grid_points(3, 3, holes=int(rng.integers(0, 2)), rng=rng)
        else:
            xy = ko.cocircular_points(8, centre=bool(trial % 2), rng=rng)[:9]
        z = rng.integers(0, 3, len(xy)).astype(float)
        for k in range(4):
            for objective, hull in CASES:
                tin = orderk(xy, z, k=k, objective=OBJECTIVE[objective], hull_minima=hull)
                reference, _ = ko.enumerate_optimum(xy, z, k, objective, hull_minima=hull)
                _check(xy, z, k, objective, hull, tin, reference)


def test_candidate_triangles_are_exact_and_complete():
    """The native enumeration: exact orders, only admissible triangles, and every triangle of an
    optimal triangulation among them, on degenerate and generic inputs."""
    for name, xy, z in INSTANCES[::2]:
        for k in (0, 2, 5):
            s = _native.orderk_structure(np.asarray(xy, float), k)
            found = {tuple(sorted(t)): o for t, o in
                     zip(s["candidate_triangles"].tolist(), s["candidate_orders"].tolist())}
            tris, orders = ko.admissible_triangles(xy, k)
            admissible = {tuple(sorted(t)): o for t, o in zip(tris.tolist(), orders.tolist())}
            assert all(admissible.get(t) == o for t, o in found.items()), name
            for objective in ("minima", "length"):
                _, best = ko.ilp_optimum(xy, z, k, objective)
                assert {tuple(sorted(t)) for t in np.asarray(best).tolist()} <= set(found), name


def test_order_one_regions_are_triangles_or_quadrilaterals():
    """Gudmundsson et al.: for k = 1 the fixed edges leave only triangles and quadrilaterals."""
    rng = np.random.default_rng(5)
    s = _native.orderk_structure(rng.random((3000, 2)), 1)
    assert s["region_triangles"].max() == 2
    assert s["region_components"].max() == 0


def test_k0_is_the_best_delaunay_triangulation():
    rng = np.random.default_rng(11)
    xy = rng.random((200, 2))
    z = rng.random(200)
    tin = orderk(xy, z, k=0)
    dt = {tuple(sorted(t)) for t in _native.delaunay(xy)[0].tolist()}
    assert {tuple(sorted(t)) for t in tin.triangles.tolist()} == dt
    # Degenerate: a grid, where every cell has two Delaunay diagonals.
    xy = ko.grid_points(6, 5)
    z = rng.integers(0, 3, len(xy)).astype(float)
    tin = orderk(xy, z, k=0)
    assert max(oracle.brute_force_orders(xy, tin.triangles)) == 0
    assert tin.report.value == ko.ilp_optimum(xy, z, 0, "minima")[0]


def test_components_inside_go_to_the_integer_program():
    """12 cocircular points with their centre, k = 1: no edge is fixed but the hull, so the
    centre is a component inside the 12-gon and the face goes to the integer program."""
    xy = ko.cocircular_points(12, centre=True)
    z = np.arange(len(xy), dtype=float)[::-1].copy()
    for objective in ("minima", "length"):
        tin = orderk(xy, z, k=1, objective=OBJECTIVE[objective])
        assert tin.report.exact_fallback_faces == 1
        assert tin.report.max_polygon_components == 1
        reference, _ = ko.ilp_optimum(xy, z, 1, objective)
        _check(xy, z, 1, objective, False, tin, reference)


def test_reports_delaunay_minima_and_never_worse():
    rng = np.random.default_rng(2)
    xy = rng.random((400, 2))
    z = np.sin(6 * xy[:, 0]) + np.cos(5 * xy[:, 1]) + 0.3 * rng.random(400)
    previous = None
    for k in range(0, 5):
        tin = orderk(xy, z, k=k)
        r = tin.report
        assert r.value <= r.delaunay_value
        assert r.delaunay_value == tin.delaunay_local_min.sum()
        assert r.value == tin.local_min.sum()
        if previous is not None:
            assert r.value <= previous  # order-(k-1) triangulations are order-k
        previous = r.value
        assert r.num_polygons >= 1 and r.max_polygon_triangles >= 1


def test_bad_parameters_and_cancel():
    xy = np.random.default_rng(0).random((50, 2))
    with pytest.raises(InputError):
        orderk(xy, np.zeros(50), k=-1)
    with pytest.raises(InputError):
        orderk(xy, np.zeros(50), objective=8)
    with pytest.raises(InputError):
        orderk(xy, np.zeros(50), time_limit=0)
    big = np.random.default_rng(1).random((200000, 2))
    with pytest.raises(CanceledError):
        orderk(big, np.zeros(len(big)), k=3, is_canceled=lambda: True)
    with pytest.raises(CanceledError):  # the coupled objectives: before the integer program
        orderk(big, np.zeros(len(big)), k=3, objective=7, is_canceled=lambda: True)


def test_an_unfinished_integer_program_never_beats_the_fallback_down(monkeypatch):
    """An integer program stopped at TIME_LIMIT keeps its incumbent only when that is no worse
    than the fallback (here HiGHS is made to stop with the longest tiling)."""
    import scipy.optimize
    import optimal_tin.core.face_ilp as face_ilp_module
    real_milp = scipy.optimize.milp

    def stopped_at_the_worst(c, **kwargs):
        res = real_milp(-np.asarray(c), **kwargs)
        res.status = 1  # as if stopped at the time limit
        return res

    monkeypatch.setattr(face_ilp_module, "milp", stopped_at_the_worst)
    rng = np.random.default_rng(1)
    xy = ko.grid_points(6, 6, holes=2, rng=rng)
    xy = xy + rng.uniform(-0.05, 0.05, xy.shape)  # no ties: the longest tiling is longer
    notes = []
    tin = orderk(xy, np.zeros(len(xy)), k=4, objective=OBJECTIVE_LENGTH, log=notes.append)
    assert tin.report.exact_fallback_faces >= 1 and not tin.optimal
    assert tin.report.value <= tin.report.delaunay_value
    assert any("kept its Delaunay triangles" in n for n in notes)


def test_subnormal_coordinates_through_the_integer_program():
    # A circle with its centre at K = 1 leaves a face to the integer program; scaled to 1e-310
    # its lengths are subnormal, and the program's scaling must stay finite.
    xy = ko.cocircular_points(12, centre=True)
    z = np.arange(len(xy), dtype=float)
    unit = orderk(xy, z, k=1, objective=OBJECTIVE_LENGTH)
    tiny = orderk(xy * 1e-310, z, k=1, objective=OBJECTIVE_LENGTH)
    assert unit.report.exact_fallback_faces >= 1 and tiny.optimal
    assert tiny.report.value == pytest.approx(unit.report.value * 1e-310, rel=1e-9)


def test_parameters_are_checked():
    xy, z = [[0, 0], [1, 0], [1, 1], [0, 1], [0.3, 0.6]], np.arange(5.0)
    for bad in (dict(k=2.7), dict(k=-1), dict(k="2"), dict(objective=1.5), dict(objective=8),
                dict(objective=True), dict(time_limit=float("nan")), dict(time_limit=0),
                dict(time_limit=float("inf"))):
        with pytest.raises(InputError):
            orderk(xy, z, **bad)
    # Whole numbers of any type are taken; K beyond n - 3 is the same as n - 3.
    assert orderk(xy, z, objective=1.0, k=np.int64(2)).report.value == \
        orderk(xy, z, objective=1, k=2).report.value
    big = orderk(xy, z, k=10 ** 9)
    assert big.report.k == 10 ** 9 and big.report.value == orderk(xy, z, k=2).report.value


def test_faces_not_solved_exactly_keep_a_valid_tin_and_say_so(monkeypatch):
    """A face too large for the integer program (here: any face) or out of time keeps the flip
    heuristic's triangles (minima) or its Delaunay triangles (length); OPTIMAL is then false
    unless the heuristic leaves no counted minimum in the face (0 is a lower bound)."""
    import optimal_tin.core.order_k as orderk_module
    rng = np.random.default_rng(1)
    xy = ko.grid_points(6, 6, holes=2, rng=rng)  # found by search: the heuristic keeps a pit
    z = rng.integers(0, 4, len(xy)).astype(float)
    notes = []
    monkeypatch.setattr(orderk_module, "MAX_INTEGER_PROGRAM_TRIANGLES", 0)
    for objective in ("minima", "length"):
        tin = orderk(xy, z, k=4, objective=OBJECTIVE[objective], log=notes.append)
        assert tin.report.exact_fallback_faces >= 1 and not tin.optimal
        oracle.check_triangulation(xy, tin.triangles, require_delaunay=False)
        assert max(oracle.brute_force_orders(xy, tin.triangles)) <= 4
        reference, _ = ko.ilp_optimum(xy, z, 4, objective)
        assert tin.report.value >= reference - 1e-9
        assert tin.report.value <= tin.report.delaunay_value + 1e-9
    assert any("more than the integer program takes" in n for n in notes)
    monkeypatch.undo()
    tin = orderk(xy, z, k=4, objective=OBJECTIVE_LENGTH, time_limit=1e-9, log=notes.append)
    assert not tin.optimal and any("TIME_LIMIT used up" in n for n in notes)
    oracle.check_triangulation(xy, tin.triangles, require_delaunay=False)


def test_a_face_the_heuristic_clears_needs_no_integer_program(monkeypatch):
    import optimal_tin.core.order_k as orderk_module
    xy = ko.cocircular_points(12, centre=True)  # k = 1: one face with the centre inside
    z = np.random.default_rng(5).random(len(xy))
    monkeypatch.setattr(orderk_module, "MAX_INTEGER_PROGRAM_TRIANGLES", 0)
    notes = []
    tin = orderk(xy, z, k=1, log=notes.append)
    assert tin.optimal and tin.report.exact_fallback_faces == 1
    assert any("0 is a lower bound" in n for n in notes)
    assert tin.report.value == ko.ilp_optimum(xy, z, 1, "minima")[0]


def _face_minima_from_share(rank, face, triangles):
    """A face's counted minima from its own triangles: tokens no non-fixed edge of them joins
    to a lower vertex (the definition, for the check below)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    fixed = {tuple(sorted(e)) for e in face["fixed_sides"].tolist()}
    lowered = set()
    for a, b, c in t.tolist():
        for x, y in ((a, b), (b, c), (c, a)):
            if tuple(sorted((x, y))) not in fixed:
                lowered.add(x if rank[x] > rank[y] else y)
    return sum(1 for v in set(face["tokens"].tolist()) if v not in lowered)


@pytest.mark.parametrize("hull_minima", [False, True])
def test_fallback_value_counts_each_face_from_the_heuristic_tin(hull_minima):
    # The fallback's per-face count reads the heuristic TIN's minima at the face's tokens; it
    # must equal the count from the face's own share of the heuristic triangles.
    import optimal_tin.core.order_k as orderk_module
    from optimal_tin.core import _native
    rng = np.random.default_rng(12)
    faces_seen = 0
    for trial in range(6):
        xy = rng.random((1500, 2))
        z = np.round(rng.random(1500) * (3 if trial % 2 else 1000))
        rank = orderk_module.vertex_rank(z)
        k = 3 + trial % 3
        result = _native.orderk(xy, rank, k, 0, hull_minima)
        fallback = orderk_module._Fallback(xy, rank, k, 0, hull_minima, result)
        for face in result["hard_faces"]:
            share, _ = fallback.triangles(face)
            assert fallback.value(face) == _face_minima_from_share(rank, face, share)
            faces_seen += 1
    assert faces_seen > 20


def test_vertex_rank_is_the_height_then_index_order():
    # "Lower" is (z, index): equal heights (0.0 and -0.0 are equal) go by input order.
    from optimal_tin.core.order_k import vertex_rank
    rng = np.random.default_rng(12)
    z = rng.integers(0, 5, 400).astype(np.float64)
    z[rng.random(400) < 0.2] = -0.0
    rank = vertex_rank(z)
    by_definition = sorted(range(len(z)), key=lambda i: (z[i], i))
    assert rank.tolist() == np.argsort(by_definition).tolist()


def test_flip_heuristic_seeds():
    from optimal_tin.core import _native
    from optimal_tin.core.order_k import vertex_rank
    rng = np.random.default_rng(4)
    xy, z = rng.random((800, 2)), rng.random(800)
    rank = vertex_rank(z)
    tri, he = _native.delaunay(xy)
    everywhere, _ = _native.flip_minima_heuristic(xy, rank, tri, he, 2, False)
    seeded, _ = _native.flip_minima_heuristic(xy, rank, tri, he, 2, False,
                                              seeds=np.arange(800, dtype=np.int32))
    assert np.array_equal(seeded, everywhere)
    nowhere, _ = _native.flip_minima_heuristic(xy, rank, tri, he, 2, False,
                                               seeds=np.zeros(0, np.int32))
    assert np.array_equal(nowhere, tri)
    with pytest.raises(ValueError, match="seed out of range"):
        _native.flip_minima_heuristic(xy, rank, tri, he, 2, False, seeds=np.array([800]))


def test_flip_heuristic_unchecked_delaunay_input():
    # check_dt=False (orderk's own Delaunay TIN) gives the same result; it still refuses what
    # would read out of bounds, and the default still refuses a TIN that is not Delaunay.
    from optimal_tin.core import _native
    from optimal_tin.core.order_k import vertex_rank
    rng = np.random.default_rng(6)
    xy, z = rng.random((600, 2)), rng.random(600)
    rank = vertex_rank(z)
    tri, he = _native.delaunay(xy)
    checked = _native.flip_minima_heuristic(xy, rank, tri, he, 3, False)
    unchecked = _native.flip_minima_heuristic(xy, rank, tri, he, 3, False, check_dt=False)
    assert all(np.array_equal(a, b) for a, b in zip(checked, unchecked))
    bad = tri.copy()
    bad[0, 0] = 600
    with pytest.raises(ValueError, match="out of range"):
        _native.flip_minima_heuristic(xy, rank, bad, he, 3, False, check_dt=False)
    bad_he = he.copy()
    bad_he[np.flatnonzero(he >= 0)[0]] = 3 * len(tri)
    with pytest.raises(ValueError, match="out of range"):
        _native.flip_minima_heuristic(xy, rank, tri, bad_he, 3, False, check_dt=False)
    flipped = tri[:, [0, 2, 1]].copy()
    with pytest.raises(ValueError):
        _native.flip_minima_heuristic(xy, rank, flipped, he, 3, False)


def test_coupled_objective_too_large_keeps_the_delaunay_tin_and_says_so(monkeypatch):
    import optimal_tin.core.order_k as orderk_module
    monkeypatch.setattr(orderk_module, "MAX_INTEGER_PROGRAM_TRIANGLES", 10)
    rng = np.random.default_rng(3)
    xy, z = rng.random((200, 2)), rng.random(200)
    notes = []
    tin = orderk(xy, z, k=2, objective=7, log=notes.append)
    assert not tin.report.optimal and not tin.optimal
    assert "more than the integer program takes" in tin.report.faces[0]["message"]
    assert any("kept the Delaunay TIN" in n for n in notes)
    assert sorted(map(sorted, tin.triangles.tolist())) == \
        sorted(map(sorted, core_delaunay(xy, z).triangles.tolist()))
    assert tin.report.value == tin.report.delaunay_value
