#!/usr/bin/python3
"""Order-k benchmark: the paper's Tables 1 and 2, fewest local minima on real terrain, and speed.

A script, not a test (never collected by pytest); ``make bench-orderk`` runs it. It uses the
plugin staged in build/plugins (``make build``), copied once at start into a private snapshot so
that a rebuild during the run cannot mix two builds (the snapshot's .so hash is in every record).

Sections (``--only tables|terrain|speed``; all three by default):

  tables   Silveira & van Kreveld, UU-CS-2007-034, section 6, Tables 1 and 2: uniform random
           points in the unit square, n = 1000..5000 step 1000, k = 1..10, ``--runs`` point sets
           per n (default 50; the paper used 200), the same point sets for every k.
           ``_native.orderk_structure`` gives the regions bounded by the fixed edges ("polygons",
           every Delaunay triangle belongs to exactly one, single triangles included), each with
           its size in Delaunay triangles (Table 2) and its components inside (Table 1).
           Interpretation of "average / maximum ..., averaged over 200 runs" (the captions): the
           paper's maxima are fractional (0.03 components at k = 3), so they can only be the
           per-run maximum averaged over the runs. We print
             avg      mean over all polygons of all runs (pooled);
             max      mean over runs of the per-run maximum  (the paper's "maximum");
             max_all  largest per-run maximum over all runs (a true maximum, separately).
           Beside each cell: the paper's value (hard-coded below from the paper's text).
           Time: mean seconds per run of orderk_structure (Delaunay + order-k triangles +
           subdivision), and its ratio to our Delaunay time on the same points.
  terrain  every data set in ../shared/data/terrain (duplicated xy merged, lowest z kept),
           k = 1..8: local minima of the Delaunay TIN, of the flip heuristic
           (``_native.flip_minima_heuristic``, de Kok et al. style, two flips) and of the optimal
           order-k TIN (``orderk``, objective fewest minima), hull vertices not counted (the
           contract's LOCAL_MINIMA), the time of each, the OPTIMAL flag and the number of faces
           solved by the exact integer program. Flags loudly (and exits 1) when optimal >
           heuristic with OPTIMAL set (a bug), or when the result is not order-k.
  speed    uniform points at 1e4, 1e5, 1e6 with the synthetic terrain
           z = sin(6x) + sin(9y + 1) + 0.5 sin(23(x + y)) + 0.05 N(0, 1) (seeded), and the
           402 041-point meuse_floodplain_ahn5m sample; k = 1, 2, 3, 5; both objectives. Each
           measurement runs in its own subprocess under /usr/bin/time (peak RSS of that process
           alone); inside it: ``orderk`` (best wall of ``--repeat``, fewer when a run is long),
           our Delaunay (``_native.delaunay``, same points, best of 3) as the baseline of the
           ratio, the native stage split from ``tin.report.stats``, and (minima objective) the
           flip heuristic's time and minima.

``--quick``: tables with 3 runs at n = 1000, 3000; terrain k = 1..3 on the data sets up to 30 000
points; speed at 1e4, 1e5 (and meuse) with k <= 3, one repetition; nothing appended unless
``--jsonl`` is given. Otherwise each measurement is appended as one JSON object to
docs/benchmarks/orderk.jsonl as soon as it is made (section, dataset, n, k, objective, wall_s,
ratio, baseline, peak_rss_mib, details, run_id, host information).

Usage: /usr/bin/python3 tests/benchmarks/bench_orderk.py [--quick] [--only tables|terrain|speed]
       [--runs 50] [--repeat 3] [--time-limit 120] [--datasets a,b] [--ks 1,2,3] [--jsonl PATH]
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from bench_common import Recorder, git_commit, native_info, status_mib

REPO = Path(__file__).resolve().parents[2]
PLUGINS = REPO / "build" / "plugins"
TERRAIN = REPO / ".." / "shared" / "data" / "terrain"
MEUSE = "meuse_floodplain_ahn5m"
JSONL = REPO / "docs" / "benchmarks" / "orderk.jsonl"
PYTHON = "/usr/bin/python3"
MIB = 1024.0 * 1024.0

# ----------------------------------------------------------------------------------------------
# The paper's reference values (Silveira & van Kreveld, UU-CS-2007-034, section 6), copied from
# its text: (average, maximum) per k = 1..10 for n = 1000, 2000, 3000, 4000, 5000; 200 runs.

PAPER_N = (1000, 2000, 3000, 4000, 5000)
PAPER_TABLE1 = {  # components per polygon
    1: ((0.00, 0.00), (0.00, 0.00), (0.00, 0.00), (0.00, 0.00), (0.00, 0.00)),
    2: ((0.00, 0.00), (0.00, 0.00), (0.00, 0.00), (0.00, 0.00), (0.00, 0.00)),
    3: ((0.00, 0.03), (0.00, 0.03), (0.00, 0.04), (0.00, 0.06), (0.00, 0.07)),
    4: ((0.00, 0.44), (0.00, 0.68), (0.00, 0.80), (0.00, 0.94), (0.00, 0.90)),
    5: ((0.01, 1.15), (0.01, 1.35), (0.01, 1.50), (0.01, 1.53), (0.01, 1.57)),
    6: ((0.05, 2.22), (0.05, 2.63), (0.04, 2.77), (0.04, 2.91), (0.04, 3.13)),
    7: ((0.18, 5.52), (0.17, 6.77), (0.16, 6.82), (0.16, 7.38), (0.16, 7.87)),
    8: ((0.55, 18.95), (0.53, 24.19), (0.52, 29.85), (0.52, 31.28), (0.52, 35.85)),
    9: ((1.45, 61.05), (1.47, 108.70), (1.47, 150.83), (1.52, 205.30), (1.53, 242.75)),
    10: ((3.08, 115.55), (3.33, 225.36), (3.44, 332.13), (3.62, 443.35), (3.72, 552.41)),
}
PAPER_TABLE2 = {  # polygon size in Delaunay triangles
    1: ((1.35, 2.00), (1.35, 2.00), (1.35, 2.00), (1.36, 2.00), (1.35, 2.00)),
    2: ((1.99, 6.82), (1.99, 7.41), (1.99, 7.54), (2.00, 7.63), (2.00, 7.77)),
    3: ((2.84, 12.77), (2.85, 13.84), (2.84, 14.60), (2.85, 15.14), (2.85, 15.59)),
    4: ((4.02, 23.54), (4.04, 25.95), (4.04, 28.02), (4.04, 28.37), (4.04, 29.95)),
    5: ((5.80, 43.97), (5.82, 52.90), (5.83, 54.55), (5.84, 56.25), (5.85, 59.72)),
    6: ((8.63, 91.66), (8.68, 108.55), (8.74, 115.63), (8.74, 123.63), (8.78, 129.58)),
    7: ((13.48, 222.25), (13.56, 263.83), (13.72, 292.36), (13.83, 310.12), (13.86, 337.01)),
    8: ((21.71, 569.40), (22.40, 749.15), (22.76, 980.10), (23.21, 1038.78), (23.41, 1223.43)),
    9: ((34.99, 1294.76), (37.26, 2425.46), (38.32, 3434.07), (39.89, 4716.74),
        (40.58, 5661.38)),
    10: ((49.91, 1755.54), (56.27, 3566.14), (59.04, 5341.94), (62.56, 7195.49),
         (64.77, 9034.72)),
}
PAPER_RUNS = 200


# ----------------------------------------------------------------------------------------------
# The plugin, from a private snapshot of build/plugins.

def _import_core(plugins):
    sys.path.insert(0, str(plugins))
    from optimal_tin import core
    from optimal_tin.core import _native  # noqa: F401
    orderk_api()
    return core


def orderk_api():
    """(orderk, vertex_rank): the core module is ``order_k`` (``orderk`` before 9cea0dc)."""
    import importlib
    for name in ("optimal_tin.core.order_k", "optimal_tin.core.orderk"):
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if hasattr(module, "vertex_rank") and callable(getattr(module, "orderk", None)):
            return module.orderk, module.vertex_rank
    raise ImportError("neither optimal_tin.core.order_k nor optimal_tin.core.orderk has orderk "
                      "and vertex_rank")


def import_core(plugins, attempts=20):
    """Import the façade; a build in progress can leave build/plugins briefly without its
    module: wait 30 s and retry."""
    for attempt in range(attempts):
        try:
            return _import_core(plugins)
        except ImportError as exc:
            if attempt == attempts - 1:
                raise
            print(f"  (import failed: {exc}; retrying in 30 s)", file=sys.stderr, flush=True)
            for name in [m for m in sys.modules if m.startswith("optimal_tin")]:
                del sys.modules[name]
            sys.path.remove(str(plugins))
            time.sleep(30)


def snapshot_plugins(attempts=20):
    """Copy build/plugins/optimal_tin into a temporary folder once the copy imports."""
    for attempt in range(attempts):
        tmp = Path(tempfile.mkdtemp(prefix="bench_orderk_"))
        try:
            shutil.copytree(PLUGINS / "optimal_tin", tmp / "optimal_tin")
            check = subprocess.run(
                [PYTHON, "-c", "import sys; sys.path.insert(0, sys.argv[1]); "
                 "from optimal_tin.core import _native; "
                 "_native.orderk_structure; _native.flip_minima_heuristic; "
                 "import importlib.util as u; "
                 "assert u.find_spec('optimal_tin.core.order_k') or "
                 "u.find_spec('optimal_tin.core.orderk')", str(tmp)],
                capture_output=True, text=True)
            if check.returncode == 0:
                return tmp
            error = check.stderr.strip().splitlines()[-1:] or ["?"]
        except (OSError, shutil.Error) as exc:
            error = [str(exc)]
        shutil.rmtree(tmp, ignore_errors=True)
        if attempt == attempts - 1:
            raise SystemExit(f"build/plugins does not import ({error[0]}): run `make build`")
        print(f"  (build/plugins not importable: {error[0]}; retrying in 30 s)", flush=True)
        time.sleep(30)


# ----------------------------------------------------------------------------------------------
# Data.

def synthetic_terrain(n, seed):
    import numpy as np
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2))
    x, y = xy[:, 0], xy[:, 1]
    z = np.sin(6 * x) + np.sin(9 * y + 1) + 0.5 * np.sin(23 * (x + y)) + 0.05 * rng.normal(size=n)
    return xy, z


def terrain_datasets():
    return sorted(p.parent.name for p in TERRAIN.glob("*/*.xyz"))


def load_terrain(name, core):
    """PointSet of a terrain sample (first .xyz of its folder), duplicated xy merged (lowest z)."""
    import numpy as np
    path = sorted((TERRAIN / name).glob("*.xyz"))[0]
    data = np.loadtxt(path, dtype=np.float64, ndmin=2)[:, :3]
    return core.prepare_points(data[:, :2], data[:, 2], duplicates=core.DUPLICATES_LOWEST)


def best_time(function, repeat):
    best, result = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - t0)
    return best, result


# ----------------------------------------------------------------------------------------------
# Child mode (speed): one measurement in a fresh process, one JSON line on stdout.

def speed_child(spec_json, plugins):
    import numpy as np
    spec = json.loads(spec_json)
    core = import_core(plugins)
    from optimal_tin.core import _native
    orderk, vertex_rank = orderk_api()
    from optimal_tin.core.tin import Tin
    if spec["dataset"] == "uniform":
        xy, z = synthetic_terrain(spec["n"], spec["seed"])
        points = core.prepare_points(xy, z, duplicates=core.DUPLICATES_LOWEST)
        del xy, z
    else:
        points = load_terrain(spec["dataset"], core)
    n, k, objective = len(points), spec["k"], spec["objective"]
    rss_before = status_mib("VmRSS")
    walls, report, value = [], None, None
    budget = spec.get("repeat_budget_s", 20.0)
    for i in range(spec["repeat"]):
        t0 = time.perf_counter()
        tin = orderk(points, k=k, objective=objective, hull_minima=False,
                     time_limit=spec["time_limit"])
        wall = time.perf_counter() - t0
        if not walls or wall < min(walls):
            report = tin.report
            value = report.value
            minima = int(tin.local_min.sum())
            delaunay_minima = int(tin.delaunay_local_min.sum())
        walls.append(wall)
        del tin
        if sum(walls) > budget:
            break
    orderk_peak = status_mib("VmHWM")
    dt_s, (tri, he) = best_time(lambda: _native.delaunay(points.xy), 3)
    out = dict(n=n, merged=points.merged, walls_s=walls, wall_s=min(walls), delaunay_s=dt_s,
               rss_before_mib=rss_before, orderk_vmhwm_mib=orderk_peak,
               value=value, delaunay_value=report.delaunay_value, optimal=report.optimal,
               minima=minima, delaunay_minima=delaunay_minima,
               num_polygons=report.num_polygons,
               max_polygon_triangles=report.max_polygon_triangles,
               max_polygon_components=report.max_polygon_components,
               exact_fallback_faces=report.exact_fallback_faces,
               ilp_faces_not_optimal=sum(1 for f in report.faces if not f["optimal"]),
               stats={key: (round(v, 6) if isinstance(v, float) else v)
                      for key, v in report.stats.items()},
               report_seconds=report.seconds)
    if spec.get("heuristic"):
        rank = vertex_rank(points.z)
        flip_s, (t2, h2) = best_time(
            lambda: _native.flip_minima_heuristic(points.xy, rank, tri, he, k, False), 1)
        out["flip_s"] = flip_s
        out["heuristic_minima"] = int(Tin(points, t2, h2).local_min.sum())
    out["vmhwm_mib"] = status_mib("VmHWM")
    print(json.dumps(out), flush=True)


# ----------------------------------------------------------------------------------------------
# Running a child under /usr/bin/time (its own peak RSS; the kernel would otherwise start a
# direct child's high-water mark at this process's size).

def run_timed(cmd, timeout):
    fd, usage_file = tempfile.mkstemp(prefix="bench_orderk_time_")
    os.close(fd)
    wrapped = ["/usr/bin/time", "-q", "-f", "%M %U %S %e", "-o", usage_file] + list(cmd)
    start = time.perf_counter()
    proc = subprocess.Popen(wrapped, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True, text=True)
    timed_out = False
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(proc.pid, signal.SIGKILL)  # the group of the child started above
        stdout, stderr = proc.communicate()
    wall = time.perf_counter() - start
    usage = None
    try:
        with open(usage_file) as f:
            fields = f.read().split()
        maxrss, user, system, elapsed = fields[-4:]
        usage = {"maxrss_kib": int(maxrss), "user_s": float(user), "sys_s": float(system)}
    except (OSError, ValueError):
        pass
    finally:
        os.unlink(usage_file)
    line = next((ln for ln in reversed(stdout.splitlines()) if ln.startswith("{")), None)
    return dict(rc=proc.returncode, wall=wall, usage=usage, timed_out=timed_out,
                result=json.loads(line) if line else None, stderr=stderr)


# ----------------------------------------------------------------------------------------------

class Bench(Recorder):
    def __init__(self, args, plugins):
        import numpy as np
        self.args = args
        self.plugins = plugins
        self.problems = []  # loud: must never happen
        self.notes = []
        self.count = 0
        self.run_id = datetime.datetime.now().strftime("%Y-%m-%dT%H:%M:%S")
        self.common = {
            "run_id": self.run_id, "date": datetime.date.today().isoformat(),
            "cores": os.cpu_count(), "host": platform.node(), "commit": git_commit(),
            "native_sources_dirty": git_dirty(), "quick": args.quick,
            "python": platform.python_version(), "numpy": np.__version__,
            **native_info(plugins),
        }
        path = Path(args.jsonl) if args.jsonl else (None if args.quick else JSONL)
        self.jsonl = path

    # -- tables -------------------------------------------------------------------------------

    def tables(self):
        import numpy as np
        from optimal_tin.core import _native
        runs = self.args.runs if self.args.runs else (3 if self.args.quick else 50)
        sizes = (1000, 3000) if self.args.quick else PAPER_N
        ks = self.ks(range(1, 11))
        print(f"\n== tables: structure of order-k triangulations of uniform random points in the "
              f"unit square, {runs} runs per cell (the paper: {PAPER_RUNS}) ==", flush=True)
        cells = {}
        for n in sizes:
            acc = {k: dict(comp_sum=0, size_sum=0, polygons=0, comp_max=[], size_max=[],
                           seconds=[], dt_seconds=[], comp_hist={}) for k in ks}
            t_n = time.perf_counter()
            for run in range(runs):
                rng = np.random.default_rng([20070034, n, run])
                xy = rng.random((n, 2))
                dt_s, (tri, _) = best_time(lambda: _native.delaunay(xy), 1)
                for k in ks:
                    a = acc[k]
                    t0 = time.perf_counter()
                    s = _native.orderk_structure(xy, k)
                    a["seconds"].append(time.perf_counter() - t0)
                    a["dt_seconds"].append(dt_s)
                    sizes_k, comp_k = s["region_triangles"], s["region_components"]
                    if int(sizes_k.sum()) != len(tri):
                        self.problem(f"tables n={n} k={k} run {run}: the regions hold "
                                     f"{int(sizes_k.sum())} Delaunay triangles, the Delaunay "
                                     f"TIN has {len(tri)}")
                    a["comp_sum"] += int(comp_k.sum())
                    a["size_sum"] += int(sizes_k.sum())
                    a["polygons"] += len(sizes_k)
                    a["comp_max"].append(int(comp_k.max()))
                    a["size_max"].append(int(sizes_k.max()))
                    for c in comp_k[comp_k > 0].tolist():
                        a["comp_hist"][c] = a["comp_hist"].get(c, 0) + 1
            col = PAPER_N.index(n) if n in PAPER_N else None
            for k in ks:
                a = acc[k]
                cell = dict(
                    avg_components=a["comp_sum"] / a["polygons"],
                    max_components=float(np.mean(a["comp_max"])),
                    max_all_components=max(a["comp_max"]),
                    avg_size=a["size_sum"] / a["polygons"],
                    max_size=float(np.mean(a["size_max"])),
                    max_all_size=max(a["size_max"]),
                    polygons_per_run=a["polygons"] / runs,
                    runs_with_components=sum(1 for c in a["comp_max"] if c > 0),
                    seconds_per_run=float(np.mean(a["seconds"])),
                    delaunay_seconds_per_run=float(np.mean(a["dt_seconds"])))
                cells[n, k] = cell
                paper1 = PAPER_TABLE1[k][col] if col is not None else None
                paper2 = PAPER_TABLE2[k][col] if col is not None else None
                self.record(dict(
                    section="tables", dataset="uniform_unit_square", n=n, k=k, objective=None,
                    wall_s=round(cell["seconds_per_run"], 6),
                    ratio=round(cell["seconds_per_run"] / cell["delaunay_seconds_per_run"], 2),
                    baseline="delaunay", peak_rss_mib=None, runs=runs,
                    **{key: (round(v, 4) if isinstance(v, float) else v)
                       for key, v in cell.items()},
                    components_histogram={str(c): v for c, v in sorted(a["comp_hist"].items())},
                    paper_table1=paper1, paper_table2=paper2, paper_runs=PAPER_RUNS,
                    interpretation="avg: pooled over all polygons of all runs; max: mean over "
                                   "runs of the per-run maximum; max_all: largest per-run max"))
            print(f"  n={n}: {runs} runs in {time.perf_counter() - t_n:.1f} s", flush=True)
        self.print_tables(cells, sizes, ks, runs)

    def print_tables(self, cells, sizes, ks, runs):
        def fmt(a, b, width=16):
            return f"{a:.2f} / {b:.2f}".rjust(width)

        for title, table, key in (
                ("Table 1: components per polygon", PAPER_TABLE1, "components"),
                ("Table 2: polygon size in Delaunay triangles", PAPER_TABLE2, "size")):
            width = 20 if key == "size" else 16
            print(f"\n{title}, avg / max  (ours: {runs} runs; paper: {PAPER_RUNS} runs; avg = "
                  f"over all polygons, max = per-run maximum averaged over the runs)")
            print("  k       " + "".join(f"n={n}".rjust(width) for n in sizes))
            for k in ks:
                ours = "".join(fmt(cells[n, k][f"avg_{key}"], cells[n, k][f"max_{key}"], width)
                               for n in sizes)
                paper = "".join(fmt(*table[k][PAPER_N.index(n)], width) if n in PAPER_N
                                else "-".rjust(width) for n in sizes)
                print(f"  {k:<2} ours " + ours)
                print(f"     paper" + paper)
        print(f"\nlargest per-run maximum over all {runs} runs (components / size)")
        print("  k   " + "".join(f"n={n}".rjust(14) for n in sizes))
        for k in ks:
            print(f"  {k:<3} " + "".join(
                f"{cells[n, k]['max_all_components']} / {cells[n, k]['max_all_size']}".rjust(14)
                for n in sizes))
        print("\ntime per run of orderk_structure, ms (x our Delaunay on the same points)")
        print("  k   " + "".join(f"n={n}".rjust(16) for n in sizes))
        for k in ks:
            print(f"  {k:<3} " + "".join(
                (f"{1e3 * cells[n, k]['seconds_per_run']:.1f} "
                 f"(x{cells[n, k]['seconds_per_run'] / cells[n, k]['delaunay_seconds_per_run']:.0f})"
                 ).rjust(16) for n in sizes))
        flush()

    # -- terrain ------------------------------------------------------------------------------

    def ks(self, default):
        if self.args.ks:
            return sorted({int(k) for k in self.args.ks.split(",")})  # the checks compare k with k - 1
        return list(default)

    def terrain(self):
        from optimal_tin import core
        from optimal_tin.core import _native
        orderk, vertex_rank = orderk_api()
        from optimal_tin.core.tin import Tin
        names = self.args.datasets.split(",") if self.args.datasets else terrain_datasets()
        ks = self.ks(range(1, 4) if self.args.quick else range(1, 9))
        limit = self.args.time_limit
        print(f"\n== terrain: local minima (hull vertices not counted), fewest-minima objective, "
              f"orderk time_limit {limit:.0f} s (integer programs) ==", flush=True)
        rows = []
        for name in names:
            points = load_terrain(name, core)
            n = len(points)
            if self.args.quick and n > 30_000:
                self.note(f"--quick: {name} ({n} points) skipped")
                continue
            dt_s, (tri, he) = best_time(lambda: _native.delaunay(points.xy), 3)
            dtin = Tin(points, tri, he)
            dt_minima = int(dtin.local_min.sum())
            rank = vertex_rank(points.z)
            print(f"\n{name}: {n} points ({points.merged} duplicates merged), Delaunay "
                  f"{dt_s:.3f} s, {dt_minima} local minima", flush=True)
            print(f"  {'k':>2} {'heur':>7} {'opt':>7} {'opt-heur':>8} {'heur_s':>7} "
                  f"{'opt_s':>8} {'x DT':>7} {'OPT':>5} {'ILP faces':>9} {'regions':>8} "
                  f"{'max size':>8} {'max comp':>8}", flush=True)
            previous = None
            for k in ks:
                flip_s, (t2, h2) = best_time(
                    lambda: _native.flip_minima_heuristic(points.xy, rank, tri, he, k, False), 1)
                htin = Tin(points, t2, h2)
                heur = int(htin.local_min.sum())
                heur_order = int(htin.order.max())
                t0 = time.perf_counter()
                tin = orderk(points, k=k, objective=0, hull_minima=False, time_limit=limit)
                opt_s = time.perf_counter() - t0
                r = tin.report
                opt = int(tin.local_min.sum())
                opt_order = int(Tin(points, tin.triangles).order.max())
                not_optimal = [f for f in r.faces if not f["optimal"]]
                flags = []
                if opt != r.value:
                    self.problem(f"{name} k={k}: report.value {r.value} but the TIN has {opt} "
                                 "local minima")
                if int(r.delaunay_value) != dt_minima:
                    self.problem(f"{name} k={k}: report.delaunay_value {r.delaunay_value}, "
                                 f"our Delaunay TIN has {dt_minima}")
                if heur_order > k:
                    self.problem(f"{name} k={k}: the flip heuristic's TIN has a triangle of "
                                 f"order {heur_order}")
                if opt_order > k:
                    self.problem(f"{name} k={k}: the optimal TIN has a triangle of order "
                                 f"{opt_order}")
                if opt > heur:
                    if r.optimal:
                        self.problem(f"{name} k={k}: OPTIMAL {opt} local minima > flip heuristic "
                                     f"{heur}")
                        flags.append("OPT>HEUR!")
                    else:
                        self.note(f"{name} k={k}: not proven optimal ({len(not_optimal)} "
                                  f"integer-program face(s) stopped: "
                                  f"{not_optimal[0]['message'] if not_optimal else '?'}, "
                                  f"largest {max(f['delaunay_triangles'] for f in not_optimal) if not_optimal else '?'} "
                                  f"Delaunay triangles) and worse than the heuristic: "
                                  f"{opt} > {heur}")
                        flags.append("worse than heuristic (not optimal)")
                if not_optimal:
                    flags.append(f"{len(not_optimal)} face(s) not exact: "
                                 f"{not_optimal[0]['message'][:90]}")
                if previous is not None and opt > previous[1] and r.optimal and previous[2]:
                    self.problem(f"{name}: optimal minima rise from {previous[1]} at k="
                                 f"{previous[0]} to {opt} at k={k}")
                elif previous is not None and opt > previous[1]:
                    flags.append(f"> k={previous[0]}")
                if opt > dt_minima:
                    self.problem(f"{name} k={k}: optimal {opt} > Delaunay {dt_minima}")
                previous = (k, opt, r.optimal)
                stats = {key: (round(v, 6) if isinstance(v, float) else v)
                         for key, v in r.stats.items()}
                rec = dict(section="terrain", dataset=name, n=n, k=k, objective=0,
                           wall_s=round(opt_s, 4), ratio=round(opt_s / dt_s, 1),
                           baseline="delaunay", peak_rss_mib=None,
                           delaunay_s=round(dt_s, 5), delaunay_minima=dt_minima,
                           heuristic_minima=heur, heuristic_s=round(flip_s, 4),
                           optimal_minima=opt, optimal=r.optimal,
                           exact_fallback_faces=r.exact_fallback_faces,
                           ilp_faces_not_optimal=len(not_optimal),
                           ilp_largest_face=max((f["delaunay_triangles"] for f in r.faces),
                                                default=0),
                           num_polygons=r.num_polygons,
                           max_polygon_triangles=r.max_polygon_triangles,
                           max_polygon_components=r.max_polygon_components,
                           ilp_messages_not_optimal=[f["message"] for f in not_optimal[:5]],
                           merged=points.merged, time_limit_s=limit, stats=stats,
                           flags=flags)
                self.record(rec)
                rows.append(rec)
                print(f"  {k:2d} {heur:7d} {opt:7d} {opt - heur:8d} {flip_s:7.3f} {opt_s:8.2f} "
                      f"{opt_s / dt_s:7.0f} {'yes' if r.optimal else 'NO':>5} "
                      f"{r.exact_fallback_faces:9d} {r.num_polygons:8d} "
                      f"{r.max_polygon_triangles:8d} {r.max_polygon_components:8d}  "
                      f"{' '.join(flags)}", flush=True)
                del tin, htin
        if rows:
            self.print_terrain_summary(rows)

    def print_terrain_summary(self, rows):
        names = sorted({r["dataset"] for r in rows}, key=lambda s: [r["dataset"] for r in
                                                                     rows].index(s))
        ks = sorted({r["k"] for r in rows})
        print("\nlocal minima, Delaunay | per k: heuristic / optimal (* = not proven optimal)")
        print(f"  {'dataset':28} {'DT':>6} " + "".join(f"k={k}".rjust(17) for k in ks))
        for name in names:
            by_k = {r["k"]: r for r in rows if r["dataset"] == name}
            dt = next(iter(by_k.values()))["delaunay_minima"]
            cells = []
            for k in ks:
                r = by_k.get(k)
                cells.append("-".rjust(17) if r is None else (
                    f"{r['heuristic_minima']} / {r['optimal_minima']}"
                    f"{'' if r['optimal'] else '*'}").rjust(17))
            print(f"  {name:28} {dt:6d} " + "".join(cells))
        flush()

    # -- speed --------------------------------------------------------------------------------

    def speed(self):
        quick = self.args.quick
        sizes = [10_000, 100_000] if quick else [10_000, 100_000, 1_000_000]
        ks = self.ks([1, 2, 3] if quick else [1, 2, 3, 5])
        repeat = self.args.repeat if self.args.repeat else (1 if quick else 3)
        plan = [("uniform", n) for n in sizes]
        if not self.args.no_meuse:
            plan.append((MEUSE, None))
        print(f"\n== speed: one subprocess per measurement, best of up to {repeat} orderk runs "
              f"(fewer once 20 s are spent), Delaunay best of 3; orderk time_limit "
              f"{self.args.time_limit:.0f} s ==", flush=True)
        header = (f"  {'dataset':9} {'n':>8} {'k':>2} {'obj':>6} {'wall_s':>8} {'x DT':>6} "
                  f"{'us/pt':>6} {'peak MiB':>8} {'stepB/pt':>8} {'DT_s':>7} {'cand':>6} "
                  f"{'subd':>6} {'opt':>6} {'py':>6} {'ILP':>4} {'OPT':>4} {'minima':>13} "
                  f"{'heur':>6} {'flip_s':>6}")
        print("  (x DT: wall / our Delaunay of the same points; peak: the whole process, "
              "Python and numpy included;\n   stepB/pt: (VmHWM after orderk - RSS before) / n; "
              "DT_s cand subd opt: native stages, s; py: the rest of orderk\n   (integer "
              "programs, measures); minima: ours<Delaunay; length: change against Delaunay; "
              "heur, flip_s:\n   the flip heuristic's minima and its time on the Delaunay TIN)")
        print(header, flush=True)
        for dataset, n in plan:
            for k in ks:
                for objective in (0, 1):
                    spec = dict(dataset=dataset, n=n, k=k, objective=objective, repeat=repeat,
                                seed=[20261212, n or 0], heuristic=objective == 0,
                                time_limit=self.args.time_limit)
                    cmd = [PYTHON, __file__, "--child", json.dumps(spec), "--plugins",
                           str(self.plugins)]
                    out = run_timed(cmd, timeout=self.args.child_timeout)
                    self.speed_record(dataset, k, objective, spec, out)

    def speed_record(self, dataset, k, objective, spec, out):
        label = "uniform" if dataset == "uniform" else "meuse"
        res = out["result"]
        if out["timed_out"] or out["rc"] != 0 or res is None:
            why = (f"timed out after {self.args.child_timeout:.0f} s" if out["timed_out"] else
                   f"failed (rc {out['rc']}): {out['stderr'].strip()[-600:]}")
            self.note(f"speed {dataset} n={spec['n']} k={k} objective={objective}: {why}")
            self.record(dict(section="speed", dataset=dataset, n=spec["n"], k=k,
                             objective=objective, wall_s=None, ratio=None, baseline="delaunay",
                             peak_rss_mib=None, status="timeout" if out["timed_out"] else "failed"))
            return
        n = res["n"]
        peak = out["usage"]["maxrss_kib"] / 1024.0 if out["usage"] else None
        st = res["stats"]
        native = sum(st.get(key, 0.0) for key in ("seconds_delaunay", "seconds_candidates",
                                                   "seconds_subdivision", "seconds_optimize"))
        python_s = res["report_seconds"] - native
        rec = dict(section="speed", dataset=dataset, n=n, k=k, objective=objective,
                   wall_s=round(res["wall_s"], 4), ratio=round(res["wall_s"] / res["delaunay_s"], 1),
                   baseline="delaunay", peak_rss_mib=round(peak, 1) if peak else None,
                   walls_s=[round(w, 4) for w in res["walls_s"]],
                   delaunay_s=round(res["delaunay_s"], 5),
                   us_per_point=round(1e6 * res["wall_s"] / n, 2),
                   peak_bytes_per_point=round(peak * MIB / n, 1) if peak else None,
                   step_bytes_per_point=round((res["orderk_vmhwm_mib"] - res["rss_before_mib"])
                                              * MIB / n, 1),
                   process_wall_s=round(out["wall"], 3),
                   process_cpu_s=round(out["usage"]["user_s"] + out["usage"]["sys_s"], 3)
                   if out["usage"] else None,
                   python_s=round(python_s, 4),
                   **{key: res[key] for key in (
                       "value", "delaunay_value", "optimal", "minima", "delaunay_minima",
                       "num_polygons", "max_polygon_triangles", "max_polygon_components",
                       "exact_fallback_faces", "ilp_faces_not_optimal", "merged")},
                   stats=st, time_limit_s=spec["time_limit"],
                   z="sin(6x)+sin(9y+1)+0.5sin(23(x+y))+0.05N(0,1)" if dataset == "uniform"
                   else "data")
        if "flip_s" in res:
            rec["heuristic_s"] = round(res["flip_s"], 4)
            rec["heuristic_minima"] = res["heuristic_minima"]
            if res["minima"] > res["heuristic_minima"] and res["optimal"]:
                self.problem(f"speed {dataset} n={n} k={k}: OPTIMAL {res['minima']} minima > "
                             f"flip heuristic {res['heuristic_minima']}")
        self.record(rec)
        obj = "minima" if objective == 0 else "length"
        if objective == 0:
            value = f"{res['minima']}<{res['delaunay_minima']}"
        else:
            value = f"{100 * (res['value'] / res['delaunay_value'] - 1):+.3f}%"
        print(f"  {label:9} {n:8d} {k:2d} {obj:>6} {res['wall_s']:8.3f} {rec['ratio']:6.1f} "
              f"{rec['us_per_point']:6.1f} {peak or 0:8.1f} {rec['step_bytes_per_point']:8.0f} "
              f"{st['seconds_delaunay']:7.3f} {st['seconds_candidates']:6.2f} "
              f"{st['seconds_subdivision']:6.2f} {st['seconds_optimize']:6.2f} {python_s:6.2f} "
              f"{res['exact_fallback_faces']:4d} {'yes' if res['optimal'] else 'NO':>4} "
              f"{value:>13} "
              + (f"{res['heuristic_minima']:6d} {res['flip_s']:6.2f}" if "flip_s" in res else
                 f"{'':6} {'':6}"), flush=True)


def flush():
    sys.stdout.flush()


def git_dirty():
    """Whether native/ or plugin/ differ from the commit (the build may hold uncommitted code)."""
    try:
        out = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", "native",
                              "plugin"], capture_output=True, text=True).stdout
        return bool(out.strip())
    except OSError:
        return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="small: tables 3 runs at n=1000,3000; terrain k<=3; speed 1e4, 1e5")
    parser.add_argument("--only", choices=("tables", "terrain", "speed"))
    parser.add_argument("--runs", type=int, help="point sets per tables cell (default 50)")
    parser.add_argument("--repeat", type=int, help="orderk runs per speed measurement (3)")
    parser.add_argument("--time-limit", type=float, default=120.0,
                        help="orderk time_limit: seconds for the integer programs of one run "
                        "(default 120; the plugin's default is 600)")
    parser.add_argument("--datasets", help="comma-separated terrain data sets (default: all)")
    parser.add_argument("--ks", help="comma-separated k values (overrides the section's default)")
    parser.add_argument("--no-meuse", action="store_true", help="speed: skip the meuse sample")
    parser.add_argument("--child-timeout", type=float, default=3600.0)
    parser.add_argument("--jsonl", help=f"append here (default {JSONL.relative_to(REPO)}; "
                        "--quick appends only with this option)")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--plugins", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        speed_child(args.child, args.plugins)
        return
    plugins = snapshot_plugins()
    try:
        import_core(plugins)
        bench = Bench(args, plugins)
        print(f"Order-k benchmark {bench.run_id} on {os.cpu_count()} cores, commit "
              f"{bench.common['commit']}{' + uncommitted native/plugin changes' if bench.common['native_sources_dirty'] else ''}, "
              f"native module {bench.common.get('native_sha1')} built "
              f"{bench.common.get('native_mtime')}, load average {os.getloadavg()[0]:.2f}",
              flush=True)
        if args.only in (None, "tables"):
            bench.tables()
        if args.only in (None, "terrain"):
            bench.terrain()
        if args.only in (None, "speed"):
            bench.speed()
    finally:
        shutil.rmtree(plugins, ignore_errors=True)
    if bench.jsonl is not None:
        print(f"\nappended {bench.count} measurements to {bench.jsonl}")
    else:
        print("\n(--quick: nothing appended; give --jsonl PATH to keep the figures)")
    if bench.notes:
        print("\nnotes:\n" + "\n".join(f"  - {t}" for t in bench.notes))
    if bench.problems:
        print("\nPROBLEMS (must never happen):\n" + "\n".join(f"  - {t}" for t in bench.problems))
        sys.exit(1)


if __name__ == "__main__":
    main()
