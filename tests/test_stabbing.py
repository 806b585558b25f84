"""Minimum stabbing number (optimal_tin.core.minstabbing) against the independent oracle.

Every instance: the output is a triangulation of the points (exact check), the reported
stabbing number equals the oracle's count on the output, it is never below the proven lower
bound, and the exact method equals the oracle's minimum (edge-based integer program, or
enumeration of all triangulations for n <= 9, also with order-k restrictions).
"""
import numpy as np
import pytest

import oracle
import orderk_oracle as ko
import stabbing_oracle as so
from optimal_tin import core
from optimal_tin.core import CanceledError, InputError, _native
from optimal_tin.core.measures import stab_loads, stabbing_number


def _points(xy, z=None):
    return core.prepare_points(xy, np.zeros(len(xy)) if z is None else z)


def _small_instances(rng, count, n_range):
    out = []
    for i in range(count):
        kind = i % 5
        n = int(rng.integers(*n_range))
        if kind == 0:
            xy = ko.random_points(rng, n)
        elif kind == 1:
            xy = ko.grid_points(int(rng.integers(2, 5)), int(rng.integers(2, 5)),
                                holes=int(rng.integers(0, 2)), rng=rng)
        elif kind == 2:
            xy = ko.clustered_points(rng, n)
        elif kind == 3:  # many equal coordinates: a coarse integer lattice sample
            while True:
                xy = np.unique(rng.integers(0, 4, size=(n, 2)).astype(float), axis=0)
                if len(xy) >= 4 and ko._spans_area(xy):
                    break
        else:
            xy = ko.cocircular_points(int(rng.integers(4, 9)), centre=bool(i % 2), rng=rng)
        out.append(xy)
    return out


def _check_output(xy, tin):
    oracle.check_triangulation(xy, tin.triangles, require_delaunay=False)
    r = tin.report
    assert r.stabbing_number == so.stabbing_number(xy, tin.triangles) == tin.stabbing_number
    assert r.stabbing_number >= r.lower_bound >= r.bridge_bound
    assert tin.optimal == r.optimal == (r.stabbing_number == r.lower_bound)
    assert tin.summary()["STABBING_NUMBER"] == r.stabbing_number


# -- measures and bounds -------------------------------------------------------------------------

def test_stab_loads_match_oracle_counts():
    rng = np.random.default_rng(1)
    for xy in _small_instances(rng, 30, (5, 30)):
        tin = core.delaunay(_points(xy))
        loads = stab_loads(xy, tin.edges)
        counts = so.stab_counts(xy, tin.triangles)
        assert list(loads[0][1]) + list(loads[1][1]) == counts
        assert stabbing_number(loads) == max(counts)


def test_bridge_bound_equals_its_definition():
    rng = np.random.default_rng(2)
    instances = _small_instances(rng, 60, (4, 25))
    instances += [ko.grid_points(m, m) for m in (2, 3, 5)] + [ko.grid_points(6, 2)]
    for xy in instances:
        vertical, horizontal = _native.bridge_bounds(xy)
        assert max(vertical.max(), horizontal.max()) == so.bridge_bound_bruteforce(xy), xy.tolist()


def test_grid_bridge_bound_is_tight():
    # m x m grid: a vertical line between two columns meets m horizontal edges and at least
    # m - 1 diagonals; the bound 2m - 1 is reached.
    for m in (3, 4, 6):
        xy = ko.grid_points(m, m)
        tin = core.minstabbing(_points(xy), method=core.METHOD_HEURISTIC)
        assert tin.report.bridge_bound == 2 * m - 1
        assert tin.report.stabbing_number == 2 * m - 1 and tin.optimal


# -- exact method against the oracle ------------------------------------------------------------

def test_exact_equals_edge_program():
    rng = np.random.default_rng(3)
    for xy in _small_instances(rng, 25, (6, 15)):
        tin = core.minstabbing(_points(xy), method=core.METHOD_EXACT)
        _check_output(xy, tin)
        value, _ = so.edge_ilp_minimum(xy)
        assert tin.report.stabbing_number == value, xy.tolist()
        assert tin.optimal and tin.report.lower_bound == value


def test_exact_on_terrain_windows():
    rng = np.random.default_rng(4)
    for name in ko.terrain_datasets():
        xy, z = ko.terrain_window(name, int(rng.integers(10, 16)), rng)
        tin = core.minstabbing(_points(xy, z), method=core.METHOD_EXACT)
        _check_output(xy, tin)
        assert tin.report.stabbing_number == so.edge_ilp_minimum(xy)[0]


@pytest.mark.parametrize("k", [-1, 0, 1, 2])
def test_exact_equals_enumeration(k):
    rng = np.random.default_rng(10 + k)
    for xy in _small_instances(rng, 20, (4, 10)):
        if len(xy) > 9:
            continue
        tin = core.minstabbing(_points(xy), method=core.METHOD_EXACT, k=k)
        _check_output(xy, tin)
        if k >= 0:
            assert max(oracle.brute_force_orders(xy, tin.triangles)) <= k
        assert tin.report.stabbing_number == so.enumerate_minimum(xy, k), (k, xy.tolist())
        assert tin.optimal


# -- heuristic --------------------------------------------------------------------------------

@pytest.mark.parametrize("k", [-1, 1, 3])
def test_heuristic_is_valid_and_above_the_bound(k):
    rng = np.random.default_rng(20 + k)
    for xy in _small_instances(rng, 15, (20, 120)):
        tin = core.minstabbing(_points(xy), method=core.METHOD_HEURISTIC, k=k)
        _check_output(xy, tin)
        if k >= 0:
            assert max(oracle.brute_force_orders(xy, tin.triangles)) <= k
        assert tin.report.stabbing_number <= tin.report.delaunay_stabbing_number


def test_heuristic_never_below_exact():
    rng = np.random.default_rng(30)
    for xy in _small_instances(rng, 10, (8, 14)):
        exact = core.minstabbing(_points(xy), method=core.METHOD_EXACT).report.stabbing_number
        heuristic = core.minstabbing(_points(xy), method=core.METHOD_HEURISTIC)
        assert heuristic.report.stabbing_number >= exact
        if heuristic.optimal:
            assert heuristic.report.stabbing_number == exact


def test_max_stabs_are_the_maximum_lines():
    rng = np.random.default_rng(5)
    xy = ko.random_points(rng, 80)
    tin = core.minstabbing(_points(xy), method=core.METHOD_HEURISTIC)
    stabs = tin.report.max_stabs
    assert stabs and all(c == tin.report.stabbing_number for _, _, c, _ in stabs)
    for axis, position, crossings, _ in stabs:
        a = 0 if axis == "vertical" else 1
        assert not np.any(xy[:, a] == position)
        e = tin.edges
        side = xy[e, a] < position
        assert int(np.count_nonzero(side[:, 0] != side[:, 1])) == crossings


# -- contract -----------------------------------------------------------------------------------

def test_bad_parameters_are_refused():
    pts = _points(ko.random_points(np.random.default_rng(6), 10))
    with pytest.raises(InputError):
        core.minstabbing(pts, method=7)
    with pytest.raises(InputError):
        core.minstabbing(pts, k=-2)
    with pytest.raises(InputError):
        core.minstabbing(pts, time_limit=0)


def test_cancel_stops_the_run():
    pts = _points(ko.random_points(np.random.default_rng(7), 2000))
    with pytest.raises(CanceledError):
        core.minstabbing(pts, method=core.METHOD_HEURISTIC, is_canceled=lambda: True)


def test_progress_reaches_one_and_is_monotone():
    seen = []
    pts = _points(ko.random_points(np.random.default_rng(8), 300))
    core.minstabbing(pts, method=core.METHOD_HEURISTIC, progress=seen.append)
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= a <= b <= 1.0 for a, b in zip(seen, seen[1:]))


def test_degenerate_input_errors():
    with pytest.raises(core.CollinearPointsError):
        core.minstabbing(_points(np.array([[0.0, 0], [1, 1], [2, 2], [3, 3]])))
    xy = np.array([[0.0, 0], [1, 0], [0, 1], [0, 1]])
    with pytest.raises(core.DuplicatePointsError):
        core.minstabbing(_points(xy))


def test_exact_above_its_size_limit_keeps_the_heuristic_and_says_so():
    from optimal_tin.core import stabbing
    xy = ko.random_points(np.random.default_rng(9), stabbing.EXACT_MAX_POINTS + 1)
    messages = []
    tin = core.minstabbing(_points(xy), method=core.METHOD_EXACT, log=messages.append)
    assert any("skipped" in m for m in messages)
    assert tin.report.method == "exact" and tin.report.stabbing_number >= tin.report.lower_bound
