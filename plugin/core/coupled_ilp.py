"""Exact integer program for the objectives that couple the regions: the most convex edges, the
smallest largest area ratio of adjacent triangles, the smallest largest vertex degree.

The dynamic programs solve these only on a polygon without points inside (Theorems 2 and 4).
Elsewhere a vertex's degree sums over every region around it, and a pair of triangles straddles
each fixed edge, so the regions are not independent; for point sets with K = 1 the most convex
edges and the smallest largest degree are already NP-hard (Silveira & van Kreveld, section 1).
One 0/1 program over all the alive order-k triangles solves them exactly (HiGHS through
``scipy.optimize.milp``, no presolve, as in ``face_ilp``):

* tiling (``face_ilp.TilingSystem``): the triangles on each side of a fixed edge sum to 1, on
  the two sides of every other edge to the same value; a triangle with three fixed sides is in
  every triangulation (lower bound 1);
* degree: integer ``T >= fixed edges at v + sum of X_e`` over the other edges at ``v``, ``X_e``
  the triangles on the left of ``e``; minimise ``T``;
* pairs: for each edge with triangles on both sides, continuous ``w_tu >= 0`` for every pair
  (t left, u right) with ``sum_u w_tu = x_t`` and ``sum_t w_tu = x_u``, so for a 0/1 ``x``
  exactly the chosen pair has ``w = 1`` (a transportation system: tighter than
  ``w >= x_t + x_u - 1``). Convex edges minimise the ``w`` of the non-convex pairs (exact
  orientation); the area ratio minimises ``T >= sum_u rank_tu w_tu`` for each ``t``, with the
  pairs' exact dense ranks.

Every solution is checked in integers against the tiling rows and its value recomputed from the
triangles before it is used.
"""
import time

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

from . import _native
from .face_ilp import INFEASIBLE, TilingSystem

#: OBJECTIVE values solved here (see order_k).
CONVEX_EDGES, AREA_RATIO, MAX_DEGREE = 5, 6, 7


def solve_coupled(xy, z, domain, objective, time_limit):
    """Solve ``objective`` over ``domain`` (``triangles`` (m, 3) CCW, the alive order-k
    triangles; ``fixed_sides`` (f, 2) directed with triangles on their left).

    Returns ``(triangles, value, optimal, message)``: ``value`` is the optimized integer (the
    non-convex interior edges, the largest pair rank, or the largest degree) recomputed from
    the triangles; ``triangles`` is None when no solution was found (``message`` says why,
    ``INFEASIBLE`` when there is none).
    """
    start = time.monotonic()
    tri = np.asarray(domain["triangles"], dtype=np.int64).reshape(-1, 3)
    m = len(tri)
    system = TilingSystem(tri, domain["fixed_sides"])
    lower = np.zeros(m)
    lower[system.fixed_tri.reshape(m, 3).all(axis=1)] = 1.0
    if objective == MAX_DEGREE:
        program = _DegreeProgram(system, m, len(xy))
    else:
        program = _PairProgram(system, tri, xy, z, objective)
    nvar = m + program.num_extra
    cost = np.concatenate([np.zeros(m), program.cost])
    integrality = np.concatenate([np.ones(m), program.integrality])
    bounds = Bounds(np.concatenate([lower, program.lower]), np.concatenate([np.ones(m),
                                                                            program.upper]))
    constraints = [system.constraint(nvar)] + program.constraints(nvar)
    res = milp(cost, constraints=constraints, integrality=integrality, bounds=bounds,
               options={"time_limit": float(time_limit), "mip_rel_gap": 0.0, "presolve": False})
    seconds = time.monotonic() - start
    if res.x is None:
        if res.status == 2:
            return None, None, False, INFEASIBLE
        return None, None, False, f"found no solution within {time_limit:g} s ({res.message})"
    x = res.x[:m]
    if np.any(np.abs(x - np.round(x)) > 1e-6) or x.min() < -1e-6 or x.max() > 1 + 1e-6:
        raise RuntimeError("integer program returned a point outside the 0/1 bounds")
    chosen = x > 0.5
    system.verify(chosen)
    value = program.value(chosen)
    optimal = res.status == 0
    if optimal and value != round(res.fun):
        raise RuntimeError(f"internal error: the integer program's optimum {res.fun} differs "
                           f"from the value {value} recomputed from its triangles")
    message = (f"solved to proven optimality in {seconds:.2f} s" if optimal else
               f"stopped at the time limit {time_limit:g} s ({res.message}); best solution found "
               "kept, optimality not proven")
    return tri[chosen].astype(np.int32), value, optimal, message


class _DegreeProgram:
    """T >= (fixed edges at v) + sum of the free edges' left triangles at v, for every v."""

    def __init__(self, system, m, n):
        self.system, self.m, self.n = system, m, n
        keys = system.keys
        self.ends = np.stack([keys >> 32, keys % (1 << 32)])
        fixed = system.is_fixed
        self.fixed_degree = np.bincount(self.ends[:, fixed].reshape(-1), minlength=n)
        self.num_extra = 1
        self.cost = np.array([1.0])
        self.integrality = np.array([1.0])
        self.lower = np.array([float(self.fixed_degree.max(initial=0))])
        self.upper = np.array([float(max(n - 1, 1))])

    def constraints(self, nvar):
        s = self.system
        use = s.forward & ~s.fixed_tri  # each free edge once, through its left triangles
        owner, edge = s.owner[use], s.edge[use]
        rows = np.concatenate([self.ends[0, edge], self.ends[1, edge], np.arange(self.n)])
        cols = np.concatenate([owner, owner, np.full(self.n, self.m)])
        vals = np.concatenate([np.ones(2 * len(owner)), -np.ones(self.n)])
        matrix = coo_matrix((vals, (rows, cols)), shape=(self.n, nvar)).tocsr()
        return [LinearConstraint(matrix, -np.inf, -self.fixed_degree.astype(float))]

    def value(self, chosen):
        s = self.system
        used = np.zeros(len(s.keys), dtype=bool)
        used[s.edge[chosen[s.owner]]] = True
        return int(np.bincount(self.ends[:, used].reshape(-1), minlength=self.n).max(initial=0))


class _PairProgram:
    """Transportation variables w_tu for the pairs across every edge with two sides."""

    def __init__(self, system, tri, xy, z, objective):
        self.system, self.m, self.objective = system, len(tri), objective
        s = system
        # Triangle sides grouped by edge: left (forward) and right sides of each edge.
        order = np.lexsort((s.owner, ~s.forward, s.edge))
        edge, forward, owner = s.edge[order], s.forward[order], s.owner[order]
        corner = order % 3  # the side is tri[t][i] -> tri[t][i + 1]
        starts = np.searchsorted(edge, np.arange(len(s.keys) + 1))
        left_t, right_t, apex_left, apex_right, groups = [], [], [], [], []
        for e in range(len(s.keys)):
            lo, hi = starts[e], starts[e + 1]
            split = lo + int(np.count_nonzero(forward[lo:hi]))
            if split == lo or split == hi:
                continue  # one side only: a boundary edge, no pair across it
            ls, rs = owner[lo:split], owner[split:hi]
            left_t.append(np.repeat(ls, len(rs)))
            right_t.append(np.tile(rs, len(ls)))
            apex_left.append(np.repeat(tri[ls, (corner[lo:split] + 2) % 3], len(rs)))
            apex_right.append(np.tile(tri[rs, (corner[split:hi] + 2) % 3], len(ls)))
            groups.append(np.full(len(ls) * len(rs), e))
        cat = (lambda parts: np.concatenate(parts).astype(np.int64) if parts else
               np.zeros(0, dtype=np.int64))
        self.left, self.right = cat(left_t), cat(right_t)
        self.edge_of_pair = cat(groups)
        p = len(self.left)
        self.num_extra = p + (objective == AREA_RATIO)
        self.lower = np.zeros(self.num_extra)
        self.upper = np.ones(self.num_extra)
        self.integrality = np.zeros(self.num_extra)
        if objective == CONVEX_EDGES:
            ends = np.stack([s.keys[self.edge_of_pair] >> 32, s.keys[self.edge_of_pair] % (1 << 32)])
            quads = np.stack([ends[0], ends[1], cat(apex_left), cat(apex_right)], axis=1)
            self.pair_cost = (~_native.convex_edges(xy, np.asarray(z, dtype=np.float64),
                                                    quads.astype(np.int32)).astype(bool)
                              ).astype(np.int64)
            self.cost = self.pair_cost.astype(float)
        else:
            pairs = np.stack([self.left, self.right], axis=1).astype(np.int32)
            ranks, _ = _native.area_ratio_ranks(xy, tri.astype(np.int32), pairs)
            self.pair_cost = ranks.astype(np.int64)
            self.cost = np.concatenate([np.zeros(p), [1.0]])
            self.integrality[-1] = 1.0
            self.upper[-1] = float(ranks.max(initial=0))

    def constraints(self, nvar):
        m, p = self.m, len(self.left)
        pair = np.arange(p)
        out = []
        for side in (self.left, self.right):
            # sum of w over the pairs of (edge, t) = x_t: one row per (edge, triangle side).
            key = self.edge_of_pair * m + side
            groups, row = np.unique(key, return_inverse=True)
            t = groups % m
            rows = np.concatenate([row, np.arange(len(groups))])
            cols = np.concatenate([m + pair, t])
            vals = np.concatenate([np.ones(p), -np.ones(len(groups))])
            out.append(LinearConstraint(coo_matrix((vals, (rows, cols)),
                                                   shape=(len(groups), nvar)).tocsr(), 0.0, 0.0))
            if self.objective == AREA_RATIO and side is self.left:
                # T >= sum over the pairs of (edge, t) of rank w.
                rows = np.concatenate([row, np.arange(len(groups))])
                cols = np.concatenate([m + pair, np.full(len(groups), m + p)])
                vals = np.concatenate([self.pair_cost.astype(float), -np.ones(len(groups))])
                out.append(LinearConstraint(coo_matrix((vals, (rows, cols)),
                                                       shape=(len(groups), nvar)).tocsr(),
                                            -np.inf, 0.0))
        return out

    def value(self, chosen):
        both = chosen[self.left] & chosen[self.right]
        if self.objective == CONVEX_EDGES:
            return int(self.pair_cost[both].sum())
        return int(self.pair_cost[both].max(initial=0))
