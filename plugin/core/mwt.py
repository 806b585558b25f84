"""Exact minimum-weight triangulation (Haas, "Solving large-scale minimum-weight triangulation
instances to provable optimality", SoCG 2018).

The native core filters the candidate edges (diamond test), runs the LMT-skeleton, and
triangulates every face bounded by the certain edges by dynamic programming -- faces with
components inside by enumerating the edges that connect them. Faces beyond that enumeration come
back here and are solved by an exact integer program over their empty triangles (``face_ilp``).
See ``docs/algorithms/mwt.md``.
"""
import time
from dataclasses import dataclass, field

import numpy as np

from . import _native
from .errors import CanceledError, InputError
from .face_ilp import solve_length_face
from .measures import exact_sum
from .parameters import check_time_limit, whole_number
from .points import PointSet, prepare_points
from .tin import Tin, _call_native


@dataclass
class MwtReport:
    """What an MWT run did (the Processing outputs and the log come from here)."""

    total_length: float = 0.0  #: weight of the result, recomputed from its edges
    lower_bound: float = 0.0  #: proven lower bound on the optimum (= total_length when optimal)
    optimal: bool = True
    diamond_edges: int = 0  #: candidate edges passing the diamond test
    lmt_possible: int = 0  #: edges left possible (neither impossible nor certain)
    lmt_certain: int = 0  #: certain edges (hull included)
    faces: int = 0  #: faces bounded by certain edges (triangles included)
    nonsimple_faces: int = 0  #: faces with components inside
    integer_program_faces: list = field(default_factory=list)  #: per face: size, status
    stats: dict = field(default_factory=dict)  #: native counts and stage timings
    seconds: float = 0.0


#: Dynamic program runs allowed for one face with components inside (the enumeration of the
#: edges joining them is exponential in their number); a face over it goes to the integer
#: program. A circle of 24 points with its centre takes 24 runs.
MAX_FACE_RUNS = 5000


def mwt(points, z=None, lmt_plus=True, threads=0, time_limit=600.0, progress=None,
        is_canceled=None, log=None, max_face_runs=MAX_FACE_RUNS, lmt_plus_always=False):
    """Minimum-weight triangulation (least total edge length), proven optimal.

    Parameters
    ----------
    points : PointSet, or array_like (n, 2) of x, y (``z`` optional: zeros without it)
    lmt_plus : bool, run the improved LMT-skeleton (Aichholzer et al.) after the plain one when
        the plain one leaves a face with something inside (else every face is simple and the
        dynamic programs close them all; the result is the same either way)
    threads : int, worker threads for the diamond filter, the half-edge sort, the LMT and LMT+
        loops, the crossing tests and the faces (0 = all cores; the result is the same for any
        count)
    time_limit : float, seconds for the faces solved by the integer program together
    progress, is_canceled : callables as in ``delaunay``
    log : callable(str), optional, receives notes on faces solved by the integer program
    max_face_runs : int, see MAX_FACE_RUNS (0: every face with components inside goes to the
        integer program)
    lmt_plus_always : bool, with ``lmt_plus``, run it even when every face is already simple
        (for the figures of Haas's Table 2)

    Returns
    -------
    Tin with ``optimal`` set when every face was solved to proven optimality, and ``report``
    (an MwtReport).

    Examples
    --------
    >>> tin = mwt([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.4]])
    >>> round(tin.report.total_length, 6), tin.optimal
    (10.486447, True)
    """
    start = time.monotonic()
    if not isinstance(points, PointSet):
        xy = np.asarray(points, dtype=np.float64)
        points = prepare_points(xy, np.zeros(len(xy)) if z is None else z)
    if whole_number(threads) is None or threads < 0:
        raise InputError(f"THREADS must be 0 (all cores) or more, got {threads!r}")
    check_time_limit(time_limit)
    log = log or (lambda message: None)

    def native_progress(fraction):
        if progress is not None:
            progress(0.95 * fraction)

    result = _call_native(_native.mwt, points.xy, bool(lmt_plus), bool(lmt_plus_always),
                          int(threads), int(max_face_runs), progress=native_progress,
                          is_canceled=is_canceled)
    stats = dict(result["stats"])
    report = MwtReport(diamond_edges=stats["diamond_edges"],
                       lmt_possible=stats["possible_edges"], lmt_certain=stats["certain_edges"],
                       faces=stats["faces"], nonsimple_faces=stats["nonsimple_faces"],
                       stats=stats)
    pieces = [result["triangles"]]
    bound_gap = 0.0
    deadline = time.monotonic() + time_limit
    for number, face in enumerate(result["open_faces"], 1):
        if is_canceled is not None and is_canceled():
            raise CanceledError("canceled")
        remaining = max(deadline - time.monotonic(), 1e-3)
        sides, candidates = face["fixed_sides"], face["triangles"]
        triangles, value, optimal, bound, message = solve_length_face(points.xy, sides,
                                                                      candidates, remaining)
        if triangles is None:
            raise InputError(
                f"a face of {len(sides)} sides found no triangulation within TIME_LIMIT "
                f"({message}): raise TIME_LIMIT")
        report.integer_program_faces.append(
            {"sides": len(sides), "triangles": len(candidates), "optimal": optimal,
             "message": message})
        log(f"Face {number} ({len(sides)} sides, {len(candidates)} empty triangles): integer "
            f"program {message}")
        report.optimal = report.optimal and optimal
        bound_gap += value - bound
        pieces.append(triangles)
    triangles = np.concatenate(pieces).astype(np.int32)
    tin = Tin(points, triangles, optimal=False, progress=progress, is_canceled=is_canceled)
    check_triangulation(points.xy, tin)
    report.total_length = exact_sum(tin.edge_lengths)
    report.optimal = report.optimal and bool(stats["all_decided"])
    report.lower_bound = report.total_length - bound_gap
    tin.optimal = report.optimal
    tin.report = report
    report.seconds = time.monotonic() - start
    if progress is not None:
        progress(1.0)
    return tin


def check_triangulation(xy, tin):
    """Euler's count for a triangulation of all points covering the hull (a failed check is a
    bug, not an input error: raise loudly)."""
    n, hull = len(xy), int(tin.on_hull.sum())
    if len(tin.triangles) != 2 * n - 2 - hull:
        raise RuntimeError(f"MWT has {len(tin.triangles)} triangles, expected {2 * n - 2 - hull}")
