#!/usr/bin/python3
"""Pictures of the fewest-minima order-k TIN beside the Delaunay TIN of a real terrain sample.

Writes docs/images/orderk-<dataset>.png (whole sample) and docs/images/orderk-<dataset>-crop.png
(a window around where most Delaunay minima disappear). Each has two panels: the Delaunay TIN
and the optimal order-k TIN (``core.orderk``, objective fewest local minima, hull vertices not
counted), rendered as shaded relief of the TIN itself (every triangle coloured by its mean
height, hypsometric tint, times the hillshade of its facet normal, light from the north-west
at 45 degrees), with light edge lines; the local minima as red dots. In the order-k panel the
edges that are not Delaunay edges are drawn in blue. PNGs are quantized to stay small.

Uses the plugin staged in build/plugins (``make build``).

Usage: /usr/bin/python3 tests/benchmarks/orderk_pictures.py [--dataset kinzel_springs_vip_mountain]
       [--k 4] [--window N (the N points nearest a random point, for large samples)] [--seed 1]
       [--crop 0.3 (side of the crop as a fraction of the sample's extent; 0 = none)]
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

from bench_common import save_palette_png

REPO = Path(__file__).resolve().parents[2]
PLUGINS = REPO / "build" / "plugins"
TERRAIN = REPO / ".." / "shared" / "data" / "terrain"
IMAGES = REPO / "docs" / "images"
MAX_BYTES = 400 * 1024


def import_core():
    sys.path.insert(0, str(PLUGINS))
    for attempt in range(20):
        try:
            from optimal_tin import core
            from optimal_tin.core import _native  # noqa: F401
            return core
        except ImportError as exc:  # a build in progress: wait and retry
            if attempt == 19:
                raise
            print(f"(import failed: {exc}; retrying in 30 s)", file=sys.stderr)
            for name in [m for m in sys.modules if m.startswith("optimal_tin")]:
                del sys.modules[name]
            time.sleep(30)


def load(core, name, window, seed):
    path = sorted((TERRAIN / name).glob("*.xyz"))[0]
    data = np.loadtxt(path, dtype=np.float64, ndmin=2)[:, :3]
    if window and window < len(data):
        from scipy.spatial import cKDTree
        rng = np.random.default_rng(seed)
        centre = data[rng.integers(len(data)), :2]
        _, idx = cKDTree(data[:, :2]).query(centre, k=window)
        data = data[np.sort(idx)]
    return core.prepare_points(data[:, :2], data[:, 2], duplicates=core.DUPLICATES_LOWEST)


def shaded_colors(xy, z, triangles, z_range, azimuth=315.0, altitude=45.0, exaggeration=1.0):
    """RGBA per triangle: hypsometric tint of the mean height times the facet's hillshade."""
    import matplotlib
    p = np.column_stack([xy, z * exaggeration])[triangles]  # (m, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    normal[normal[:, 2] < 0] *= -1
    az, alt = np.radians(azimuth), np.radians(altitude)
    light = np.array([np.cos(alt) * np.sin(az), np.cos(alt) * np.cos(az), np.sin(alt)])
    shade = np.clip(normal @ light, 0.0, 1.0)
    zm = z[triangles].mean(axis=1)
    tint = matplotlib.colormaps["terrain"](
        0.25 + 0.6 * (zm - z_range[0]) / max(z_range[1] - z_range[0], 1e-12))
    rgb = tint[:, :3] * (0.3 + 0.85 * shade)[:, None]
    return np.column_stack([np.clip(rgb, 0, 1), np.ones(len(rgb))])


def edge_keys(triangles, n):
    a = triangles.reshape(-1)
    b = triangles[:, [1, 2, 0]].reshape(-1)
    return np.unique(np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b))


def draw(ax, points, triangles, minima, title, z_range, extra_edges=None, bbox=None,
         edge_width=0.15, dot=6):
    from matplotlib.collections import LineCollection, PolyCollection
    xy, z = points.xy, points.z
    origin = xy.min(axis=0)
    local = xy - origin
    tris = triangles
    if bbox is not None:
        (x0, y0), (x1, y1) = bbox
        c = local[tris]
        keep = ((c[:, :, 0].max(axis=1) >= x0) & (c[:, :, 0].min(axis=1) <= x1)
                & (c[:, :, 1].max(axis=1) >= y0) & (c[:, :, 1].min(axis=1) <= y1))
        tris = tris[keep]
    colors = shaded_colors(local, z, tris, z_range)
    ax.add_collection(PolyCollection(local[tris], facecolors=colors, edgecolors=(0, 0, 0, 0.22),
                                     linewidths=edge_width, antialiased=False))
    if extra_edges is not None and len(extra_edges):
        ax.add_collection(LineCollection(local[extra_edges], colors=(0.1, 0.35, 1.0, 0.9),
                                         linewidths=max(2.5 * edge_width, 0.35)))
    m = local[minima]
    if bbox is not None:
        (x0, y0), (x1, y1) = bbox
        m = m[(m[:, 0] >= x0) & (m[:, 0] <= x1) & (m[:, 1] >= y0) & (m[:, 1] <= y1)]
    ax.scatter(m[:, 0], m[:, 1], s=dot, c="red", edgecolors="black", linewidths=0.4, zorder=3)
    if bbox is not None:
        title += f" ({len(m)} in this view)"
    if bbox is None:
        lo, hi = local.min(axis=0), local.max(axis=0)
    else:
        lo, hi = np.array(bbox[0]), np.array(bbox[1])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=10)


def save_small(fig, path, dpi):
    """Palette PNG under MAX_BYTES (bench_common.save_palette_png)."""
    return save_palette_png(fig, path, dpi, MAX_BYTES, (256, 128, 64, 32), "MEDIANCUT")


def crop_box(points, gone, fraction):
    """A square (local coordinates) of side ``fraction`` of the extent holding the most removed
    Delaunay minima."""
    from scipy.spatial import cKDTree
    local = points.xy - points.xy.min(axis=0)
    extent = local.max(axis=0)
    side = fraction * extent.min()
    where = local[gone] if gone.any() else local
    counts = np.array([len(c) for c in cKDTree(where).query_ball_point(where, side / 2, p=np.inf)])
    centre = where[int(np.argmax(counts))]
    centre = np.clip(centre, side / 2, extent - side / 2)
    return (tuple(centre - side / 2), tuple(centre + side / 2))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dataset", default="kinzel_springs_vip_mountain")
    parser.add_argument("--k", type=int, default=4)
    parser.add_argument("--window", type=int, default=0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--crop", type=float, default=0.3)
    parser.add_argument("--time-limit", type=float, default=120.0)
    parser.add_argument("--out", default=str(IMAGES))
    args = parser.parse_args()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    core = import_core()
    points = load(core, args.dataset, args.window, args.seed)
    t0 = time.perf_counter()
    tin = core.orderk(points, k=args.k, objective=core.OBJECTIVE_MINIMA, hull_minima=False,
                      time_limit=args.time_limit)
    seconds = time.perf_counter() - t0
    r = tin.report
    dt = core.delaunay(points)
    dt_min = np.flatnonzero(dt.local_min)
    opt_min = np.flatnonzero(tin.local_min)
    n = len(points)
    dt_keys = edge_keys(dt.triangles, n)
    opt_edges = np.unique(np.sort(np.concatenate(
        [tin.triangles[:, [0, 1]], tin.triangles[:, [1, 2]], tin.triangles[:, [2, 0]]]), axis=1),
        axis=0)
    new_edges = opt_edges[~np.isin(opt_edges[:, 0].astype(np.int64) * n + opt_edges[:, 1],
                                   dt_keys)]
    z_range = (float(points.z.min()), float(points.z.max()))
    name = args.dataset + (f"-window{args.window}" if args.window else "")
    optimal = "optimal" if r.optimal else "best found (not proven optimal)"
    print(f"{name}: {n} points, k={args.k}: Delaunay {len(dt_min)} local minima, order-{args.k} "
          f"{len(opt_min)} ({optimal}, {seconds:.2f} s), {len(new_edges)} non-Delaunay edges")
    titles = (f"Delaunay TIN: {len(dt_min)} local minima",
              f"{optimal.split(' (')[0].capitalize()} order-{args.k} TIN (fewest minima): "
              f"{len(opt_min)} local minima")
    subtitle = (f"{args.dataset}" + (f" (window of {n} points)" if args.window else
                                     f" ({n} points)")
                + "; shaded relief of the TIN's facets; red: local minima (hull vertices not "
                  f"counted); blue: edges not in the Delaunay TIN")
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    extent = points.xy.max(axis=0) - points.xy.min(axis=0)
    aspect = extent[1] / extent[0]
    views = [("", None)]
    if args.crop:
        gone = dt.local_min & ~tin.local_min
        views.append(("-crop", crop_box(points, gone, args.crop)))
    for suffix, bbox in views:
        if bbox is None:
            width_in, panel_aspect, edge_width, dot = 13.0, aspect, 0.12, 13
        else:
            width_in, panel_aspect, edge_width, dot = 13.0, 1.0, 0.35, 30
        fig, axes = plt.subplots(1, 2, figsize=(width_in, width_in / 2 * panel_aspect + 0.95))
        draw(axes[0], points, dt.triangles, dt_min, titles[0], z_range, bbox=bbox,
             edge_width=edge_width, dot=dot)
        draw(axes[1], points, tin.triangles, opt_min, titles[1], z_range, extra_edges=new_edges,
             bbox=bbox, edge_width=edge_width, dot=dot)
        sub = subtitle if bbox is None else subtitle + (
            f"\ncrop: {bbox[1][0] - bbox[0][0]:.0f} x {bbox[1][1] - bbox[0][1]:.0f} coordinate "
            "units where the most Delaunay minima disappear")
        fig.suptitle(sub, fontsize=8.5, y=0.015, va="bottom")
        fig.subplots_adjust(left=0.01, right=0.99, top=1 - 0.4 / fig.get_figheight(),
                            bottom=0.55 / fig.get_figheight(), wspace=0.03)
        path = out_dir / f"orderk-{name}{suffix}.png"
        size, colors, pixels = save_small(fig, path, dpi=110)
        plt.close(fig)
        print(f"wrote {path} ({size / 1024:.0f} KB, {pixels[0]}x{pixels[1]}, {colors} colours)")


if __name__ == "__main__":
    main()
