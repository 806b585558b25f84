"""Validation of elevation points and merging of duplicate xy positions.

The merged point set keeps input order: a group of duplicates sits where its first member was.
"""
from dataclasses import dataclass

import numpy as np

from .errors import DuplicatePointsError, InputError

#: Values of the ``DUPLICATES`` parameter.
DUPLICATES_ERROR, DUPLICATES_LOWEST, DUPLICATES_HIGHEST, DUPLICATES_MEAN = range(4)
DUPLICATE_RULES = ("error", "keep lowest z", "keep highest z", "mean z")


@dataclass
class PointSet:
    """Points ready for triangulation: distinct, finite, at least three."""

    xy: np.ndarray  #: float64 (n, 2)
    z: np.ndarray  #: float64 (n,)
    ids: np.ndarray  #: int64 (n,), input feature id of each point
    merged: int = 0  #: number of input points removed by duplicate merging

    def __len__(self):
        return len(self.z)


#: Largest coordinate magnitude taken (2^1022, about 4.5e307): differences of coordinates stay
#: finite, which every exact predicate relies on (real coordinates are below 1e8 anyway).
MAX_COORDINATE = 2.0 ** 1022


def prepare_points(xy, z, ids=None, duplicates=DUPLICATES_ERROR):
    """Validate points and merge duplicate xy positions by the chosen rule.

    Parameters
    ----------
    xy : array_like (n, 2) of float
    z : array_like (n,) of float
    ids : array_like (n,) of int, optional
        Input feature ids; defaults to ``0..n-1``.
    duplicates : int
        ``DUPLICATES_ERROR`` (raise), ``DUPLICATES_LOWEST``, ``DUPLICATES_HIGHEST`` or
        ``DUPLICATES_MEAN`` (merge each group into one point with that z).

    Returns
    -------
    PointSet

    Examples
    --------
    >>> p = prepare_points([[0, 0], [1, 0], [0, 1], [0, 1]], [1, 2, 3, 5], duplicates=DUPLICATES_MEAN)
    >>> p.z.tolist(), p.merged
    ([1.0, 2.0, 4.0], 1)
    """
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InputError(f"xy must have shape (n, 2), got {xy.shape}")
    n = len(xy)
    if z.shape != (n,):
        raise InputError(f"z must have shape ({n},), got {z.shape}")
    ids = np.arange(n, dtype=np.int64) if ids is None else np.ascontiguousarray(ids, dtype=np.int64)
    if ids.shape != (n,):
        raise InputError(f"ids must have shape ({n},), got {ids.shape}")
    if n == 0:
        raise InputError("the input has no points: choose a layer with at least 3 points")
    bad_xy = ~np.isfinite(xy).all(axis=1)
    bad_z = ~np.isfinite(z)
    if bad_xy.any() or bad_z.any():
        first = int(np.flatnonzero(bad_xy | bad_z)[0])
        raise InputError(
            f"{int(bad_xy.sum())} point(s) have NaN or infinite coordinates and {int(bad_z.sum())} "
            f"have a NaN or infinite z (first: feature id {int(ids[first])}); "
            "remove or fix them (e.g. filter the layer) and run again")
    huge = (np.abs(xy) > MAX_COORDINATE).any(axis=1)
    if huge.any():
        raise InputError(
            f"{int(huge.sum())} point(s) have a coordinate beyond +-{MAX_COORDINATE:g} (first: "
            f"feature id {int(ids[int(np.flatnonzero(huge)[0])])}), where differences of "
            "coordinates overflow; check the layer's coordinate reference system")
    if n < 3:
        raise InputError(f"the input has {n} point(s); a TIN needs at least 3")
    merged = 0
    if _has_duplicates(xy):
        order = np.lexsort((xy[:, 1], xy[:, 0]))
        sorted_xy = xy[order]
        same_as_previous = (sorted_xy[1:] == sorted_xy[:-1]).all(axis=1)
        xy, z, ids, merged = _merge_duplicates(xy, z, ids, order, same_as_previous, duplicates)
        if len(z) < 3:
            raise InputError(f"after merging duplicates {len(z)} distinct point(s) remain; "
                             "a TIN needs at least 3")
    return PointSet(xy, z, ids, merged)


def _has_duplicates(xy):
    # Rows as complex numbers sort lexicographically by (x, y) in one fast pass (lexsort is ~10x
    # slower at 1e7 rows); -0.0 == 0.0, like the exact predicates see it.
    keys = np.sort(xy.view(np.complex128).reshape(-1))
    return bool((keys[1:] == keys[:-1]).any())


def _merge_duplicates(xy, z, ids, order, same_as_previous, rule):
    group_start = np.concatenate(([True], ~same_as_previous))
    group_of_sorted = np.cumsum(group_start) - 1
    n_groups = int(group_of_sorted[-1]) + 1
    extra = len(z) - n_groups
    if rule == DUPLICATES_ERROR:
        first = int(ids[order[1:][same_as_previous][0]])
        raise DuplicatePointsError(
            f"{extra} point(s) repeat the x,y of another point (first: feature id {first}); "
            "set DUPLICATES to 1 (keep lowest z), 2 (keep highest z) or 3 (mean z) to merge them, "
            "or remove them from the layer", extra)
    group = np.empty(len(z), dtype=np.int64)
    group[order] = group_of_sorted
    first_index = np.full(n_groups, len(z), dtype=np.int64)
    np.minimum.at(first_index, group, np.arange(len(z)))
    if rule == DUPLICATES_MEAN:
        keep = first_index
        new_z = np.bincount(group, weights=z, minlength=n_groups) / np.bincount(group, minlength=n_groups)
    elif rule in (DUPLICATES_LOWEST, DUPLICATES_HIGHEST):
        # Within each group pick the lowest (highest) z; among equal z the first in input order.
        key_z = z if rule == DUPLICATES_LOWEST else -z
        by_group = np.lexsort((np.arange(len(z)), key_z, group))
        firsts = by_group[np.concatenate(([True], group[by_group][1:] != group[by_group][:-1]))]
        keep = np.empty(n_groups, dtype=np.int64)
        keep[group[firsts]] = firsts
        new_z = z[keep]
    else:
        raise InputError(f"DUPLICATES must be 0, 1, 2 or 3, got {rule!r}")
    # Groups are placed in input order of their first member.
    placement = np.argsort(first_index, kind="stable")
    keep, new_z = keep[placement], new_z[placement]
    return xy[keep], np.ascontiguousarray(new_z), ids[keep], extra
