#!/usr/bin/python3
"""Stabbing-number benchmark: the exact method's reach, the heuristic's gap to the optimum on
clustered instances (Alvarez, Fekete & Schmidt, Figures 7-8), and the heuristic's speed.

A script, not a test; ``make bench-stabbing`` runs it on the plugin staged in build/plugins.

Clustered instances, as in the paper: points sampled from a density image. The image is the
point density of a real terrain sample (default kinzel_springs_vip_mountain: "very important
points" of a mountain, dense along ridges and valleys), a ``--bins`` x ``--bins`` histogram of
its x, y; a point picks a pixel with probability proportional to its count and a uniform
position inside it (seeded, one seed per instance).

Sections (``--only exact|heuristic``; both by default):

  exact      clustered n = 10, 20, ... (``--sizes``), ``--instances`` per size (30 as in the
             paper), METHOD = exact with TIME_LIMIT ``--time-limit`` (60 s): solved count, mean
             and max seconds, mean optimum; for the solved ones, the gap to the optimum of the
             heuristic (METHOD = heuristic: best of flipping from Delaunay / the BER start / the
             reduced-edge program), of the Delaunay TIN and of the minimum-weight triangulation
             (the optimal order-(n-3) TIN for least length, i.e. the exact MWT) -- mean and max.
             Stops after the first size where not every instance was solved.
  heuristic  uniform and clustered points, n = 1e3 .. 1e6 (``--big``): METHOD = heuristic,
             seconds, microseconds per point, stabbing number of the Delaunay TIN, of each start
             and of the result, the bridge lower bound; our Delaunay time on the same points as the
             baseline of the ratio.

Every measurement is printed and appended as one JSON object to docs/benchmarks/stabbing.jsonl
(``--jsonl`` to change, ``--quick`` for a short run that appends nothing unless asked).
"""
import argparse
import datetime
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from bench_common import git_commit

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "build" / "plugins"))
from optimal_tin import core  # noqa: E402
from optimal_tin.core import _native  # noqa: E402

TERRAIN = REPO / ".." / "shared" / "data" / "terrain"
JSONL = REPO / "docs" / "benchmarks" / "stabbing.jsonl"


def density_image(dataset, bins):
    """(counts (bins, bins), x edges, y edges) of a terrain sample's point density."""
    path = next((TERRAIN / dataset).glob("*.xyz"))
    xy = np.loadtxt(path, usecols=(0, 1))
    counts, xe, ye = np.histogram2d(xy[:, 0], xy[:, 1], bins=bins)
    return counts, xe, ye


def clustered(image, n, seed):
    """n distinct points sampled from the density image (unit square coordinates)."""
    counts, _, _ = image
    bins = counts.shape[0]
    p = (counts / counts.sum()).ravel()
    rng = np.random.default_rng(seed)
    while True:
        cell = rng.choice(len(p), size=n, p=p)
        xy = (np.stack([cell // bins, cell % bins], axis=1) + rng.random((n, 2))) / bins
        if len(np.unique(xy, axis=0)) == n:
            return xy


def uniform(n, seed):
    return np.random.default_rng(seed).random((n, 2))


def points(xy):
    return core.prepare_points(xy, np.zeros(len(xy)))


class Bench:
    def __init__(self, args):
        self.args = args
        self.jsonl = args.jsonl or (None if args.quick else JSONL)
        self.base = {"run_id": datetime.datetime.now().strftime("%Y-%m-%dT%H:%M:%S"),
                     "date": datetime.date.today().isoformat(), "cores": os.cpu_count(),
                     "host": platform.node(), "commit": git_commit()}
        self.image = density_image(args.dataset, args.bins)

    def record(self, rec):
        rec = {**rec, **self.base}
        print(json.dumps(rec), flush=True)
        if self.jsonl:
            with open(self.jsonl, "a") as out:
                out.write(json.dumps(rec) + "\n")

    def exact(self):
        a = self.args
        print(f"\nExact method on clustered instances ({a.dataset} density, {a.instances} per "
              f"size, TIME_LIMIT {a.time_limit:g} s)")
        print(f"{'n':>4} {'solved':>7} {'mean s':>8} {'max s':>8} {'opt':>6} "
              f"{'heur gap':>10} {'Del gap':>10} {'MWT gap':>10}")
        for n in a.sizes:
            times, optima, gaps = [], [], {"heuristic": [], "delaunay": [], "mwt": []}
            solved = 0
            for i in range(a.instances):
                xy = clustered(self.image, n, seed=1000 * n + i)
                pts = points(xy)
                t0 = time.perf_counter()
                tin = core.minstabbing(pts, method=core.METHOD_EXACT, time_limit=a.time_limit)
                times.append(time.perf_counter() - t0)
                if not tin.optimal:
                    continue
                solved += 1
                opt = tin.report.stabbing_number
                optima.append(opt)
                heur = core.minstabbing(pts, method=core.METHOD_HEURISTIC,
                                        time_limit=a.time_limit)
                gaps["heuristic"].append(heur.report.stabbing_number - opt)
                gaps["delaunay"].append(tin.report.delaunay_stabbing_number - opt)
                if n <= a.mwt_max:
                    mwt = core.orderk(pts, k=n - 3, objective=core.OBJECTIVE_LENGTH)
                    if mwt.optimal:
                        gaps["mwt"].append(mwt.stabbing_number - opt)

            def stat(v):
                return (float(np.mean(v)), int(np.max(v))) if v else (None, None)
            rec = {"section": "exact", "dataset": f"clustered:{a.dataset}", "n": n,
                   "instances": a.instances, "solved": solved, "time_limit_s": a.time_limit,
                   "mean_s": float(np.mean(times)), "max_s": float(np.max(times)),
                   "mean_optimum": float(np.mean(optima)) if optima else None}
            for key, v in gaps.items():
                rec[f"{key}_gap_mean"], rec[f"{key}_gap_max"] = stat(v)
                rec[f"{key}_gap_count"] = len(v)
            self.record(rec)

            def fmt(key):
                m, x = rec[f"{key}_gap_mean"], rec[f"{key}_gap_max"]
                return f"{m:5.2f}/{x:<3d}" if m is not None else f"{'-':>9}"
            print(f"{n:4d} {solved:4d}/{a.instances:<2d} {rec['mean_s']:8.2f} {rec['max_s']:8.2f} "
                  f"{rec['mean_optimum'] or 0:6.2f} {fmt('heuristic'):>10} {fmt('delaunay'):>10} "
                  f"{fmt('mwt'):>10}", flush=True)
            if solved < a.instances:
                break

    def heuristic(self):
        a = self.args
        print("\nHeuristic (METHOD = heuristic): speed and stabbing numbers")
        print(f"{'points':>10} {'n':>8} {'s':>8} {'us/pt':>7} {'x Del':>7} {'Delaunay':>9} "
              f"{'result':>7} {'bound':>6}  starts")
        for kind in ("uniform", "clustered"):
            for n in a.big:
                xy = uniform(n, 7) if kind == "uniform" else clustered(self.image, n, 7)
                pts = points(xy)
                t0 = time.perf_counter()
                _native.delaunay(pts.xy)
                base = time.perf_counter() - t0
                t0 = time.perf_counter()
                tin = core.minstabbing(pts, method=core.METHOD_HEURISTIC,
                                       time_limit=a.time_limit)
                wall = time.perf_counter() - t0
                r = tin.report
                rec = {"section": "heuristic", "dataset": kind, "n": n, "wall_s": wall,
                       "us_per_point": 1e6 * wall / n, "ratio": wall / base,
                       "baseline": "delaunay", "baseline_s": base,
                       "delaunay_stabbing": r.delaunay_stabbing_number,
                       "stabbing": r.stabbing_number, "bridge_bound": r.bridge_bound,
                       "lower_bound": r.lower_bound, "start": r.start,
                       "candidates": r.candidates, "optimal": r.optimal}
                self.record(rec)
                starts = ", ".join(f"{k} {v}" for k, v in r.candidates.items())
                print(f"{kind:>10} {n:8d} {wall:8.2f} {rec['us_per_point']:7.1f} "
                      f"{rec['ratio']:7.1f} {r.delaunay_stabbing_number:9d} "
                      f"{r.stabbing_number:7d} {r.bridge_bound:6d}  {starts}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=("exact", "heuristic"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--dataset", default="kinzel_springs_vip_mountain")
    parser.add_argument("--bins", type=int, default=64)
    parser.add_argument("--instances", type=int, default=30)
    parser.add_argument("--sizes", type=lambda s: [int(v) for v in s.split(",")],
                        default=[10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 120, 140])
    parser.add_argument("--big", type=lambda s: [int(float(v)) for v in s.split(",")],
                        default=[1000, 10_000, 100_000, 1_000_000])
    parser.add_argument("--mwt-max", type=int, default=60)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--jsonl")
    args = parser.parse_args()
    if args.quick:
        args.instances, args.sizes, args.big = 5, [10, 20, 30], [1000, 10_000]
    bench = Bench(args)
    print(f"Stabbing benchmark {bench.base['run_id']}, commit {bench.base['commit']}, "
          f"{os.cpu_count()} cores")
    if args.only in (None, "exact"):
        bench.exact()
    if args.only in (None, "heuristic"):
        bench.heuristic()


if __name__ == "__main__":
    main()
