"""Hypothesis strategies for point sets, aimed at degeneracies.

Every strategy yields a float64 array ``(n, 2)`` of distinct points, ``n >= 3``, not all collinear
(duplicate rejection and the collinear error are tested separately). The structure (sizes, scales,
offsets) is drawn by hypothesis; the bulk randomness comes from a numpy generator seeded by a drawn
integer, so every example is reproducible from the values hypothesis prints.

``STRATEGIES`` maps a name to each strategy; ``point_sets`` is their union without
``astronomic`` (magnitudes where float lengths and areas over/underflow).
"""
import os

import numpy as np
from hypothesis import strategies as st

import oracle

MAX_POINTS = 400

#: Radii whose circles centred at a lattice point carry many lattice points
#: (5: 12, 25: 20, 65: 36, 325: 60, 1105: 108).
LATTICE_RADII = (5, 25, 65, 325, 1105)

UTM_X, UTM_Y = 600000.0, 5000000.0  # about the magnitude of UTM coordinates

seeds = st.integers(0, 2**32 - 1)

#: Multiplies every ``max_examples`` (environment OPTIMAL_TIN_EXAMPLES, default 1): e.g. 20 for a
#: long bug hunt, 0.2 for a quick smoke run.
EXAMPLES_SCALE = float(os.environ.get("OPTIMAL_TIN_EXAMPLES", "1"))


def examples(n):
    """``n`` examples scaled by OPTIMAL_TIN_EXAMPLES (at least 1)."""
    return max(1, int(round(n * EXAMPLES_SCALE)))


def dedupe(xy, rng=None):
    """Distinct rows (first occurrence kept), optionally shuffled."""
    xy = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
    _, first = np.unique(xy, axis=0, return_index=True)
    xy = xy[np.sort(first)]
    if rng is not None:
        xy = xy[rng.permutation(len(xy))]
    return xy


def spans_area(xy):
    """At least 3 points and not all on one line (exact)."""
    if len(xy) < 3:
        return False
    pts = oracle.ExactPoints(xy)
    a, b = pts[0], pts[1]
    return any(oracle._orient_exact(a, b, pts[k]) != 0 for k in range(2, len(pts)))


def _valid(strategy):
    return strategy.filter(spans_area)


def _grid_indices(draw, rng, max_side=25):
    nx = draw(st.integers(2, max_side))
    ny = draw(st.integers(2, max(2, min(max_side, MAX_POINTS // nx))))
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    ij = np.stack([i.ravel(), j.ravel()], axis=1)
    keep = rng.random(len(ij)) < draw(st.sampled_from([1.0, 1.0, 0.9, 0.6, 0.3]))
    for _ in range(draw(st.integers(0, 3))):  # rectangular holes
        x0, y0 = rng.integers(0, nx), rng.integers(0, ny)
        w, h = rng.integers(1, max(2, nx // 2)), rng.integers(1, max(2, ny // 2))
        keep &= ~((ij[:, 0] >= x0) & (ij[:, 0] < x0 + w) & (ij[:, 1] >= y0) & (ij[:, 1] < y0 + h))
    return ij[keep]


@st.composite
def _integer_grids(draw):
    """Exact integer grids (all cells cocircular), random subsets and rectangular holes."""
    rng = np.random.default_rng(draw(seeds))
    ij = _grid_indices(draw, rng)
    sx = draw(st.sampled_from([1, 1, 2, 5, 10]))
    sy = draw(st.sampled_from([sx, sx, 1, 3]))
    ox, oy = draw(st.integers(-1000, 1000)), draw(st.integers(-1000, 1000))
    return dedupe(ij * np.array([sx, sy]) + np.array([ox, oy]), rng)


@st.composite
def _scaled_grids(draw):
    """Grids with an awkward spacing (0.1, 1/3, ...) computed in floating point, so the cells
    are cocircular only up to rounding; optionally at UTM magnitudes."""
    rng = np.random.default_rng(draw(seeds))
    ij = _grid_indices(draw, rng).astype(np.float64)
    s = draw(st.sampled_from([0.1, 1 / 3, 0.3, 0.7, 1e-3, 2 / 3, 5.0]))
    if draw(st.booleans()):
        x0 = UTM_X + draw(st.integers(0, 10000)) + draw(st.sampled_from([0.0, 0.1, 0.5]))
        y0 = UTM_Y + draw(st.integers(0, 10000)) + draw(st.sampled_from([0.0, 0.3, 0.25]))
    else:
        x0, y0 = 0.0, 0.0
    xy = np.stack([x0 + ij[:, 0] * s, y0 + ij[:, 1] * s], axis=1)
    return dedupe(xy, rng)


@st.composite
def _collinear_heavy(draw):
    """Most points on a few exact lines (integer base + integer multiples of an integer
    direction), or on float lines (direction 0.1, 1/3: collinear only up to rounding)."""
    rng = np.random.default_rng(draw(seeds))
    k = draw(st.integers(1, 4))
    exact = draw(st.booleans())
    parts = []
    for _ in range(k):
        base = rng.integers(-50, 50, size=2)
        direction = rng.integers(-5, 6, size=2)
        if not direction.any():
            direction = np.array([1, 0])
        t = np.unique(rng.integers(-60, 60, size=draw(st.integers(2, 60))))
        if exact:
            parts.append(base + t[:, None] * direction)
        else:
            f = draw(st.sampled_from([0.1, 1 / 3, 0.7]))
            parts.append(base + (t[:, None] * f) * direction)
    extra = draw(st.integers(0 if k > 1 else 1, 3))
    parts.append(rng.integers(-80, 80, size=(extra, 2)))
    xy = np.concatenate(parts).astype(np.float64)
    if draw(st.booleans()):
        xy = xy + np.array([UTM_X, UTM_Y])  # integers: exact
    return dedupe(xy, rng)


def lattice_circle(r):
    """All integer points on the circle x^2 + y^2 = r^2."""
    pts = []
    for a in range(-r, r + 1):
        b2 = r * r - a * a
        b = int(round(b2 ** 0.5))
        for bb in {b, -b}:
            if bb * bb == b2:
                pts.append((a, bb))
    return np.array(sorted(set(pts)), dtype=np.int64)


_CIRCLES = {r: lattice_circle(r) for r in LATTICE_RADII}


@st.composite
def _cocircular(draw):
    """Exact lattice points on circles with many lattice points (radius 5, 25, 65, 325, 1105),
    several circles (concentric or not), random subsets, optionally the centre, optionally scaled
    by a power of two and shifted to UTM magnitudes (both exact)."""
    rng = np.random.default_rng(draw(seeds))
    parts = []
    for _ in range(draw(st.integers(1, 3))):
        r = draw(st.sampled_from(LATTICE_RADII))
        c = _CIRCLES[r]
        if draw(st.booleans()):
            c = c[rng.random(len(c)) < draw(st.sampled_from([0.5, 0.8]))]
        centre = np.zeros(2, dtype=np.int64) if draw(st.booleans()) else rng.integers(-500, 500, 2)
        parts.append(c + centre)
        if draw(st.booleans()):
            parts.append(centre[None, :])
    if draw(st.booleans()):  # a small grid too: more cocircular quadruples
        parts.append(np.stack(np.meshgrid(np.arange(-5, 6), np.arange(-5, 6)), -1).reshape(-1, 2) * 5)
    xy = np.concatenate(parts).astype(np.float64)
    xy = xy * draw(st.sampled_from([1.0, 1.0, 0.5, 2.0 ** -20, 2.0 ** 20]))
    if draw(st.booleans()):
        shifted = xy + np.array([UTM_X, UTM_Y])
        assert np.array_equal(shifted - np.array([UTM_X, UTM_Y]), xy), "shift not exact"
        xy = shifted
    return dedupe(xy, rng)


@st.composite
def _ulp_perturbed(draw):
    """Grids (integer, scaled, or at UTM magnitude) with some coordinates moved by 1-2 ulps
    (np.nextafter): nearly cocircular and nearly collinear quadruples everywhere."""
    rng = np.random.default_rng(draw(seeds))
    ij = _grid_indices(draw, rng, max_side=20).astype(np.float64)
    s = draw(st.sampled_from([1.0, 0.1, 1 / 3, 5.0]))
    off = draw(st.sampled_from([(0.0, 0.0), (UTM_X, UTM_Y), (1e9, -1e9)]))
    xy = np.stack([off[0] + ij[:, 0] * s, off[1] + ij[:, 1] * s], axis=1)
    mask = rng.random(xy.shape) < draw(st.sampled_from([0.1, 0.3, 0.6]))
    steps = rng.integers(1, 3, size=xy.shape)
    towards = np.where(rng.random(xy.shape) < 0.5, -np.inf, np.inf)
    for _ in range(2):
        move = mask & (steps > 0)
        xy[move] = np.nextafter(xy[move], towards[move])
        steps -= 1
    return dedupe(xy, rng)


@st.composite
def _clustered(draw):
    """A few tight Gaussian clusters far apart (huge aspect between local and global scale)."""
    rng = np.random.default_rng(draw(seeds))
    k = draw(st.integers(1, 5))
    sigma = draw(st.sampled_from([1e-2, 1e-4, 1e-6, 1e-8]))
    spread = draw(st.sampled_from([1.0, 1000.0]))
    off = draw(st.sampled_from([(0.0, 0.0), (UTM_X, UTM_Y)]))
    n = draw(st.integers(3, MAX_POINTS))
    centres = rng.random((k, 2)) * spread
    which = rng.integers(0, k, n)
    xy = np.asarray(off) + centres[which] + rng.normal(0, sigma * spread, (n, 2))
    return dedupe(xy, rng)


@st.composite
def _extreme_scales(draw):
    """Tiny (1e-9) and huge (1e9) scales: uniform points, or a grid multiplied by the scale."""
    rng = np.random.default_rng(draw(seeds))
    scale = draw(st.sampled_from([1e-9, 2.0 ** -30, 1e9, 2.0 ** 30, 1e-12, 1e12]))
    if draw(st.booleans()):
        xy = _grid_indices(draw, rng, max_side=15).astype(np.float64) * scale
    else:
        xy = rng.random((draw(st.integers(3, MAX_POINTS)), 2)) * scale
    if draw(st.booleans()):
        xy = xy + scale * draw(st.sampled_from([1.0, 1000.0]))
    return dedupe(xy, rng)


@st.composite
def _astronomic(draw):
    """Scales where the in-circle determinant over- or underflows in floating point (1e+-150,
    1e+-300, subnormal): the exact fallback must decide. Kept out of ``point_sets`` because
    float lengths and areas are meaningless there."""
    rng = np.random.default_rng(draw(seeds))
    scale = draw(st.sampled_from([1e150, 1e-150, 1e300, 1e-300, 2.0 ** -1060, 1e306]))
    kind = draw(st.sampled_from(["grid", "uniform", "circle"]))
    if kind == "grid":
        xy = _grid_indices(draw, rng, max_side=12).astype(np.float64) * scale
    elif kind == "circle":
        xy = _CIRCLES[draw(st.sampled_from(LATTICE_RADII[:3]))].astype(np.float64) * scale
    else:
        xy = rng.random((draw(st.integers(3, 200)), 2)) * scale
    # The largest magnitudes the input checks accept (|coordinate| <= 2^1022, where differences
    # cannot overflow): a circle of radius 65 at 1e306 would be refused.
    largest = np.abs(xy).max(initial=0.0)
    if largest > 2.0 ** 1021:
        xy = xy * (2.0 ** 1021 / largest)
    return dedupe(xy, rng)


@st.composite
def _uniform(draw):
    rng = np.random.default_rng(draw(seeds))
    n = draw(st.integers(3, MAX_POINTS))
    xy = rng.random((n, 2))
    if draw(st.booleans()):
        xy = xy * 1000.0 + np.array([UTM_X, UTM_Y])
    return dedupe(xy, rng)


@st.composite
def _tiny_sets(draw):
    """3 to 8 points with small integer coordinates: every small degenerate configuration."""
    n = draw(st.integers(3, 8))
    pts = draw(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3)), min_size=n, max_size=n,
                        unique=True))
    return dedupe(np.array(pts, dtype=np.float64))


STRATEGIES = {
    "integer_grid": _valid(_integer_grids()),
    "scaled_grid": _valid(_scaled_grids()),
    "collinear_heavy": _valid(_collinear_heavy()),
    "cocircular": _valid(_cocircular()),
    "ulp_perturbed": _valid(_ulp_perturbed()),
    "clustered": _valid(_clustered()),
    "extreme_scale": _valid(_extreme_scales()),
    "uniform": _valid(_uniform()),
    "tiny": _valid(_tiny_sets()),
    "astronomic": _valid(_astronomic()),
}

integer_grids = STRATEGIES["integer_grid"]
scaled_grids = STRATEGIES["scaled_grid"]
collinear_heavy = STRATEGIES["collinear_heavy"]
cocircular = STRATEGIES["cocircular"]
ulp_perturbed = STRATEGIES["ulp_perturbed"]
clustered = STRATEGIES["clustered"]
extreme_scales = STRATEGIES["extreme_scale"]
uniform = STRATEGIES["uniform"]
tiny_sets = STRATEGIES["tiny"]
astronomic = STRATEGIES["astronomic"]

#: Union of the strategies with float-meaningful magnitudes (all but ``astronomic``).
point_sets = st.one_of(*(s for name, s in STRATEGIES.items() if name != "astronomic"))


@st.composite
def _large_grids(draw):
    """Bigger grids (up to 60 x 60) in the degenerate variants above: exact, awkward spacing at
    UTM magnitude, or 1-ulp perturbed; with holes."""
    rng = np.random.default_rng(draw(seeds))
    nx, ny = draw(st.integers(20, 60)), draw(st.integers(20, 60))
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    ij = np.stack([i.ravel(), j.ravel()], axis=1).astype(np.float64)
    keep = rng.random(len(ij)) < draw(st.sampled_from([1.0, 0.8]))
    for _ in range(draw(st.integers(0, 4))):
        c, r = rng.random(2) * [nx, ny], rng.random() * min(nx, ny) / 4
        keep &= np.hypot(ij[:, 0] - c[0], ij[:, 1] - c[1]) > r  # round holes
    ij = ij[keep]
    kind = draw(st.sampled_from(["exact", "utm", "ulp"]))
    if kind == "exact":
        xy = ij * draw(st.sampled_from([1.0, 5.0, 0.25]))
    elif kind == "utm":
        s = draw(st.sampled_from([0.1, 1 / 3, 5.0]))
        xy = np.stack([UTM_X + ij[:, 0] * s, UTM_Y + ij[:, 1] * s], axis=1)
    else:
        xy = ij * draw(st.sampled_from([1.0, 0.1]))
        move = rng.random(xy.shape) < 0.3
        xy[move] = np.nextafter(xy[move], np.where(rng.random(xy.shape) < 0.5, -np.inf, np.inf)[move])
    return dedupe(xy, rng)


large_grids = _valid(_large_grids())
