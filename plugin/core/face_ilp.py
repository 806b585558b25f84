"""Exact integer program for the faces the dynamic programs leave (components inside, or regions
coupled through shared vertices): HiGHS through ``scipy.optimize.milp``.

HiGHS runs without presolve: with it, scipy 1.10's HiGHS was seen to return an "optimal" point
with binaries at -1 and 2 (a tiling check rejected it). Every returned point is checked against
the bounds and, in integers, against the tiling constraints before it is used.

Formulation over the face's order-k triangles (binary ``x_t``):

* each fixed side ``a -> b`` with the face on its left: the triangles on its left sum to 1;
* each other edge: the triangles on its left and on its right sum to the same value.

That is exact: the triangles' edges contain no input point, so two edges never overlap, and the
number of chosen triangles covering a point changes across an edge by (left sum - right sum);
it is 1 next to the boundary and so 1 everywhere: the triangles tile the face, and being empty
they use every point. Minima add ``y_v >= 1 - sum of X_e`` over the face's non-fixed edges from
``v`` to a lower vertex (``X_e`` = the triangles on one side of ``e``); length minimizes
``sum len_e X_e``.

Lengths: HiGHS's "optimal" is optimal only up to its gap and tolerances, and faces have
triangulations far closer in length than that (near-symmetric points). So every solution within
``_NEAR_WINDOW`` of HiGHS's optimum is enumerated (each new one excluded by a no-good cut, until
none is left), and the lightest is found by exact comparison of the sums of square roots
(``measures.compare_total_length``). The window is a hundred times HiGHS's absolute gap, so the
exact optimum is among them. (The MWT's faces; order-k lengths are compared in floating point.)
"""
import math
import time

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

from .measures import compare_total_length

#: HiGHS stops at an absolute gap of 1e-6 that scipy cannot change; lengths are scaled so that
#: the face's boundary measures this much, which keeps that gap below ~1e-9 of the optimum.
_LENGTH_SCALE = 1e3
#: Scaled length above HiGHS's optimum within which every solution is compared exactly.
_NEAR_WINDOW = 1e-4
#: Most solutions compared so; beyond (exact ties in symmetric faces can make many) the lightest
#: found is kept and optimality is not claimed.
_NEAR_LIMIT = 200

#: The message of a face with no triangulation at all (possible inside a polygon).
INFEASIBLE = "infeasible: the face has no order-k triangulation"


def solve_face(xy, rank, face, objective, time_limit):
    """Solve one face. Returns ``(triangles (m, 3), value, optimal, message)``; ``value`` is the
    face's share of the objective (its counted minima, the length of its non-fixed edges, or for
    the bottleneck objectives 2-4 the largest rank in ``face["costs"]``), recomputed from the
    triangles returned.

    ``face`` is a dict from the native ``orderk``: ``triangles`` (candidates, CCW),
    ``fixed_sides`` (directed, face on the left), ``tokens`` (vertices whose local-minimum status
    this face decides) and ``delaunay`` (a valid fallback triangulation of the face).
    """
    tri = face["triangles"]
    m = len(tri)
    start = time.monotonic()
    system = TilingSystem(tri, face["fixed_sides"])
    keys, edge, owner, side = system.keys, system.edge, system.owner, system.side
    forward, is_fixed, ne = system.forward, system.is_fixed, len(system.keys)
    fixed_tri, free = system.fixed_tri, ~system.fixed_tri
    nvar = m
    objective_coef = np.zeros(m)
    integrality = np.ones(m)
    lower_bounds, upper_bounds = np.zeros(m), np.ones(m)
    lengths = np.hypot(*(xy[keys % (1 << 32)] - xy[keys >> 32]).T)
    ends_lo, ends_hi = keys >> 32, keys % (1 << 32)
    high = np.where(rank[ends_lo] > rank[ends_hi], ends_lo, ends_hi)
    if objective == 1:
        # Each free edge is counted once, through its triangles on the left of lo -> hi.
        use = free & forward
        np.add.at(objective_coef, owner[use], _scaled(lengths, is_fixed)[edge[use]])
    elif objective >= 2:
        # Bottleneck: minimise t >= cost_i x_i over the exact integer ranks ``costs``.
        costs = np.asarray(face["costs"], dtype=np.float64)
        objective_coef = np.concatenate([objective_coef, [1.0]])
        integrality = np.concatenate([integrality, [0]])
        lower_bounds = np.concatenate([lower_bounds, [0.0]])
        upper_bounds = np.concatenate([upper_bounds, [costs.max() if m else 0.0]])
        nvar += 1
    else:
        tokens = np.unique(face["tokens"])
        ny = len(tokens)
        slot = np.searchsorted(tokens, high)
        is_token = (slot < ny) & (tokens[np.minimum(slot, max(ny - 1, 0))] == high) if ny else \
            np.zeros(ne, dtype=bool)
        # y_v + sum x_t >= 1, the sum over the triangles left of lo -> hi of every non-fixed
        # edge from v down to a lower vertex.
        use = forward & ~fixed_tri & is_token[edge]
        extra_rows = (np.concatenate([slot[edge[use]], np.arange(ny)]),
                      np.concatenate([owner[use], m + np.arange(ny)]))
        objective_coef = np.concatenate([objective_coef, np.ones(ny)])
        integrality = np.concatenate([integrality, np.zeros(ny)])
        lower_bounds = np.concatenate([lower_bounds, np.zeros(ny)])
        upper_bounds = np.concatenate([upper_bounds, np.ones(ny)])
        nvar += ny
    constraints = [system.constraint(nvar)]
    if objective >= 2:
        rows = np.concatenate([np.arange(m), np.arange(m)])
        cols = np.concatenate([np.arange(m), np.full(m, m)])
        vals = np.concatenate([costs, -np.ones(m)])
        constraints.append(LinearConstraint(
            coo_matrix((vals, (rows, cols)), shape=(m, nvar)).tocsr(), -np.inf, 0.0))
    elif objective != 1 and nvar > m:
        er, ec = extra_rows
        constraints.append(LinearConstraint(
            coo_matrix((np.ones(len(er)), (er, ec)), shape=(nvar - m, nvar)).tocsr(), 1.0, np.inf))
    res = milp(objective_coef, constraints=constraints, integrality=integrality,
               bounds=Bounds(lower_bounds, upper_bounds),
               options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    seconds = time.monotonic() - start
    if res.x is None:
        if res.status == 2:
            return face["delaunay"], None, False, INFEASIBLE
        return face["delaunay"], None, False, (
            f"found no solution within {time_limit:g} s ({res.message})")
    chosen = _checked_binary(res.x[:m])
    system.verify(chosen)
    used = np.zeros(ne, dtype=bool)
    used[edge[chosen[owner]]] = True
    used &= ~is_fixed
    optimal = res.status == 0
    message = (f"solved to proven optimality in {seconds:.2f} s" if optimal else
               f"stopped at the time limit {time_limit:g} s ({res.message}); best solution found "
               "kept, optimality not proven")
    if objective == 1:
        value = math.fsum(lengths[used])
    elif objective >= 2:
        value = int(costs[chosen].max())  # the rank; exact whatever the solver's tolerance
        if optimal:
            chosen, value, optimal = _no_lower_rank(system, costs, chosen, value, m,
                                                    start + time_limit)
            if not optimal:
                message = (f"no tiling of lower rank ruled out within the time limit "
                           f"{time_limit:g} s; best solution found kept, optimality not proven")
    else:
        lowered = np.zeros(len(rank), dtype=bool)
        lowered[high[used]] = True
        value = int(np.count_nonzero(~lowered[tokens]))
    return tri[chosen], value, optimal, message


def _no_lower_rank(system, costs, chosen, value, m, deadline):
    """Bottleneck faces: HiGHS's optimum of the min-max program, checked by asking for a tiling
    of the triangles of rank below it, until there is none (HiGHS was seen to call a min-max
    optimum proven with a tiling of lower rank available). Returns ``(chosen, value, proven)``,
    ``proven`` false when time ran out before HiGHS found none."""
    while value > 0:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return chosen, value, False
        upper = (costs < value).astype(float)
        res = milp(np.zeros(m), constraints=[system.constraint(m)], integrality=np.ones(m),
                   bounds=Bounds(np.zeros(m), upper),
                   options={"time_limit": remaining, "presolve": False})
        if res.status == 2:
            break
        if res.x is None:
            return chosen, value, False
        lower = _checked_binary(res.x)
        system.verify(lower)
        chosen, value = lower, int(costs[lower].max())
    return chosen, value, True


def _scaled(lengths, is_fixed):
    """Lengths in units of 1/_LENGTH_SCALE of the fixed sides' total (divided first: finite
    even for subnormal coordinates)."""
    perimeter = lengths[is_fixed].sum() or 1.0
    return lengths / perimeter * _LENGTH_SCALE


def _exactly_lightest(xy, system, coef, constraints, first, free_edges, deadline):
    """The exactly lightest of the solutions within ``_NEAR_WINDOW`` of ``first`` (HiGHS's
    optimum, a 0/1 mask over the ``len(coef)`` triangle variables, all of them binary).

    Returns ``(chosen, complete, count)``: ``complete`` when every solution in the window was
    enumerated (then ``chosen`` is an exact optimum), ``count`` how many there were.
    ``free_edges(chosen)`` gives the ``(E, 2)`` edges whose lengths count.
    """
    m = len(coef)
    window = LinearConstraint(coef[None, :], -np.inf, float(coef[first].sum()) + _NEAR_WINDOW)
    found = [first]
    while len(found) <= _NEAR_LIMIT:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            break
        # No-good cuts: sum of x over a found tiling's triangles <= their count - 1 excludes it
        # and nothing else (no other tiling contains all of its triangles).
        rows = np.repeat(np.arange(len(found)), [int(f.sum()) for f in found])
        cols = np.concatenate([np.flatnonzero(f) for f in found])
        cuts = LinearConstraint(coo_matrix((np.ones(len(cols)), (rows, cols)),
                                           shape=(len(found), m)).tocsr(), -np.inf,
                                np.array([f.sum() - 1.0 for f in found]))
        res = milp(coef, constraints=[*constraints, window, cuts], integrality=np.ones(m),
                   bounds=Bounds(np.zeros(m), np.ones(m)),
                   options={"time_limit": remaining, "mip_rel_gap": 0.0, "presolve": False})
        if res.status == 2:  # infeasible: no other solution in the window
            return _lightest(xy, found, free_edges), True, len(found)
        if res.x is None:
            break
        found.append(_checked_binary(res.x))
        system.verify(found[-1])
    return _lightest(xy, found, free_edges), False, len(found)


def _lightest(xy, solutions, free_edges):
    best, best_edges = solutions[0], free_edges(solutions[0])
    for chosen in solutions[1:]:
        edges = free_edges(chosen)
        if compare_total_length(xy, edges, best_edges) < 0:
            best, best_edges = chosen, edges
    return best


def _checked_binary(x):
    """The 0/1 mask of a solver point, which must be integral and within the bounds."""
    if np.any(np.abs(x - np.round(x)) > 1e-6) or x.min() < -1e-6 or x.max() > 1 + 1e-6:
        raise RuntimeError("integer program returned a point outside the 0/1 bounds")
    return x > 0.5


class TilingSystem:
    """The tiling constraints over candidate triangles ``tri`` (CCW) of a region bounded by
    ``fixed_sides`` (directed, region on the left): 2 rows per edge -- (left, right) sums equal
    to the fixed sides' indicators for a fixed edge, left - right = 0 for the others."""

    def __init__(self, tri, fixed_sides):
        m = len(tri)
        a = tri.reshape(-1)
        b = tri[:, [1, 2, 0]].reshape(-1)
        self.owner = np.repeat(np.arange(m), 3)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        self.keys, self.edge = np.unique(lo.astype(np.int64) * (1 << 32) + hi,
                                         return_inverse=True)
        self.forward = a < b  # the triangle lies on the left of lo -> hi
        self.side = np.where(self.forward, 0, 1)
        ne = len(self.keys)
        fixed = np.asarray(fixed_sides, dtype=np.int64).reshape(-1, 2)
        fkeys = np.minimum(fixed[:, 0], fixed[:, 1]) * (1 << 32) + np.maximum(fixed[:, 0],
                                                                               fixed[:, 1])
        fidx = np.searchsorted(self.keys, fkeys)
        if len(fixed) and (np.any(fidx >= ne) or
                           np.any(self.keys[np.minimum(fidx, ne - 1)] != fkeys)):
            raise RuntimeError("a fixed side of an integer-program region has no triangle")
        self.fixed_forward = np.zeros(ne, dtype=bool)  # region on the left of lo -> hi
        self.fixed_backward = np.zeros(ne, dtype=bool)
        self.fixed_forward[fidx[fixed[:, 0] < fixed[:, 1]]] = True
        self.fixed_backward[fidx[fixed[:, 0] > fixed[:, 1]]] = True
        self.is_fixed = self.fixed_forward | self.fixed_backward
        self.fixed_tri = self.is_fixed[self.edge]

    def constraint(self, nvar):
        """The rows as a LinearConstraint over ``nvar`` variables (the triangles come first)."""
        ne = len(self.keys)
        ft, free = self.fixed_tri, ~self.fixed_tri
        rows = np.concatenate([2 * self.edge[ft] + self.side[ft], 2 * self.edge[free]])
        cols = np.concatenate([self.owner[ft], self.owner[free]])
        vals = np.concatenate([np.ones(ft.sum()), np.where(self.forward[free], 1.0, -1.0)])
        rhs = np.zeros(2 * ne)
        rhs[0::2] = self.fixed_forward
        rhs[1::2] = self.fixed_backward
        matrix = coo_matrix((vals, (rows, cols)), shape=(2 * ne, nvar)).tocsr()
        return LinearConstraint(matrix, rhs, rhs)

    def verify(self, chosen):
        """Check a rounded 0/1 solution against the rows in integers (proves it a tiling)."""
        ne = len(self.keys)
        use = chosen[self.owner]
        count = np.zeros((ne, 2), dtype=np.int64)
        np.add.at(count, (self.edge[use], self.side[use]), 1)
        ok_fixed = (count[:, 0] == self.fixed_forward) & (count[:, 1] == self.fixed_backward)
        ok_free = count[:, 0] == count[:, 1]
        if not np.all(np.where(self.is_fixed, ok_fixed, ok_free)):
            raise RuntimeError("integer program returned triangles that do not tile the region")


def solve_length_face(xy, fixed_sides, triangles, time_limit):
    """Least total length of a face's free edges over its candidate triangles (the MWT's faces).

    Returns ``(triangles (m, 3), value, optimal, lower_bound, message)``: ``value`` is the length
    of the chosen free edges (recomputed), ``lower_bound`` HiGHS's proven bound on it (``value``
    when optimal); ``triangles`` is None when no solution was found in time.
    """
    tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    m = len(tri)
    start = time.monotonic()
    system = TilingSystem(tri, fixed_sides)
    keys, free_edge = system.keys, ~system.is_fixed
    lengths = np.hypot(*(xy[keys % (1 << 32)] - xy[keys >> 32]).T)
    perimeter = lengths[system.is_fixed].sum() or 1.0
    coef = np.zeros(m)
    use = system.forward & free_edge[system.edge]  # each free edge once, via its left triangles
    np.add.at(coef, system.owner[use], _scaled(lengths, system.is_fixed)[system.edge[use]])
    res = milp(coef, constraints=[system.constraint(m)], integrality=np.ones(m),
               bounds=Bounds(np.zeros(m), np.ones(m)),
               options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    if res.x is None:
        return None, None, False, 0.0, f"found no solution within {time_limit:g} s ({res.message})"
    chosen = _checked_binary(res.x)
    system.verify(chosen)

    def used_free(chosen):
        used = np.zeros(len(keys), dtype=bool)
        used[system.edge[chosen[system.owner]]] = True
        return used & free_edge

    def free_edges(chosen):
        k = keys[used_free(chosen)]
        return np.stack([k >> 32, k % (1 << 32)], axis=1)

    unit = perimeter / _LENGTH_SCALE  # a length of 1 in the program
    dual = float(getattr(res, "mip_dual_bound", 0.0) or 0.0) * unit
    optimal, near = res.status == 0, 1
    if optimal:
        chosen, optimal, near = _exactly_lightest(xy, system, coef, [system.constraint(m)],
                                                  chosen, free_edges, start + time_limit)
        dual -= 2e-6 * unit  # HiGHS's absolute gap, twice, in the face's lengths
    seconds = time.monotonic() - start
    value = math.fsum(lengths[used_free(chosen)])
    bound = value if optimal else max(0.0, dual)
    if optimal:
        message = f"solved to proven optimality in {seconds:.2f} s"
    elif res.status == 0:
        why = (f"more than the {_NEAR_LIMIT} compared exactly" if near > _NEAR_LIMIT
               else f"the time limit {time_limit:g} s ended their enumeration")
        message = (f"{near} solutions within {_NEAR_WINDOW * unit:.3g} of the optimum "
                   f"(near-ties; {why}); the lightest of them is kept, optimality not proven")
    else:
        message = (f"stopped at the time limit {time_limit:g} s ({res.message}); best solution "
                   f"found kept, {value - bound:.6g} above the proven bound")
    if optimal and near > 1:
        message += f" ({near} near-optimal solutions compared exactly)"
    return tri[chosen].astype(np.int32), value, optimal, min(bound, value), message
