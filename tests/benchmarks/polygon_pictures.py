#!/usr/bin/python3
"""Pictures of optimal order-k polygon TINs of real terrain samples, one PNG per polygon and
objective: docs/images/polygon_<polygon>_<objective>.png.

Polygons (from ../shared/data/terrain): the convex hull of the points of a window, shrunk by two
point spacings (so that ring vertices have data near them), with a round bay cut into its east
side and, for autzen, a tilted square hole; rings densified to the sample's median
nearest-neighbour distance (a long boundary edge with points near it only has triangles with
large circles, so large orders); ring vertices take the z of the nearest data point; data points
closer than a quarter spacing to the boundary are left out for the same reason.

  kinzel   kinzel_springs_vip_mountain (irregular VIP sample of a mountain DEM, metres)
  autzen   autzen_urban_lidar (ground LiDAR, feet), with the hole

Each PNG has two panels: the TIN of the smallest order that has one (k0, the reference) and the
order-k TIN (``--k``, default 3, or k0 if larger), both optimal for the objective (``polygon_tin``,
boundary vertices not counted as minima). Faces are tinted by mean height, the boundary is thick,
edges of the order-k TIN not in the reference are blue, local minima are red dots (fewest-minima
objective). Titles give local minima and total edge length (and the objective's value when it is
neither). PNGs are palette-quantized to stay under 150 KB.

Uses the plugin staged in build/plugins (``make build``).

Usage: /usr/bin/python3 tests/benchmarks/polygon_pictures.py [--k 3] [--polygons volcano,kinzel]
       [--out docs/images] [--dpi 90] [--objectives 5,6,7]
"""
import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from bench_common import save_palette_png

REPO = Path(__file__).resolve().parents[2]
PLUGINS = REPO / "build" / "plugins"
TERRAIN = REPO / ".." / "shared" / "data" / "terrain"
IMAGES = REPO / "docs" / "images"
MAX_BYTES = 150 * 1024
SLUGS = {"fewest local minima": "minima", "least total edge length": "length",
         "largest smallest angle": "angle", "smallest largest triangle area": "area",
         "shortest longest edge": "edge", "most convex edges": "convex",
         "smallest largest area ratio of adjacent triangles": "ratio",
         "smallest largest vertex degree": "degree"}


def import_core():
    sys.path.insert(0, str(PLUGINS))
    from optimal_tin import core
    return core


def load(name):
    """(xy, z) of a terrain sample, repeated xy dropped (first kept)."""
    path = sorted((TERRAIN / name).glob("*.xyz"))[0]
    data = np.loadtxt(path, dtype=np.float64, ndmin=2)[:, :3]
    _, first = np.unique(data[:, :2], axis=0, return_index=True)
    data = data[np.sort(first)]
    return data[:, :2], data[:, 2]


def densify(ring, step):
    """Vertices at most ``step`` apart along the closed ring (the given ones kept)."""
    ring = np.asarray(ring, dtype=np.float64)
    if (ring[0] == ring[-1]).all():
        ring = ring[:-1]
    out = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0)):
        parts = max(1, math.ceil(np.hypot(*(b - a)) / step))
        out.append(a + (b - a) * (np.arange(parts) / parts)[:, None])
    return np.concatenate(out)


def window_shape(xy, centre, count, spacing, hole):
    """The convex hull of the ``count`` points nearest ``centre`` (fractions of the extent),
    shrunk by ``spacing`` so that ring vertices have data near them, with a round bay cut into
    its east side and, with ``hole``, a tilted square hole in its west half."""
    import shapely.affinity as sa
    import shapely.geometry as sg
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    _, near = cKDTree(xy).query(lo + (hi - lo) * np.asarray(centre), k=count)
    shape = sg.MultiPoint(xy[near]).convex_hull.buffer(-spacing)
    x0, y0, x1, y1 = shape.bounds
    shape = shape.difference(sg.Point(x1, (y0 + y1) / 2).buffer(0.3 * (y1 - y0), 16))
    if hole:
        side = 0.2 * (y1 - y0)
        square = sg.box(-side / 2, -side / 2, side / 2, side / 2)
        shape = shape.difference(sa.translate(sa.rotate(square, 25), x0 + 0.3 * (x1 - x0),
                                              (y0 + y1) / 2))
    return shape.simplify(0.1 * spacing)


def polygon_points(core, shape, xy, z, step, margin):
    """core.Polygon of a shapely polygon: densified rings, vertex z from the nearest data
    point, the data points inside at least margin * step from the boundary."""
    import shapely.geometry as sg
    from shapely.prepared import prep
    rings = [densify(np.asarray(shape.exterior.coords), step)]
    rings += [densify(np.asarray(h.coords), step) for h in shape.interiors]
    vertices = np.concatenate(rings)
    _, nearest = cKDTree(xy).query(vertices)
    x0, y0, x1, y1 = shape.bounds
    near = np.flatnonzero((xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1))
    inside, boundary = prep(shape), shape.boundary
    keep = near[[inside.contains(sg.Point(p)) and boundary.distance(sg.Point(p)) >= margin * step
                 for p in xy[near]]]
    return core.prepare_polygon(rings[0], rings[1:], xy[keep], z[keep], vertex_z=z[nearest])


# name: (sample, centre of the window as fractions of the extent, points in it, hole?)
POLYGONS = {"kinzel": ("kinzel_springs_vip_mountain", (0.25, 0.2), 1200, False),
            "autzen": ("autzen_urban_lidar", (0.45, 0.3), 2500, True)}


def polygons(core, names):
    """(name, sample, Polygon, step) for each polygon asked for: the boundary is densified to
    the sample's median nearest-neighbour distance."""
    out = []
    for name in names:
        sample, centre, count, hole = POLYGONS[name]
        xy, z = load(sample)
        spacing = float(np.median(cKDTree(xy).query(xy, k=2)[0][:, 1]))
        shape = window_shape(xy, centre, count, 2 * spacing, hole)
        out.append((name, sample, polygon_points(core, shape, xy, z, spacing, margin=0.25),
                    spacing))
    return out


def ring_count(polygon):
    """Each ring's edges run through consecutive vertices: one edge per ring goes back."""
    return int((polygon.boundary[:, 1] < polygon.boundary[:, 0]).sum())


def total_length(tin):
    return math.fsum(tin.edge_lengths)


def edge_keys(triangles, n):
    t = triangles.astype(np.int64)
    a, b = t.reshape(-1), t[:, [1, 2, 0]].reshape(-1)
    return np.unique(np.minimum(a, b) * n + np.maximum(a, b))


def draw(ax, tin, polygon, z_range, title, minima, new_edges=None):
    import matplotlib
    from matplotlib.collections import LineCollection, PolyCollection
    local = tin.xy - tin.xy.min(axis=0)
    zm = tin.z[tin.triangles].mean(axis=1)
    tint = matplotlib.colormaps["terrain"](0.25 + 0.6 * (zm - z_range[0]) /
                                           max(z_range[1] - z_range[0], 1e-12))
    ax.add_collection(PolyCollection(local[tin.triangles], facecolors=tint,
                                     edgecolors=(0, 0, 0, 0.35), linewidths=0.25))
    if new_edges is not None and len(new_edges):
        ax.add_collection(LineCollection(local[new_edges], colors=(0.1, 0.35, 1.0), linewidths=0.6))
    ax.add_collection(LineCollection(local[polygon.boundary], colors="black", linewidths=1.6))
    if minima is not None:
        m = local[minima]
        ax.scatter(m[:, 0], m[:, 1], s=18, c="red", edgecolors="black", linewidths=0.4, zorder=3)
    lo, hi = local.min(axis=0), local.max(axis=0)
    pad = 0.01 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)


def save_small(fig, path, dpi):
    """Palette PNG under MAX_BYTES (bench_common.save_palette_png)."""
    return save_palette_png(fig, path, dpi, MAX_BYTES, (128, 64, 32, 16), "FASTOCTREE")


def describe(core, tin, objective):
    text = f"{int(tin.local_min.sum())} local minima, length {total_length(tin):.0f}"
    if objective not in (core.OBJECTIVE_MINIMA, core.OBJECTIVE_LENGTH):
        text += f", {SLUGS.get(core.OBJECTIVES[objective], 'value')} {tin.report.value:.4g}"
    return text


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--k", type=int, default=3)
    parser.add_argument("--polygons", default="kinzel,autzen")
    parser.add_argument("--out", default=str(IMAGES))
    parser.add_argument("--dpi", type=int, default=90)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--objectives", help="comma-separated OBJECTIVE values (default: all)")
    args = parser.parse_args()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    core = import_core()
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, sample, polygon, step in polygons(core, args.polygons.split(",")):
        k0 = core.smallest_order(polygon, time_limit=args.time_limit)
        k = max(args.k, k0)
        n, nb = len(polygon.z), polygon.num_boundary
        print(f"{name} ({sample}): {nb} boundary vertices (step {step:.1f}) in "
              f"{ring_count(polygon)} ring(s), {n - nb} points inside; smallest order "
              f"with a triangulation {k0}, pictures at k = {k}", flush=True)
        z_range = (float(polygon.z.min()), float(polygon.z.max()))
        objectives = ([int(j) for j in args.objectives.split(",")] if args.objectives
                      else range(len(core.OBJECTIVES)))
        for objective in objectives:
            label = core.OBJECTIVES[objective]
            slug = SLUGS.get(label, label.split()[-1])
            t0 = time.perf_counter()
            try:
                ref = core.polygon_tin(polygon, k0, objective, time_limit=args.time_limit)
                tin = core.polygon_tin(polygon, k, objective, time_limit=args.time_limit)
            except core.NoTriangulationError:  # an InputError too; k >= k0, so a real failure
                raise
            except core.InputError as exc:  # an objective the polygon API does not take
                print(f"  {label}: skipped ({exc})")
                continue
            seconds = time.perf_counter() - t0
            new = edge_keys(tin.triangles, n)
            new = new[~np.isin(new, edge_keys(ref.triangles, n))]
            new_edges = np.column_stack([new // n, new % n])
            minima = objective == core.OBJECTIVE_MINIMA
            fig, axes = plt.subplots(1, 2, figsize=(12, 6.2))
            for ax, t, order, extra in ((axes[0], ref, k0, None), (axes[1], tin, k, new_edges)):
                title = (f"{'optimal' if t.report.optimal else 'best found'} order-{order} TIN: "
                         f"{describe(core, t, objective)}")
                draw(ax, t, polygon, z_range, title,
                     np.flatnonzero(t.local_min) if minima else None, extra)
            fig.suptitle(f"{sample}: polygon TINs optimal for {label}; {nb} boundary vertices, "
                         f"{n - nb} points inside\nblue: edges not in the order-{k0} TIN"
                         + ("; red: local minima (boundary vertices not counted)" if minima
                            else ""), fontsize=8.5, y=0.01, va="bottom")
            fig.subplots_adjust(left=0.01, right=0.99, top=0.95, bottom=0.07, wspace=0.03)
            path = out_dir / f"polygon_{name}_{slug}.png"
            size, _, pixels = save_small(fig, path, args.dpi)
            plt.close(fig)
            shown = path.relative_to(REPO) if path.is_relative_to(REPO) else path
            proven = "optimal" if ref.report.optimal and tin.report.optimal else "NOT all optimal"
            print(f"  {label}: k={k0} {describe(core, ref, objective)} | k={k} "
                  f"{describe(core, tin, objective)} ({proven}, {seconds:.1f} s) -> {shown} "
                  f"({size / 1024:.0f} KB, {pixels[0]}x{pixels[1]})", flush=True)


if __name__ == "__main__":
    main()
