#!/usr/bin/python3
"""Picture of a low-stabbing TIN beside the Delaunay TIN of the same clustered points.

Writes docs/images/stabbing-clustered.png: points sampled from the point density of a real
terrain sample (as in bench_stabbing.py), the Delaunay TIN and the heuristic's TIN
(``core.minstabbing``, METHOD = heuristic), each with the stabs that attain its stabbing number
drawn in red and their crossed edges in red too.

Uses the plugin staged in build/plugins (``make build``).

Usage: /usr/bin/python3 tests/benchmarks/stabbing_pictures.py [--n 400] [--seed 3]
       [--dataset kinzel_springs_vip_mountain]
"""
import argparse
import io
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_stabbing import clustered, density_image  # noqa: E402 (also puts the plugin on the path)
from optimal_tin import core  # noqa: E402

IMAGES = Path(__file__).resolve().parents[2] / "docs" / "images"


def panel(ax, tin, title):
    from matplotlib.collections import LineCollection
    xy, edges = tin.xy, tin.edges
    ax.add_collection(LineCollection(xy[edges], colors="0.55", linewidths=0.4))
    (xv, vertical), (yv, horizontal) = tin.stab_loads
    top = tin.stabbing_number
    for values, loads, axis in ((xv, vertical, 0), (yv, horizontal, 1)):
        for g in np.flatnonzero(loads == top):
            s = 0.5 * (values[g] + values[g + 1])
            side = xy[edges, axis] < s
            hit = edges[side[:, 0] != side[:, 1]]
            ax.add_collection(LineCollection(xy[hit], colors="#c0392b", linewidths=0.9))
            if axis == 0:
                ax.axvline(s, color="#c0392b", linewidth=1.2, linestyle="--")
            else:
                ax.axhline(s, color="#c0392b", linewidth=1.2, linestyle="--")
    ax.plot(xy[:, 0], xy[:, 1], ".", color="k", markersize=1.5)
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def main():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--dataset", default="kinzel_springs_vip_mountain")
    args = parser.parse_args()
    xy = clustered(density_image(args.dataset, 64), args.n, args.seed)
    points = core.prepare_points(xy, np.zeros(len(xy)))
    dt = core.delaunay(points)
    low = core.minstabbing(points, method=core.METHOD_HEURISTIC)
    r = low.report
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.6))
    panel(axes[0], dt, f"Delaunay TIN: stabbing number {dt.stabbing_number}")
    panel(axes[1], low, f"minstabbing (heuristic, from {r.start}): {r.stabbing_number} "
                        f"(lower bound {r.lower_bound})")
    fig.suptitle(f"{args.n} points sampled from the point density of {args.dataset}; "
                 "dashed: the lines crossing the most edges", fontsize=10)
    fig.tight_layout()
    IMAGES.mkdir(parents=True, exist_ok=True)
    out = IMAGES / "stabbing-clustered.png"
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=100)
    from PIL import Image  # a 64-colour palette keeps the PNG small
    Image.open(buffer).convert("RGB").quantize(64).save(out, optimize=True)
    print(f"wrote {out}: Delaunay {dt.stabbing_number}, heuristic {r.stabbing_number}, "
          f"bound {r.lower_bound}")


if __name__ == "__main__":
    main()
