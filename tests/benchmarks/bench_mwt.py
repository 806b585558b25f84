#!/usr/bin/python3
"""Minimum-weight triangulation benchmark: Haas (SoCG 2018) Tables 1 and 2, the TSPLIB run, and
speed and memory against our Delaunay in the same run.

A script, not a test; ``make bench-mwt`` runs it on the plugin staged in build/plugins. Every
measurement runs ``core.mwt`` in its own subprocess under /usr/bin/time (the peak resident memory
is that process's alone, Python and numpy included; the child also reports the growth of its
own high-water mark over its RSS before the call, the pipeline's share).

Sections (``--only tables|tsplib|speed``; all by default):

  tables  uniform points in the unit square, n = 10 .. 1e6 (``--table-sizes``), 25 instances per
          size up to 1e4 as in the paper, fewer above (``--big-instances``, default 3 at 1e5 and
          1 at 1e6): edges passing the diamond test, visited neighbours per point (mean, max),
          queries whose dead sectors covered all of 2 pi (Table 1); possible and certain edges
          after LMT and LMT+ (LMT+ run everywhere, as in the paper), simple polygons (faces of
          more than 3 corners; Table 2). Mean and standard deviation, beside the paper's.
  tsplib  every instance in ../shared/data/tsplib (exact duplicates removed, the coordinates
          as written): seconds, faces, non-simple faces, OPTIMAL; the total time.
  speed   uniform and normal (sigma 1) points at 1e4, 1e5, 1e6 (1e7 with ``--huge``): wall, the
          stage split, microseconds per point, peak memory per point, and our Delaunay of the
          same points as the baseline of the ratio; THREADS = 1 and 2 (``--speed-sizes``,
          ``--speed-kinds``, ``--speed-threads`` to pick, e.g. ``1e7``, ``uniform``, ``2``).

Each measurement is printed and appended as one JSON object to docs/benchmarks/mwt.jsonl
(``--jsonl`` to change; ``--quick`` for a short run that appends nothing unless asked).
"""
import argparse
import datetime
import glob
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import git_commit, status_mib

REPO = Path(__file__).resolve().parents[2]
PLUGINS = REPO / "build" / "plugins"
TSPLIB = REPO / ".." / "shared" / "data" / "tsplib"
JSONL = REPO / "docs" / "benchmarks" / "mwt.jsonl"
PYTHON = "/usr/bin/python3"

#: Haas, Table 1 (edges passing the diamond test, mean) and Table 2 (LMT and LMT+ possible and
#: certain edges, simple polygons), uniform points, 25 instances per size.
PAPER = {
    10: dict(edges=36.16, possible=3.8, possible_plus=3.72, certain=19.32, certain_plus=19.32,
             polygons=0.68),
    100: dict(edges=882.8, possible=84.04, possible_plus=74.56, certain=251.48,
              certain_plus=252.28, polygons=10.52),
    1000: dict(edges=10731.7, possible=1150.32, possible_plus=1031.96, certain=2540,
               certain_plus=2548.04, polygons=128),
    10_000: dict(edges=1.1316e5, possible=12637, possible_plus=11271.76, certain=25193.44,
                 certain_plus=25287.56, polygons=1367.08),
    100_000: dict(edges=1.15e6, possible=1.2941e5, possible_plus=1.1523e5, certain=2.5129e5,
                  certain_plus=2.5227e5, polygons=13819.44),
    1_000_000: dict(edges=1.1562e7, possible=1.3044e6, possible_plus=1.1617e6,
                    certain=2.5098e6, certain_plus=2.5194e6, polygons=1.3904e5),
    10_000_000: dict(edges=1.1579e8, possible=1.3074e7, possible_plus=1.1645e7,
                     certain=2.5088e7, certain_plus=2.5184e7, polygons=1.3931e6),
}


def points(spec):
    import numpy as np
    if spec["kind"] == "tsplib":
        xy, inside = [], False
        with open(spec["path"]) as f:
            for line in f:
                line = line.strip()
                if line.startswith("NODE_COORD_SECTION"):
                    inside = True
                elif line.startswith("EOF"):
                    break
                elif inside and line:
                    xy.append([float(v) for v in line.split()[1:3]])
        return np.unique(np.array(xy), axis=0)
    rng = np.random.default_rng(spec["seed"])
    if spec["kind"] == "normal":
        return rng.normal(0.0, 1.0, size=(spec["n"], 2))
    return rng.random((spec["n"], 2))


def child(spec_json):
    """One measurement: core.mwt (and optionally our Delaunay) on one point set, JSON out."""
    spec = json.loads(spec_json)
    sys.path.insert(0, str(PLUGINS))
    import numpy as np
    from optimal_tin import core
    from optimal_tin.core import _native
    xy = points(spec)
    pts = core.prepare_points(xy, np.zeros(len(xy)))
    del xy
    before = status_mib("VmRSS")
    t0 = time.perf_counter()
    tin = core.mwt(pts, lmt_plus=spec.get("lmt_plus", True), threads=spec.get("threads", 0),
                   lmt_plus_always=spec.get("lmt_plus_always", False))
    wall = time.perf_counter() - t0
    peak = status_mib("VmHWM")
    r = tin.report
    out = dict(n=len(pts), wall_s=wall, rss_before_mib=before, vmhwm_mib=peak,
               total_length=r.total_length, optimal=r.optimal, lower_bound=r.lower_bound,
               integer_program_faces=len(r.integer_program_faces),
               stats={k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.stats.items()})
    if spec.get("delaunay"):
        best = None
        for _ in range(3):
            t0 = time.perf_counter()
            _native.delaunay(pts.xy)
            best = min(best or 1e99, time.perf_counter() - t0)
        out["delaunay_s"] = best
    print(json.dumps(out), flush=True)


def run_child(spec, timeout=3600):
    """(child's JSON, peak RSS in MiB of the child under /usr/bin/time)."""
    fd, usage = tempfile.mkstemp(prefix="bench_mwt_time_")
    os.close(fd)
    try:
        proc = subprocess.run(["/usr/bin/time", "-q", "-f", "%M", "-o", usage, PYTHON, __file__,
                               "--child", json.dumps(spec)], capture_output=True, text=True,
                              timeout=timeout)
        if proc.returncode != 0:
            raise RuntimeError(f"child failed ({spec}): {proc.stderr[-2000:]}")
        with open(usage) as f:
            peak_kib = int(f.read().split()[-1])
        return json.loads(proc.stdout.strip().splitlines()[-1]), peak_kib / 1024.0
    finally:
        os.unlink(usage)


def mean_sd(values):
    import numpy as np
    v = np.asarray(values, dtype=float)
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


class Bench:
    def __init__(self, args):
        self.args = args
        self.jsonl = args.jsonl or (None if args.quick else JSONL)
        self.base = {"run_id": datetime.datetime.now().strftime("%Y-%m-%dT%H:%M:%S"),
                     "date": datetime.date.today().isoformat(), "cores": os.cpu_count(),
                     "host": platform.node(), "commit": git_commit()}

    def record(self, rec):
        rec = {**rec, **self.base}
        if self.jsonl:
            with open(self.jsonl, "a") as out:
                out.write(json.dumps(rec) + "\n")

    def tables(self):
        a = self.args
        print("\nTables 1 and 2 (uniform points; ours mean +- sd, paper's mean in brackets)")
        print(f"{'n':>9} {'inst':>4} {'diamond edges':>26} {'nbrs mean':>9} {'nbrs max':>8} "
              f"{'full dead':>9} {'possible LMT':>22} {'possible LMT+':>22} {'certain LMT':>22} "
              f"{'certain LMT+':>22} {'faces':>18} {'s':>6}", flush=True)
        for n in a.table_sizes:
            count = a.instances if n <= 10_000 else (a.big_instances if n <= 100_000 else 1)
            # LMT+ everywhere: its figures are the paper's (by default it runs only where the
            # plain skeleton leaves a face that is not simple).
            runs = [run_child(dict(kind="uniform", n=n, seed=[2018, n, i],
                                   lmt_plus_always=True))[0]
                    for i in range(count)]
            st = [r["stats"] for r in runs]
            cols = {"edges": [s["diamond_edges"] for s in st],
                    "nbrs_mean": [s["diamond_neighbours_mean"] for s in st],
                    "nbrs_max": [s["diamond_neighbours_max"] for s in st],
                    "full_dead": [s["diamond_full_dead"] for s in st],
                    "possible": [s["lmt_possible"] for s in st],
                    "possible_plus": [s["possible_edges"] for s in st],
                    "certain": [s["lmt_certain"] for s in st],
                    "certain_plus": [s["certain_edges"] for s in st],
                    "polygons": [s["simple_polygons"] for s in st]}
            rec = {"section": "tables", "dataset": "uniform", "n": n, "instances": count,
                   "optimal": all(r["optimal"] for r in runs),
                   "wall_s_mean": mean_sd([r["wall_s"] for r in runs])[0],
                   "paper": PAPER.get(n)}
            for key, values in cols.items():
                rec[key + "_mean"], rec[key + "_sd"] = mean_sd(values)
            self.record(rec)
            paper = PAPER.get(n, {})

            def cell(key, width=22):
                m, sd = rec[key + "_mean"], rec[key + "_sd"]
                ref = f" [{paper[key]:.6g}]" if key in paper else ""
                return f"{m:.6g}+-{sd:.3g}{ref}".rjust(width)
            print(f"{n:9d} {count:4d} {cell('edges', 26)} {rec['nbrs_mean_mean']:9.2f} "
                  f"{rec['nbrs_max_mean']:8.1f} {rec['full_dead_mean']:9.1f} {cell('possible')} "
                  f"{cell('possible_plus')} {cell('certain')} {cell('certain_plus')} "
                  f"{cell('polygons', 18)} {rec['wall_s_mean']:6.2f}"
                  + ("" if rec["optimal"] else "  NOT OPTIMAL"), flush=True)

    def tsplib(self):
        files = sorted(glob.glob(str(TSPLIB / "*.tsp")))
        if self.args.quick:
            files = files[:10]
        print(f"\nTSPLIB ({len(files)} instances): one subprocess each; seconds = core.mwt only")
        print(f"{'instance':>10} {'n':>7} {'s':>7} {'faces':>7} {'nonsimple':>9} {'IP':>3} "
              f"{'OPTIMAL':>7} {'length':>16}", flush=True)
        total, solved = 0.0, 0
        for path in files:
            name = os.path.basename(path)[:-4]
            out, peak = run_child(dict(kind="tsplib", path=path), timeout=900)
            total += out["wall_s"]
            solved += out["optimal"]
            st = out["stats"]
            self.record({"section": "tsplib", "dataset": name, "n": out["n"],
                         "wall_s": out["wall_s"], "optimal": out["optimal"],
                         "total_length": out["total_length"], "faces": st["faces"],
                         "nonsimple_faces": st["nonsimple_faces"],
                         "integer_program_faces": out["integer_program_faces"],
                         "peak_rss_mib": peak, "stats": st})
            print(f"{name:>10} {out['n']:7d} {out['wall_s']:7.3f} {st['faces']:7d} "
                  f"{st['nonsimple_faces']:9d} {out['integer_program_faces']:3d} "
                  f"{str(out['optimal']):>7} {out['total_length']:16.6f}", flush=True)
        print(f"TSPLIB total: {total:.2f} s, {solved}/{len(files)} proven optimal")
        self.record({"section": "tsplib_total", "instances": len(files), "wall_s": total,
                     "optimal": solved})

    def speed(self):
        a = self.args
        sizes = [10_000, 100_000] if a.quick else [10_000, 100_000, 1_000_000]
        if a.huge:
            sizes.append(10_000_000)
        if a.speed_sizes:
            sizes = a.speed_sizes
        print("\nSpeed and memory (one subprocess per run; peak = the whole process)")
        print(f"{'dataset':>8} {'n':>9} {'thr':>3} {'wall s':>8} {'us/pt':>7} {'x DT':>6} "
              f"{'peak MiB':>9} {'B/pt':>6} {'sort':>6} {'diam':>6} {'half':>6} {'lmt':>6} "
              f"{'lmt+':>6} {'cert':>6} {'faces':>6} {'OPT':>4}", flush=True)
        for kind in a.speed_kinds:
            for n in sizes:
                for threads in a.speed_threads:
                    out, peak = run_child(dict(kind=kind, n=n, seed=[7, n], threads=threads,
                                               delaunay=threads == a.speed_threads[0]))
                    st = out["stats"]
                    if threads == a.speed_threads[0]:
                        base = out["delaunay_s"]
                    growth = (out["vmhwm_mib"] - out["rss_before_mib"]) * 2**20 / n
                    rec = {"section": "speed", "dataset": kind, "n": n, "threads": threads,
                           "wall_s": out["wall_s"], "us_per_point": 1e6 * out["wall_s"] / n,
                           "baseline": "delaunay", "baseline_s": base,
                           "ratio": out["wall_s"] / base, "peak_rss_mib": peak,
                           "pipeline_bytes_per_point": growth, "optimal": out["optimal"],
                           "stats": st}
                    self.record(rec)
                    print(f"{kind:>8} {n:9d} {threads:3d} {out['wall_s']:8.2f} "
                          f"{rec['us_per_point']:7.2f} {rec['ratio']:6.1f} {peak:9.0f} "
                          f"{growth:6.0f} " + " ".join(
                              f"{st[k]:6.2f}" for k in ("t_sort", "t_diamond", "t_halfedges",
                                                        "t_lmt", "t_lmt_plus", "t_certain",
                                                        "t_faces"))
                          + f" {str(out['optimal']):>4}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child")
    parser.add_argument("--only", choices=("tables", "tsplib", "speed"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--huge", action="store_true", help="also 1e7 points in the speed run")
    parser.add_argument("--speed-sizes", type=lambda s: [int(float(v)) for v in s.split(",")],
                        help="the speed run's sizes instead (e.g. 1e7)")
    parser.add_argument("--speed-kinds", type=lambda s: s.split(","), default=["uniform", "normal"])
    parser.add_argument("--speed-threads", type=lambda s: [int(v) for v in s.split(",")],
                        default=[1, 2])
    parser.add_argument("--instances", type=int, default=25)
    parser.add_argument("--big-instances", type=int, default=3)
    parser.add_argument("--table-sizes", type=lambda s: [int(float(v)) for v in s.split(",")],
                        default=[10, 100, 1000, 10_000, 100_000, 1_000_000])
    parser.add_argument("--jsonl")
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return
    if args.quick:
        args.instances, args.big_instances = 3, 1
        args.table_sizes = [10, 100, 1000, 10_000]
    bench = Bench(args)
    print(f"MWT benchmark {bench.base['run_id']}, commit {bench.base['commit']}, "
          f"{os.cpu_count()} cores")
    if args.only in (None, "tables"):
        bench.tables()
    if args.only in (None, "tsplib"):
        bench.tsplib()
    if args.only in (None, "speed"):
        bench.speed()


if __name__ == "__main__":
    main()
