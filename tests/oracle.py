"""Independent exact geometry for the tests (pure Python, no code shared with the core).

Every combinatorial decision here is exact rational arithmetic on the doubles as given:
``Fraction(float)`` is exact, and a double is an integer multiple of a power of two. For speed the
bulk checks scale all coordinates by one common power-of-two denominator ``D`` (so that each
coordinate becomes the Python integer ``Fraction(x) * D``, still exact) and evaluate the same
determinants on those integers; orient scales by ``D**2`` and incircle by ``D**4``, both
positive, so every sign is the sign of the rational determinant. Floating point is only used to
*select candidates* conservatively (a bounding box around each circumcircle, widened by a margin
far larger than any rounding error); the decision for each candidate is exact.

Public functions
----------------
orient(a, b, c), incircle(a, b, c, d), in_circumcircle(a, b, c, d), segments_cross(a, b, c, d)
exact_points(xy), convex_hull(xy), hull_mask(xy)
check_triangulation(xy, triangles, require_delaunay=True)
perturbed_inside(a, b, c, d), check_perturbed_delaunay(xy, triangles)
brute_force_orders(xy, triangles)
local_minima_bruteforce(z, triangles, exclude_hull=None)
"""
from fractions import Fraction

import numpy as np
from scipy.spatial import cKDTree


# ----------------------------------------------------------------------------------------------
# Predicates on exact numbers (Fraction or int; floats are converted exactly first)
# ----------------------------------------------------------------------------------------------
def _exact(p):
    return tuple(v if isinstance(v, (int, Fraction)) else Fraction(float(v)) for v in p)


def _sign(v):
    return (v > 0) - (v < 0)


def orient(a, b, c):
    """Sign of the turn a -> b -> c: +1 counter-clockwise, -1 clockwise, 0 collinear."""
    a, b, c = _exact(a), _exact(b), _exact(c)
    return _orient_exact(a, b, c)


def _orient_exact(a, b, c):
    return _sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def incircle(a, b, c, d):
    """Sign of the in-circle determinant: for counter-clockwise a, b, c it is +1 when d is strictly
    inside their circumcircle, 0 on it and -1 outside (the sign flips for clockwise a, b, c)."""
    a, b, c, d = _exact(a), _exact(b), _exact(c), _exact(d)
    return _incircle_exact(a, b, c, d)


def _incircle_exact(a, b, c, d):
    adx, ady = a[0] - d[0], a[1] - d[1]
    bdx, bdy = b[0] - d[0], b[1] - d[1]
    cdx, cdy = c[0] - d[0], c[1] - d[1]
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = (alift * (bdx * cdy - cdx * bdy)
           + blift * (cdx * ady - adx * cdy)
           + clift * (adx * bdy - bdx * ady))
    return _sign(det)


def in_circumcircle(a, b, c, d):
    """True when d is strictly inside the circle through the non-collinear a, b, c."""
    a, b, c, d = _exact(a), _exact(b), _exact(c), _exact(d)
    o = _orient_exact(a, b, c)
    if o == 0:
        raise ValueError("a, b, c are collinear: no circumcircle")
    return _incircle_exact(a, b, c, d) * o > 0


def segments_cross(a, b, c, d):
    """True when the segments ab and cd cross properly: their interiors meet in exactly one point
    that is an endpoint of neither (touching, overlapping or shared endpoints do not count)."""
    a, b, c, d = _exact(a), _exact(b), _exact(c), _exact(d)
    return (_orient_exact(a, b, c) * _orient_exact(a, b, d) < 0
            and _orient_exact(c, d, a) * _orient_exact(c, d, b) < 0)


# ----------------------------------------------------------------------------------------------
# Exact coordinates of a whole point set
# ----------------------------------------------------------------------------------------------
class ExactPoints:
    """Points of ``xy`` as exact integers ``X = Fraction(x) * D`` with one power of two ``D``.

    Converted lazily (``pts[i]`` gives ``(X, Y)``) so that huge point sets cost only for the
    points actually looked at.
    """

    def __init__(self, xy):
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise ValueError(f"xy must have shape (n, 2), got {xy.shape}")
        if not np.isfinite(xy).all():
            raise ValueError("xy must be finite")
        self.xy = xy
        flat = xy[xy != 0]
        if len(flat):
            _, e = np.frexp(flat)  # x = f * 2**e with 0.5 <= |f| < 1, so x * 2**(53 - e) is an integer
            self.shift = max(0, int((53 - e).max()))
        else:
            self.shift = 0
        self.D = 1 << self.shift
        self._cache = {}

    def __len__(self):
        return len(self.xy)

    def _convert(self, v):
        f = Fraction(float(v))
        scaled = f * self.D
        assert scaled.denominator == 1, (v, self.shift)
        return scaled.numerator

    def __getitem__(self, i):
        i = int(i)
        p = self._cache.get(i)
        if p is None:
            p = (self._convert(self.xy[i, 0]), self._convert(self.xy[i, 1]))
            self._cache[i] = p
        return p

    def fraction(self, i):
        X, Y = self[i]
        return Fraction(X, self.D), Fraction(Y, self.D)


def exact_points(xy):
    return ExactPoints(xy)


# ----------------------------------------------------------------------------------------------
# Convex hull with collinear boundary points
# ----------------------------------------------------------------------------------------------
def convex_hull(xy, pts=None):
    """Indices of all points on the convex hull boundary, counter-clockwise, starting at the
    lexicographically smallest point; points in the middle of hull edges are included.

    Raises ValueError when all points are collinear (there is no 2D hull).
    """
    pts = pts if pts is not None else ExactPoints(xy)
    n = len(pts)
    if n < 3:
        raise ValueError("fewer than 3 points")
    # Sort lexicographically by exact (x, y); doubles compare exactly, so sort on the floats.
    xy = pts.xy
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    sorted_xy = xy[order]
    if ((sorted_xy[1:] == sorted_xy[:-1]).all(axis=1)).any():
        raise ValueError("duplicate points")
    if n > 2000:
        order = order[_maybe_on_hull(xy)[order]]

    # Andrew's monotone chain keeping collinear points: pop only on a strict clockwise turn.
    def chain(indices):
        out = []
        for i in indices:
            p = pts[i]
            while len(out) >= 2 and _orient_exact(pts[out[-2]], pts[out[-1]], p) < 0:
                out.pop()
            out.append(int(i))
        return out

    lower = chain(order)
    upper = chain(order[::-1])
    hull = lower[:-1] + upper[:-1]
    if len(set(hull)) != len(hull):
        # Happens only when every point is on one line (the chains retrace each other).
        raise ValueError("all points are collinear")
    if all(_orient_exact(pts[hull[0]], pts[hull[1]], pts[k]) == 0 for k in hull[2:]):
        raise ValueError("all points are collinear")
    return hull


def _maybe_on_hull(xy):
    """Conservative float prefilter (Akl-Toussaint): False only for points that are certainly
    strictly inside the polygon of the extreme points in 8 directions, so certainly not on the
    hull. A point is dropped only when its float orientation against every polygon edge exceeds
    an error bound 10^4 times larger than the worst rounding error of that float expression."""
    keep = np.ones(len(xy), dtype=bool)
    x, y = xy[:, 0], xy[:, 1]
    extremes = []
    for key in (x, x + y, y, y - x, -x, -x - y, -y, x - y):  # counter-clockwise directions
        extremes.append(int(np.argmax(key)))
    poly = []
    for e in extremes:
        if not poly or poly[-1] != e:
            poly.append(e)
    if len(poly) > 1 and poly[0] == poly[-1]:
        poly.pop()
    if len(set(poly)) < 3:
        return keep
    inside = np.ones(len(xy), dtype=bool)
    for q in range(len(poly)):
        a, b = xy[poly[q]], xy[poly[(q + 1) % len(poly)]]
        ux, uy = b[0] - a[0], b[1] - a[1]
        px, py = x - a[0], y - a[1]
        det = ux * py - uy * px
        bound = 1e-12 * (abs(ux) * np.abs(py) + abs(uy) * np.abs(px)) + 1e-12 * (
            abs(ux) + abs(uy)) * (np.abs(px) + np.abs(py)) + 1e-300
        inside &= det > bound
    return ~inside


def hull_mask(xy, pts=None):
    """Boolean mask of the points on the convex hull boundary (collinear ones included)."""
    mask = np.zeros(len(xy), dtype=bool)
    mask[convex_hull(xy, pts)] = True
    return mask


# ----------------------------------------------------------------------------------------------
# Circumcircle candidates (float prefilter, conservative)
# ----------------------------------------------------------------------------------------------
def _circumcircle_boxes(pts, triangles):
    """For each triangle a float centre and a Chebyshev radius that surely contains the whole
    circumcircle. The centre is computed exactly (rational) and only then rounded."""
    centres = np.empty((len(triangles), 2))
    radii = np.empty(len(triangles))
    for t, (i, j, k) in enumerate(triangles):
        ax, ay = pts[i]
        bx, by = pts[j]
        cx, cy = pts[k]
        bx, by, cx, cy = bx - ax, by - ay, cx - ax, cy - ay
        d = 2 * (bx * cy - by * cx)
        if d == 0:
            raise AssertionError(f"triangle {t} {tuple(map(int, (i, j, k)))} is degenerate")
        b2, c2 = bx * bx + by * by, cx * cx + cy * cy
        ux = cy * b2 - by * c2  # centre relative to a is (ux, uy) / d
        uy = bx * c2 - cx * b2
        D = pts.D
        try:
            fux, fuy = ux / (d * D), uy / (d * D)  # correctly rounded int / int
            cxf = pts.xy[i, 0] + fux
            cyf = pts.xy[i, 1] + fuy
            r = float(np.hypot(fux, fuy))
        except OverflowError:
            cxf, cyf, r = 0.0, 0.0, np.inf
        with np.errstate(over="ignore", invalid="ignore"):
            margin = 1e-9 * (abs(cxf) + abs(cyf) + r) + 1e-300
            centres[t] = (cxf, cyf)
            radii[t] = r * (1 + 1e-9) + margin
    return centres, radii


def _candidates(pts, triangles, tree=None):
    centres, radii = _circumcircle_boxes(pts, triangles)
    if tree is None:
        tree = cKDTree(pts.xy)
    finite = np.isfinite(radii) & np.isfinite(centres).all(axis=1)
    result = [None] * len(triangles)
    idx = np.flatnonzero(finite)
    if len(idx):
        lists = tree.query_ball_point(centres[idx], radii[idx], p=np.inf)
        for t, lst in zip(idx, lists):
            result[t] = lst
    everything = list(range(len(pts)))
    for t in np.flatnonzero(~finite):
        result[t] = everything
    return result


def _certainly_outside(xy, i, j, k, o, cand):
    """Float in-circle determinant for the candidate rows ``cand`` (numpy), with an error bound
    about 1000 times Shewchuk's static bound: True where the point is certainly not strictly
    inside (the sign is certain and negative, or on the circle is impossible to tell: then the
    point stays a candidate). Products near underflow keep the point a candidate."""
    det, permanent = float_incircle(xy[i], xy[j], xy[k], xy[cand])
    with np.errstate(all="ignore"):
        safe = np.isfinite(permanent) & (permanent > 1e-250)
        return safe & (det * o < -1e-12 * permanent)


def float_incircle(a, b, c, p):
    """Floating-point in-circle determinant of (a, b, c, p) and its permanent (the sum of the
    absolute values of its terms, which scales its rounding error); numpy arrays broadcast.
    Only for filters: a sign is trusted where |det| is far above a small multiple of the
    permanent, everything else is decided exactly."""
    with np.errstate(all="ignore"):
        ad, bd, cd = a - p, b - p, c - p
        adx, ady = ad[..., 0], ad[..., 1]
        bdx, bdy = bd[..., 0], bd[..., 1]
        cdx, cdy = cd[..., 0], cd[..., 1]
        alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
        det = (alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy)
               + clift * (adx * bdy - bdx * ady))
        permanent = ((np.abs(bdx * cdy) + np.abs(cdx * bdy)) * alift
                     + (np.abs(cdx * ady) + np.abs(adx * cdy)) * blift
                     + (np.abs(adx * bdy) + np.abs(bdx * ady)) * clift)
    return det, permanent


def _strictly_inside_count(pts, tri, candidates, stop_at_first=False, float_filter=True):
    """Number of candidate points strictly inside the circumcircle of ``tri`` (exact decision;
    the float filter only drops points that are certainly outside)."""
    i, j, k = (int(v) for v in tri)
    a, b, c = pts[i], pts[j], pts[k]
    o = _orient_exact(a, b, c)
    if float_filter and len(candidates) > 8:
        cand = np.asarray(candidates, dtype=np.int64)
        candidates = cand[~_certainly_outside(pts.xy, i, j, k, o, cand)].tolist()
    count = 0
    first = None
    for p in candidates:
        if p == i or p == j or p == k:
            continue
        if _incircle_exact(a, b, c, pts[p]) * o > 0:
            count += 1
            if first is None:
                first = p
            if stop_at_first:
                break
    return count, first


def brute_force_orders(xy, triangles, prefilter=None, pts=None):
    """Order of each triangle: the number of points of ``xy`` strictly inside its circumcircle.

    Exact. With ``prefilter`` (default: when ``n * m`` is large) only the points in a conservative
    float box around the circumcircle are tested; without it every point is tested.
    """
    pts = pts if pts is not None else ExactPoints(xy)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    n, m = len(pts), len(triangles)
    if prefilter is None:
        prefilter = n * m > 20000
    if prefilter:
        cands = _candidates(pts, triangles)
    else:
        everything = range(n)
        cands = [everything] * m
    return np.array([_strictly_inside_count(pts, t, c, float_filter=prefilter)[0]
                     for t, c in zip(triangles, cands)], dtype=np.int64)


# ----------------------------------------------------------------------------------------------
# Full check of a triangulation
# ----------------------------------------------------------------------------------------------
def check_triangulation(xy, triangles, require_delaunay=True, pts=None):
    """Assert that ``triangles`` is a triangulation of all points ``xy`` (and Delaunay).

    Checks, all exact:
    - shape and index range, three distinct vertices per triangle;
    - every triangle counter-clockwise and non-degenerate;
    - each directed edge used at most once; each undirected edge by one triangle (boundary) or two
      with opposite orientation (interior);
    - the boundary edges are exactly the edges of the convex hull polygon whose vertices are all
      points on the hull boundary (collinear ones included), traversed counter-clockwise;
    - the total area equals the hull area (with the edge conditions this excludes overlaps:
      the triangles then cover every hull point exactly once);
    - for small inputs additionally no two edges cross properly (explicit pairwise test);
    - every input point is a vertex, and m = 2n - h - 2 (h = points on the hull boundary);
    - with ``require_delaunay``: no point strictly inside any circumcircle.

    Returns a dict with ``hull`` (indices, CCW) and ``h``.
    """
    pts = pts if pts is not None else ExactPoints(xy)
    n = len(pts)
    tris = np.asarray(triangles)
    assert tris.ndim == 2 and tris.shape[1] == 3, f"triangles must be (m, 3), got {tris.shape}"
    assert np.issubdtype(tris.dtype, np.integer), f"triangles dtype {tris.dtype} is not integer"
    m = len(tris)
    assert m > 0, "no triangles"
    assert tris.min() >= 0 and tris.max() < n, "vertex index out of range"
    tris = tris.astype(np.int64)
    assert ((tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2])
            & (tris[:, 0] != tris[:, 2])).all(), "a triangle repeats a vertex"

    # Orientation and area (twice the area, scaled by D**2).
    area2 = 0
    for t, (i, j, k) in enumerate(tris.tolist()):
        a, b, c = pts[i], pts[j], pts[k]
        cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        assert cross > 0, (f"triangle {t} ({i}, {j}, {k}) is "
                           f"{'degenerate' if cross == 0 else 'clockwise'}")
        area2 += cross

    # Edge structure.
    directed = {}
    for t, (i, j, k) in enumerate(tris.tolist()):
        for e in ((i, j), (j, k), (k, i)):
            assert e not in directed, (f"directed edge {e} used by triangles {directed[e]} and {t}"
                                       " (overlap or inconsistent orientation)")
            directed[e] = t
    boundary = {e for e in directed if (e[1], e[0]) not in directed}

    hull = convex_hull(None, pts)
    h = len(hull)
    hull_edges = {(hull[q], hull[(q + 1) % h]) for q in range(h)}
    missing = hull_edges - boundary
    extra = boundary - hull_edges
    assert not missing and not extra, (
        f"boundary edges differ from the convex hull: {len(missing)} hull edge(s) missing "
        f"(e.g. {sorted(missing)[:3]}), {len(extra)} non-hull boundary edge(s) "
        f"(e.g. {sorted(extra)[:3]})")

    hull_area2 = 0
    for q in range(h):
        (x0, y0), (x1, y1) = pts[hull[q]], pts[hull[(q + 1) % h]]
        hull_area2 += x0 * y1 - x1 * y0
    assert area2 == hull_area2, (f"total triangle area {Fraction(area2, 2 * pts.D ** 2)} != hull "
                                 f"area {Fraction(hull_area2, 2 * pts.D ** 2)} (overlap or gap)")

    used = np.zeros(n, dtype=bool)
    used[tris.reshape(-1)] = True
    assert used.all(), (f"{int((~used).sum())} input point(s) are not vertices, e.g. "
                        f"{np.flatnonzero(~used)[:5].tolist()}")
    assert m == 2 * n - h - 2, f"Euler: m = {m} but 2n - h - 2 = {2 * n - h - 2} (n={n}, h={h})"

    if m <= 60:
        edges = sorted({tuple(sorted(e)) for e in directed})
        for p in range(len(edges)):
            for q in range(p + 1, len(edges)):
                (a, b), (c, d) = edges[p], edges[q]
                if len({a, b, c, d}) == 4:
                    assert not (_orient_exact(pts[a], pts[b], pts[c])
                                * _orient_exact(pts[a], pts[b], pts[d]) < 0
                                and _orient_exact(pts[c], pts[d], pts[a])
                                * _orient_exact(pts[c], pts[d], pts[b]) < 0), \
                        f"edges {edges[p]} and {edges[q]} cross"

    if require_delaunay:
        cands = _candidates(pts, tris)
        for t, (tri, c) in enumerate(zip(tris, cands)):
            count, first = _strictly_inside_count(pts, tri, c, stop_at_first=True)
            assert count == 0, (f"triangle {t} {tuple(tri.tolist())} is not Delaunay: point "
                                f"{first} is strictly inside its circumcircle")
    return {"hull": hull, "h": h}


# ----------------------------------------------------------------------------------------------
# The specific Delaunay triangulation of docs/data-model.md (symbolic perturbation)
# ----------------------------------------------------------------------------------------------
def _det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def perturbed_inside(a, b, c, d):
    """True when d is inside the circumcircle of the non-collinear a, b, c under the symbolic
    perturbation of the lifting map in which the lexicographically larger point (by (x, y)) is
    perturbed (raised) more: point p lifts to x^2 + y^2 + eps_p with eps_p >> eps_q for p > q.

    The lifted determinant I = det[[x, y, x^2 + y^2 + eps, 1]] (rows a, b, c, d) is, for
    counter-clockwise a, b, c, positive exactly when d is inside. It is linear in the eps; its
    coefficient of eps_k is the cofactor of row k, column 2. The sign of I is the sign of the
    unperturbed value, else of the first non-zero coefficient taken from the largest point down.
    Never "on the circle": the coefficient of eps_d is -orient(a, b, c) != 0.
    """
    rows = [_exact(p) for p in (a, b, c, d)]
    o = _orient_exact(*rows[:3])
    if o == 0:
        raise ValueError("a, b, c are collinear: no circumcircle")
    s = _incircle_exact(*rows)  # sign of I for rows a, b, c, d (same sign convention)
    if s == 0:
        for k in sorted(range(4), key=lambda k: rows[k], reverse=True):
            others = [[r[0], r[1], 1] for q, r in enumerate(rows) if q != k]
            cof = (-1) ** (k + 2) * _det3(others)
            if cof != 0:
                s = _sign(cof)
                break
    return s * o > 0


def check_perturbed_delaunay(xy, triangles, pts=None):
    """Assert that every interior edge of the (valid) triangulation is locally Delaunay under the
    symbolic perturbation of :func:`perturbed_inside`. For a valid triangulation this holds for
    exactly one triangulation: the lower hull of the perturbed lifted points."""
    pts = pts if pts is not None else ExactPoints(xy)
    tris = np.asarray(triangles).tolist()
    apex = {}
    for i, j, k in tris:
        apex[(i, j)] = k
        apex[(j, k)] = i
        apex[(k, i)] = j
    for (i, j), k in apex.items():
        if i < j and (j, i) in apex:
            l = apex[(j, i)]
            assert not perturbed_inside(pts[i], pts[j], pts[k], pts[l]), (
                f"edge ({i}, {j}) is not locally Delaunay under the symbolic perturbation: apex {l} "
                f"is inside the perturbed circumcircle of ({i}, {j}, {k}); points "
                f"{[tuple(xy[v]) for v in (i, j, k, l)]}")


# ----------------------------------------------------------------------------------------------
# Local minima from the definition
# ----------------------------------------------------------------------------------------------
def local_minima_bruteforce(z, triangles, exclude_hull=None):
    """Mask of local minima by the definition in docs/data-model.md.

    A vertex v (one that appears in a triangle) is a local minimum when every TIN neighbour u
    satisfies ``(z[u], u) > (z[v], v)``. ``exclude_hull`` is an optional boolean mask of vertices
    (hull vertices) that never count.
    """
    z = [float(v) for v in np.asarray(z, dtype=np.float64)]
    n = len(z)
    neighbours = {}
    for tri in np.asarray(triangles).tolist():
        for a in tri:
            s = neighbours.setdefault(a, set())
            s.update(b for b in tri if b != a)
    result = np.zeros(n, dtype=bool)
    for v, nbrs in neighbours.items():
        key = (z[v], v)
        if all((z[u], u) > key for u in nbrs):
            result[v] = True
    if exclude_hull is not None:
        result &= ~np.asarray(exclude_hull, dtype=bool)
    return result


def canonical_triangles(triangles):
    """Set of triangles as tuples rotated to start at the smallest index (orientation kept)."""
    out = set()
    for a, b, c in np.asarray(triangles).tolist():
        if a <= b and a <= c:
            out.add((a, b, c))
        elif b <= a and b <= c:
            out.add((b, c, a))
        else:
            out.add((c, a, b))
    return out
