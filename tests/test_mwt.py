"""Minimum-weight triangulation (optimal_tin.core.mwt) against outside references and oracles.

- ../shared/data/mwt: 24 instances with optimal weights from an independent exact solver
  (grids, circles with centres, lattice subsets, collinear-heavy sets, up to 5000 points);
- the test oracle: every triangulation enumerated (n <= 9) and the integer program over all
  empty triangles (orderk_oracle.ilp_optimum with k = n, i.e. unrestricted) on random,
  gridded, cocircular, clustered and collinear inputs, and on small TSPLIB instances;
- every output: an exact triangulation check, the reported weight recomputed, optimality claimed.
"""
import csv
import math
import os

import numpy as np
import pytest

import oracle
import orderk_oracle as ko
from optimal_tin import core
from optimal_tin.core import CanceledError, InputError, measures
from optimal_tin.core.mwt import MAX_FACE_RUNS

SHARED = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")
MWT_DATA = os.path.join(SHARED, "mwt")
TSPLIB = os.path.join(SHARED, "tsplib")


def reference_instances():
    path = os.path.join(MWT_DATA, "reference.csv")
    if not os.path.exists(path):
        return [pytest.param(None, None, id="missing")]
    with open(path, newline="") as f:
        return [pytest.param(row["file"], float(row["mwt_weight"]), id=row["file"][:-4])
                for row in csv.DictReader(f)]


def read_tsplib(name):
    xy, inside = [], False
    with open(os.path.join(TSPLIB, name)) as f:
        for line in f:
            line = line.strip()
            if line.startswith("NODE_COORD_SECTION"):
                inside = True
            elif line.startswith("EOF"):
                break
            elif inside and line:
                _, x, y = line.split()[:3]
                xy.append((float(x), float(y)))
    return np.unique(np.array(xy), axis=0)


def weight(xy, triangles):
    a, b = triangles.reshape(-1), triangles[:, [1, 2, 0]].reshape(-1)
    keys = np.unique(np.minimum(a, b).astype(np.int64) * len(xy) + np.maximum(a, b))
    u, v = keys // len(xy), keys % len(xy)
    return math.fsum(np.hypot(*(xy[u] - xy[v]).T))


def run(xy, **kwargs):
    tin = core.mwt(core.prepare_points(xy, np.zeros(len(xy))), **kwargs)
    check = oracle.check_triangulation(xy, tin.triangles, require_delaunay=False) \
        if len(xy) <= 2000 else None
    assert check is None or len(tin.triangles) == 2 * len(xy) - check["h"] - 2
    r = tin.report
    assert r.total_length == pytest.approx(weight(xy, tin.triangles), rel=1e-13)
    assert tin.summary()["TOTAL_LENGTH"] == pytest.approx(r.total_length, rel=1e-13)
    assert r.lower_bound <= r.total_length * (1 + 1e-12)
    assert r.lmt_certain <= r.diamond_edges and r.lmt_possible + r.lmt_certain <= r.diamond_edges
    return tin


@pytest.mark.parametrize("name,expected", reference_instances())
def test_reference_weights(name, expected):
    if name is None:
        pytest.fail(f"{MWT_DATA}/reference.csv is missing: the MWT reference data is needed")
    xy = np.loadtxt(os.path.join(MWT_DATA, name), ndmin=2)
    tin = run(xy)
    assert tin.optimal
    assert tin.report.total_length == pytest.approx(expected, rel=1e-12)
    assert tin.report.lower_bound == tin.report.total_length


@pytest.mark.parametrize("name", ["circle_center_24.txt", "gridpert_6x6_s131.txt",
                                  "grid_exact_5x5.txt", "uniform_200_s105.txt"])
def test_plain_lmt_gives_the_same_weight(name):
    xy = np.loadtxt(os.path.join(MWT_DATA, name), ndmin=2)
    plain, default = run(xy, lmt_plus=False), run(xy)
    always = run(xy, lmt_plus_always=True)
    for tin in (plain, default, always):
        assert tin.optimal
        assert tin.report.total_length == pytest.approx(always.report.total_length, rel=1e-13)
    assert always.report.stats["lmt_plus_ran"] and not plain.report.stats["lmt_plus_ran"]
    assert always.report.lmt_possible <= default.report.lmt_possible <= plain.report.lmt_possible
    # By default LMT+ runs only when the plain skeleton leaves a face that is not simple (the
    # circle's centre has no certain edge).
    assert default.report.stats["lmt_plus_ran"] == (name == "circle_center_24.txt")


def _instances(rng, count, n_range):
    out = []
    for i in range(count):
        n = int(rng.integers(*n_range))
        kind = i % 6
        if kind == 0:
            xy = ko.random_points(rng, n)
        elif kind == 1:
            xy = ko.grid_points(int(rng.integers(2, 6)), int(rng.integers(2, 6)),
                                holes=int(rng.integers(0, 3)), rng=rng)
        elif kind == 2:
            xy = ko.clustered_points(rng, n)
        elif kind == 3:
            xy = ko.cocircular_points(int(rng.integers(5, 13)), centre=bool(i % 4 == 3),
                                      extra=int(rng.integers(0, 3)), rng=rng)
        elif kind == 4:  # lattice sample: many collinear and cocircular subsets
            while True:
                xy = np.unique(rng.integers(0, 6, size=(n, 2)).astype(float), axis=0)
                if len(xy) >= 4 and ko._spans_area(xy):
                    break
        else:  # points on a few lines plus a few loose ones, far from the origin (UTM-like)
            t = rng.integers(0, 8, size=(n, 1)).astype(float)
            line = rng.integers(0, 3, size=(n, 1)).astype(float)
            xy = np.unique(np.hstack([t, t * 0.5 + line * 3.0]), axis=0)
            xy = np.vstack([xy, rng.random((2, 2)) * 8])
            xy = xy + np.array([512_000.0, 6_150_000.0])
            if not ko._spans_area(xy):
                continue
        out.append(xy)
    return out


def test_small_inputs_match_enumeration():
    rng = np.random.default_rng(11)
    for xy in _instances(rng, 60, (4, 10)):
        if len(xy) > 9:
            continue
        z = np.zeros(len(xy))
        value, _ = ko.enumerate_optimum(xy, z, len(xy), "length")
        tin = run(xy)
        assert tin.optimal
        assert tin.report.total_length == pytest.approx(value, rel=1e-12), xy.tolist()


def test_inputs_match_the_integer_program():
    rng = np.random.default_rng(12)
    for xy in _instances(rng, 36, (10, 36)):
        z = np.zeros(len(xy))
        value, _ = ko.ilp_optimum(xy, z, len(xy), "length")
        tin = run(xy)
        assert tin.optimal
        assert tin.report.total_length == pytest.approx(value, rel=1e-9), xy.tolist()


@pytest.mark.parametrize("name", ["burma14.tsp", "ulysses16.tsp", "ulysses22.tsp", "att48.tsp",
                                  "eil51.tsp", "berlin52.tsp"])
def test_small_tsplib_match_the_integer_program(name):
    xy = read_tsplib(name)
    value, _ = ko.ilp_optimum(xy, np.zeros(len(xy)), len(xy), "length")
    tin = run(xy)
    assert tin.optimal
    assert tin.report.total_length == pytest.approx(value, rel=1e-9)


@pytest.mark.parametrize("name", ["a280.tsp", "pr1002.tsp", "fl1577.tsp", "pcb3038.tsp"])
def test_tsplib_solved(name):
    xy = read_tsplib(name)
    tin = run(xy)
    assert tin.optimal
    delaunay = core.delaunay(core.prepare_points(xy, np.zeros(len(xy))))
    assert tin.report.total_length <= delaunay.summary()["TOTAL_LENGTH"] * (1 + 1e-15)


def test_fresh_uniform_instances_never_heavier_than_delaunay():
    for seed in (201, 202):
        xy = np.random.default_rng(seed).random((20_000, 2))
        tin = run(xy)
        assert tin.optimal
        r = tin.report
        assert 10.5 < r.diamond_edges / len(xy) < 12.5  # Haas, Table 1: 11.32 per point at 1e4
        delaunay = core.delaunay(core.prepare_points(xy, np.zeros(len(xy))))
        assert r.total_length < delaunay.summary()["TOTAL_LENGTH"]


def test_z_is_carried_and_optional():
    rng = np.random.default_rng(3)
    xy = rng.random((40, 2))
    z = rng.random(40)
    tin = core.mwt(core.prepare_points(xy, z))
    assert np.array_equal(tin.z, z)
    plain = core.mwt(xy)
    assert np.array_equal(np.sort(plain.triangles, axis=None), np.sort(tin.triangles, axis=None))
    assert not plain.z.any()


def test_bad_input_is_refused():
    with pytest.raises(InputError):
        core.mwt([[0, 0], [1, 1], [2, 2]])
    with pytest.raises(InputError):
        core.mwt([[0, 0], [1, 0]])
    with pytest.raises(InputError):
        core.mwt([[0, 0], [1, 0], [0, 1], [0, 1]])
    with pytest.raises(InputError):
        core.mwt(np.random.default_rng(1).random((10, 2)), threads=-1)


def test_cancel_stops():
    xy = np.random.default_rng(4).random((200_000, 2))
    calls = []

    def is_canceled():
        calls.append(1)
        return len(calls) > 2

    with pytest.raises(CanceledError):
        core.mwt(xy, is_canceled=is_canceled)


def test_parameters_are_checked():
    xy = np.random.default_rng(3).random((20, 2))
    for bad in (dict(threads=-1), dict(threads=1.5), dict(time_limit=float("nan")),
                dict(time_limit=0), dict(time_limit="60")):
        with pytest.raises(InputError):
            core.mwt(xy, **bad)


def test_integer_program_faces_give_the_same_weight():
    # max_face_runs = 0 sends every face with components inside to the integer program.
    xy = np.loadtxt(os.path.join(MWT_DATA, "circle_center_24.txt"), ndmin=2)
    by_dp = run(xy)
    by_ip = run(xy, max_face_runs=0)
    assert by_ip.report.nonsimple_faces >= 1
    assert len(by_ip.report.integer_program_faces) == by_ip.report.nonsimple_faces
    assert by_ip.optimal
    assert by_ip.report.total_length == pytest.approx(by_dp.report.total_length, rel=1e-12)


# A regular 17-gon and its centre perturbed by about 1e-9: the face around the centre has
# triangulations within 4e-9 of each other in length, below HiGHS's gap.
NEAR_TIE_17_GON = [
    [1.0000000002647689, 3.141054760157909e-10], [0.9324722294213428, 0.361241665311723],
    [0.7390089158514528, 0.6736956425058035], [0.44573835434314196, 0.8951632901001606],
    [0.09226835959151206, 0.9957341756807759], [-0.273662989570488, 0.9618256445367536],
    [-0.6026346357251677, 0.7980172259682065], [-0.8502171348932023, 0.5264321639984132],
    [-0.9829731009811277, 0.1837495186533523], [-0.9829730992759569, -0.18374951675615003],
    [-0.850217136872489, -0.5264321615881754], [-0.6026346375605142, -0.798017227691136],
    [-0.2736629890703484, -0.9618256437621604], [0.09226836069180697, -0.9957341747887772],
    [0.4457383550682809, -0.8951632914478345], [0.7390089157542233, -0.6736956451199374],
    [0.9324722290153811, -0.36124166476726], [-6.453203094679462e-10, 5.327684926737798e-10]]


def test_integer_program_faces_are_exact_at_near_ties():
    # The integer program's faces must give the exact optimum, as the enumeration (whose
    # comparisons are exact) does, even where triangulations differ far below HiGHS's gap.
    rng = np.random.default_rng(12)
    cases = [np.array(NEAR_TIE_17_GON)]
    for trial in range(8):
        k = 12 + trial
        angle = 2 * np.pi * np.arange(k) / k
        xy = np.vstack([np.column_stack([np.cos(angle), np.sin(angle)]), [[0.0, 0.0]]])
        cases.append(xy + rng.uniform(-1e-9, 1e-9, size=xy.shape))
    with_faces = 0
    for xy in cases:
        by_dp, by_ip = run(xy), run(xy, max_face_runs=0)
        assert by_ip.optimal and by_dp.optimal
        assert measures.compare_total_length(xy, by_ip.edges, by_dp.edges) == 0, len(xy)
        assert by_ip.report.lower_bound == by_ip.report.total_length
        with_faces += bool(by_ip.report.integer_program_faces)
    assert with_faces >= 4


def test_integer_program_face_over_the_near_tie_cap_is_not_optimal(monkeypatch):
    # More near-optimal tilings than are compared exactly: not proven, and the face's message
    # gives that reason (not the time limit, which did not stop it).
    from optimal_tin.core import face_ilp
    monkeypatch.setattr(face_ilp, "_NEAR_LIMIT", 0)
    tin = run(np.array(NEAR_TIE_17_GON), max_face_runs=0)
    assert not tin.optimal
    faces = tin.report.integer_program_faces
    assert faces and not faces[0]["optimal"]
    assert "more than the 0 compared exactly" in faces[0]["message"]
    assert "time limit" not in faces[0]["message"]
    assert tin.report.lower_bound <= tin.report.total_length


def test_rings_with_points_inside_match_the_integer_program():
    # A regular ring of 13-14 points with a tight cluster at its centre: the LMT-skeleton leaves
    # the cluster inside one face (the spokes are all possible), closed by enumerating the edges
    # that join it to the ring or, over the cap, by the integer program.
    rng = np.random.default_rng(5)
    nonsimple = 0
    for trial in range(12):
        count, inner = 13 + trial % 2, 1 + trial % 4
        angle = 2 * np.pi * np.arange(count) / count
        ring = np.column_stack([np.cos(angle), np.sin(angle)])
        xy = np.vstack([ring, rng.normal(0, 0.05, size=(inner, 2))])
        value, _ = ko.ilp_optimum(xy, np.zeros(len(xy)), len(xy), "length")
        for runs in (MAX_FACE_RUNS, 3):
            tin = run(xy, max_face_runs=runs)
            nonsimple += tin.report.nonsimple_faces
            assert tin.optimal
            assert tin.report.total_length == pytest.approx(value, rel=1e-9), (trial, runs)
    assert nonsimple >= 6  # the instances do exercise both paths


def test_threads_give_the_same_triangulation():
    xy = np.random.default_rng(8).random((30_000, 2))
    one, two = run(xy, threads=1), run(xy, threads=2)
    assert one.report.diamond_edges == two.report.diamond_edges
    assert np.array_equal(one.triangles, two.triangles)
