#!/usr/bin/python3
"""Delaunay benchmark: our core against CGAL, scipy, Triangle, and QGIS's own TIN tools.

A script, not a test (never collected by pytest); ``make bench-delaunay`` runs it. Every
measurement runs in its own subprocess under /usr/bin/time, so its peak resident memory belongs
to it alone (the drivers and the Python children also report their own VmHWM and the RSS just
before the measured call: "step" memory = the difference); each is repeated (best wall time of ``--repeat``, 3 by
default, repetitions interleaved across tools so background load hits all of them alike) and the
spread of the repetitions is printed as the noise.

Measured (full run):
  - triangulation only, on the same points file for every tool: uniform points at 1e4 .. 1e7,
    normal, clustered and grid points at 1e6, and the real terrain sample
    ../shared/data/terrain/meuse_floodplain_ahn5m (402 041 gridded LiDAR cells, RD coordinates):
      optimaltin      native/bench/bench_delaunay.cpp (our C++ core, no Python)
      optimaltin_py   the Python façade ``optimal_tin.core.delaunay(xy, z)`` (validation and
                      duplicate check included; ``prepare_s`` is that part) from build/plugins
      cgal            CGAL Delaunay_triangulation_2<Epick>, range insertion of Point_2 (spatially
                      sorted): the baseline of every ratio (native/bench/bench_cgal_delaunay.cpp)
      cgal_indexed    the same with the input index in each vertex (what a user needs to get index
                      arrays); ``extract_s`` = writing the faces into an int32 array, timed apart
      scipy           scipy.spatial.Delaunay (Qhull); 1e7 is skipped when predicted > 60 s
      triangle        Triangle (PyPI ``triangle``) if some interpreter can import it: /usr/bin/python3
                      or the venv build/bench-venv (``--install-triangle`` makes it)
  - end to end (``qgis_process.bin run``), on PointZ GeoPackages in UTM-like coordinates
    (EPSG:32631) made here with OGR: ``optimaltin:delaunaytin`` at 1e4, 1e5, 1e6 writing
    triangles, edges and vertices into one GeoPackage, with the phases timed from the time stamps
    of its log lines; ``native:tinmeshcreation`` at 1e4, 1e5 and ``qgis:delaunaytriangulation``
    at 1e4 (with a timeout); ratios against ours at the same size.

Output: a table on stdout and one JSON object per measurement appended to
docs/benchmarks/delaunay.jsonl (tool, n, dataset, wall_s, cpu_s, peak_rss_mib, ratio, baseline,
and details). ``--quick``: sizes up to 1e5, no QGIS, nothing appended unless ``--jsonl`` is given.

Usage: /usr/bin/python3 tests/benchmarks/bench_delaunay.py [--quick] [--repeat 3]
       [--only core|e2e] [--tools optimaltin,cgal,...] [--install-triangle] [--jsonl PATH]
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from bench_common import git_commit, status_mib

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / "build"
NATIVE = BUILD / "native"
PLUGINS = BUILD / "plugins"
DATA = BUILD / "bench-data"
VENV = BUILD / "bench-venv"
E2E = BUILD / "bench-e2e"
MEUSE = REPO / ".." / "shared" / "data" / "terrain" / "meuse_floodplain_ahn5m" / "meuse_floodplain_ahn5m.xyz"
JSONL = REPO / "docs" / "benchmarks" / "delaunay.jsonl"
QGIS_PROCESS = "/usr/bin/qgis_process.bin"
PYTHON = "/usr/bin/python3"
BASELINE = "cgal"
OURS_E2E = "optimaltin:delaunaytin"
SCIPY_LIMIT_S = 60.0
E2E_GOAL_S = 15.0
MIB = 1024.0 * 1024.0


# ----------------------------------------------------------------------------------------------
# Child mode: one Python-side measurement in this (fresh) process; prints one JSON line.



def _rss_mib():
    return status_mib("VmRSS")


def child(tool, path):
    import numpy as np
    xy, z = load_points(path)
    n = len(xy)
    extra = {}
    if tool == "optimaltin_py":
        sys.path.insert(0, str(PLUGINS))
        from optimal_tin import core
        rss_before = _rss_mib()
        c0, t0 = time.process_time(), time.perf_counter()
        points = core.prepare_points(xy, z)
        t1 = time.perf_counter()
        tin = core.delaunay(points)
        t2, c2 = time.perf_counter(), time.process_time()
        triangles = len(tin.triangles)
        extra = {"prepare_s": t1 - t0, "delaunay_s": t2 - t1}
    elif tool == "scipy":
        from scipy.spatial import Delaunay
        rss_before = _rss_mib()
        c0, t0 = time.process_time(), time.perf_counter()
        tri = Delaunay(xy)
        t2, c2 = time.perf_counter(), time.process_time()
        triangles = len(tri.simplices)
        extra = {"coplanar_points": int(len(tri.coplanar))}
    elif tool == "triangle":
        import triangle as triangle_lib
        rss_before = _rss_mib()
        c0, t0 = time.process_time(), time.perf_counter()
        result = triangle_lib.triangulate({"vertices": xy}, "")
        t2, c2 = time.perf_counter(), time.process_time()
        triangles = len(result["triangles"])
        extra = {"triangle_version": getattr(triangle_lib, "__version__", "?")}
    else:
        raise SystemExit(f"unknown child tool {tool}")
    peak = status_mib("VmHWM")
    print(json.dumps(dict(tool=tool, n=n, wall_s=t2 - t0, cpu_s=c2 - c0, triangles=triangles,
                          rss_before_mib=rss_before, peak_rss_mib=peak, numpy=np.__version__,
                          **extra)))


def qgis_child(algorithm, params_json):
    """Run one Processing algorithm in a standalone QgsApplication (for parameters qgis_process
    3.22 cannot take on its command line); prints one JSON line with the algorithm's own time."""
    t_start = time.perf_counter()
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    sys.path.insert(0, "/usr/share/qgis/python/plugins")
    from qgis.core import QgsApplication
    QgsApplication.setPrefixPath("/usr", True)
    app = QgsApplication([], False)
    app.initQgis()
    from processing.core.Processing import Processing
    Processing.initialize()
    import processing
    t0 = time.perf_counter()
    results = processing.run(algorithm, json.loads(params_json))
    t1 = time.perf_counter()
    print(json.dumps({"tool": algorithm, "startup_s": t0 - t_start, "algorithm_s": t1 - t0,
                      "results": {k: str(v) for k, v in results.items()}}), flush=True)
    os._exit(0)  # skip exitQgis(): its teardown is not part of the measurement and can crash


def load_points(path):
    """Points file of the C++ drivers: uint64 n, then n (x, y) float64; z from a .z companion."""
    import numpy as np
    with open(path, "rb") as f:
        n = int(np.fromfile(f, dtype="<u8", count=1)[0])
        xy = np.fromfile(f, dtype="<f8", count=2 * n).reshape(n, 2)
    zpath = Path(str(path) + ".z")
    z = np.fromfile(zpath, dtype="<f8") if zpath.exists() else np.zeros(n)
    return xy, z


# ----------------------------------------------------------------------------------------------
# Running one measurement in a subprocess.

class Run:
    """Outcome of one subprocess: wall time, its peak RSS and CPU time (from /usr/bin/time), output."""

    def __init__(self, rc, wall, usage, stdout, stderr, timed_out, lines=()):
        self.rc, self.wall, self.usage = rc, wall, usage
        self.stdout, self.stderr, self.timed_out = stdout, stderr, timed_out
        self.lines = list(lines)  # (seconds since start, line) of stdout

    @property
    def peak_rss_mib(self):
        return self.usage.get("maxrss_kib", 0) / 1024.0 if self.usage else None

    @property
    def cpu_s(self):
        return self.usage["user_s"] + self.usage["sys_s"] if self.usage else None

    def json_line(self):
        for line in reversed(self.stdout.splitlines()):
            if line.startswith("{"):
                return json.loads(line)
        raise RuntimeError(f"no JSON output (rc {self.rc}):\n{self.stdout[-2000:]}\n{self.stderr[-2000:]}")


def run(cmd, timeout=None, env=None, stdin_text=None, cwd=None):
    """Run ``cmd`` under /usr/bin/time; stdout lines are time-stamped as they arrive; the process
    group is killed on timeout.

    Peak RSS and CPU come from /usr/bin/time, which forks the command itself: the kernel starts a
    child's high-water mark at its parent's RSS, so measuring a direct child of this (Python,
    possibly large) process would floor every figure at our own size."""
    fd, usage_file = tempfile.mkstemp(prefix="bench_time_")
    os.close(fd)
    wrapped = ["/usr/bin/time", "-q", "-f", "%M %U %S", "-o", usage_file] + list(cmd)
    stdin = subprocess.PIPE if stdin_text is not None else subprocess.DEVNULL
    start = time.perf_counter()
    proc = subprocess.Popen(wrapped, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, cwd=cwd, start_new_session=True)
    lines, err = [], []

    def read_out():
        for raw in iter(proc.stdout.readline, b""):
            lines.append((time.perf_counter() - start, raw.decode(errors="replace").rstrip("\n")))

    def read_err():
        err.append(proc.stderr.read().decode(errors="replace"))

    threads = [threading.Thread(target=read_out, daemon=True),
               threading.Thread(target=read_err, daemon=True)]
    for t in threads:
        t.start()
    if stdin_text is not None:
        proc.stdin.write(stdin_text.encode())
        proc.stdin.close()
    timed_out = False
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(proc.pid, signal.SIGKILL)  # the group of the child started above, and its child
        proc.wait()
    wall = time.perf_counter() - start
    for t in threads:
        t.join(timeout=5)
    usage = None
    try:
        with open(usage_file) as f:
            fields = f.read().split()
        # "Command exited with non-zero status N" may precede the figures
        maxrss, user, system = fields[-3:]
        usage = {"maxrss_kib": int(maxrss), "user_s": float(user), "sys_s": float(system)}
    except (OSError, ValueError):
        pass
    finally:
        os.unlink(usage_file)
    stdout = "\n".join(line for _, line in lines)
    return Run(proc.returncode, wall, usage, stdout, "".join(err), timed_out, lines)


# ----------------------------------------------------------------------------------------------
# Data sets (one points file each, shared by every tool).

def points_file(dataset, n):
    DATA.mkdir(parents=True, exist_ok=True)
    path = DATA / f"{dataset}_{n}.bin"
    if not path.exists():
        tmp = path.with_suffix(".tmp")
        subprocess.run([str(NATIVE / "bench_delaunay"), "--dist", dataset, "--n", str(n),
                        "--seed", "1", "--dump", str(tmp)], check=True)
        tmp.rename(path)
    return path


def meuse_file():
    import numpy as np
    DATA.mkdir(parents=True, exist_ok=True)
    path = DATA / "meuse_floodplain_ahn5m.bin"
    if not path.exists():
        xyz = np.loadtxt(MEUSE)
        with open(path, "wb") as f:
            np.array([len(xyz)], dtype="<u8").tofile(f)
            np.ascontiguousarray(xyz[:, :2], dtype="<f8").tofile(f)
        np.ascontiguousarray(xyz[:, 2], dtype="<f8").tofile(str(path) + ".z")
    return path


def triangle_python():
    """An interpreter that can import Triangle, or None."""
    for python in (PYTHON, str(VENV / "bin" / "python")):
        if Path(python).exists() and subprocess.run(
                [python, "-c", "import triangle"], capture_output=True).returncode == 0:
            return python
    return None


def install_triangle():
    """A venv under build/ that sees Debian's numpy, with Triangle from PyPI (never numpy >= 2)."""
    if not (VENV / "bin" / "python").exists():
        subprocess.run([PYTHON, "-m", "venv", "--system-site-packages", str(VENV)], check=True)
    constraints = VENV / "constraints.txt"
    constraints.write_text("numpy<2\n")
    subprocess.run([str(VENV / "bin" / "pip"), "install", "-q", "-c", str(constraints), "triangle"],
                   check=True)


# ----------------------------------------------------------------------------------------------
# Measurements.

class Bench:
    def __init__(self, args):
        self.args = args
        self.records = []  # dicts, one per measurement
        self.notes = []
        self.run_id = datetime.datetime.now().strftime("%Y-%m-%dT%H:%M:%S")
        self.common = {
            "run_id": self.run_id, "date": datetime.date.today().isoformat(),
            "cores": os.cpu_count(), "host": platform.node(), "commit": git_commit(),
            "repeat": args.repeat, "quick": args.quick,
        }

    def note(self, text):
        print(f"  note: {text}", flush=True)
        self.notes.append(text)

    # -- triangulation only ---------------------------------------------------------------

    def core_tools(self, n):
        tools = {
            "optimaltin": lambda path, ds: [str(NATIVE / "bench_delaunay"), "--file", str(path),
                                            "--dataset", ds],
            "cgal": lambda path, ds: [str(NATIVE / "bench_cgal_delaunay"), "--file", str(path),
                                      "--dataset", ds, "--variant", "plain"],
            "cgal_indexed": lambda path, ds: [str(NATIVE / "bench_cgal_delaunay"), "--file",
                                              str(path), "--dataset", ds, "--variant", "info"],
            "optimaltin_py": lambda path, ds: [PYTHON, __file__, "--child", "optimaltin_py",
                                               str(path)],
            "scipy": lambda path, ds: [PYTHON, __file__, "--child", "scipy", str(path)],
        }
        if self.triangle_python:
            tools["triangle"] = lambda path, ds: [self.triangle_python, __file__, "--child",
                                                  "triangle", str(path)]
        if self.args.tools:
            wanted = set(self.args.tools.split(","))
            tools = {k: v for k, v in tools.items() if k in wanted}
        return tools

    def measure_core(self, dataset, n, path):
        tools = self.core_tools(n)
        skip = {}
        if n >= 10_000_000 and "scipy" in tools:
            done = [r for r in self.records if r["tool"] == "scipy" and r["dataset"] == "uniform"
                    and r.get("wall_s")]
            if done:
                ref = max(done, key=lambda r: r["n"])
                predicted = ref["wall_s"] * (n / ref["n"]) * math.log(n) / math.log(ref["n"])
                if predicted > SCIPY_LIMIT_S and not self.args.scipy_1e7:
                    skip["scipy"] = (f"scipy.spatial.Delaunay skipped at n={n:.0e}: predicted "
                                     f"{predicted:.0f} s from {ref['wall_s']:.2f} s at "
                                     f"n={ref['n']:.0e} (limit {SCIPY_LIMIT_S:.0f} s)")
        for tool, reason in skip.items():
            self.note(reason)
            tools.pop(tool)
        runs = {tool: [] for tool in tools}
        given_up = set()
        load = os.getloadavg()[0]
        for _ in range(self.args.repeat):
            for tool, cmd in tools.items():
                if tool in given_up:
                    continue
                timeout = 120 if tool == "scipy" else 900
                r = run(cmd(path, dataset), timeout=timeout)
                if r.timed_out or r.rc != 0:
                    given_up.add(tool)
                    self.note(f"{tool} on {dataset} n={n}: " + (
                        f"timed out after {timeout} s" if r.timed_out else
                        f"failed (rc {r.rc}): {r.stderr.strip()[-800:]}"))
                    continue
                out = r.json_line()
                out["process_peak_rss_mib"] = r.peak_rss_mib
                out["process_wall_s"] = r.wall
                runs[tool].append(out)
        load_after = os.getloadavg()[0]
        for tool, outs in runs.items():
            good = [o for o in outs if o]
            if not good:
                continue
            best = min(good, key=lambda o: o["wall_s"])
            walls = sorted(o["wall_s"] for o in good)
            peak = max(o["process_peak_rss_mib"] for o in good)
            step_mib = max(o["peak_rss_mib"] - o["rss_before_mib"] for o in good)
            rec = dict(
                tool=tool, n=best["n"], dataset=dataset, wall_s=round(best["wall_s"], 6),
                cpu_s=round(best["cpu_s"], 6), peak_rss_mib=round(peak, 1), ratio=None,
                baseline=BASELINE, kind="triangulation", triangles=best["triangles"],
                walls_s=[round(w, 6) for w in walls],
                noise=round((walls[-1] - walls[0]) / walls[0], 4),
                step_rss_mib=round(step_mib, 1),
                bytes_per_point=round(step_mib * MIB / best["n"], 1),
                peak_bytes_per_point=round(peak * MIB / best["n"], 1),
                loadavg=[round(load, 2), round(load_after, 2)])
            for key in ("extract_s", "prepare_s", "delaunay_s", "coplanar_points",
                        "triangle_version"):
                if key in best:
                    rec[key] = round(best[key], 6) if isinstance(best[key], float) else best[key]
            self.records.append(rec)
        base = next((r for r in self.records if r["tool"] == BASELINE and r["dataset"] == dataset
                     and r["n"] == n and r["kind"] == "triangulation"), None)
        ours = next((r for r in self.records if r["tool"] == "optimaltin" and r["dataset"] == dataset
                     and r["n"] == n and r["kind"] == "triangulation"), None)
        for r in self.records:
            if r["dataset"] == dataset and r["n"] == n and r["kind"] == "triangulation" and base:
                r["ratio"] = round(r["wall_s"] / base["wall_s"], 3)
                r["cpu_ratio"] = round(r["cpu_s"] / base["cpu_s"], 3)
                if ours and r["triangles"] != ours["triangles"]:
                    r["triangles_differ_from_ours"] = ours["triangles"] - r["triangles"]
        self.print_group(dataset, n)

    def print_group(self, dataset, n):
        rows = [r for r in self.records if r["dataset"] == dataset and r["n"] == n
                and r["kind"] == "triangulation"]
        if not rows:
            return
        print(f"\n{dataset} n={n}  (load average {rows[0]['loadavg'][0]} -> {rows[0]['loadavg'][1]})")
        print(f"  {'tool':14} {'wall_s':>9} {'noise':>6} {'cpu_s':>9} {'x CGAL':>7} {'cpu x':>6} "
              f"{'peak MiB':>9} {'step B/pt':>9} {'triangles':>10}  extra")
        for r in rows:
            extra = []
            for key in ("extract_s", "prepare_s", "delaunay_s"):
                if key in r:
                    extra.append(f"{key}={r[key]:.3f}")
            if r.get("coplanar_points"):
                extra.append(f"coplanar={r['coplanar_points']}")
            if "triangles_differ_from_ours" in r:
                extra.append(f"{r['triangles_differ_from_ours']} triangles fewer than ours")
            ratio = f"{r['ratio']:.2f}" if r["ratio"] is not None else "-"
            cpu_ratio = f"{r['cpu_ratio']:.2f}" if r.get("cpu_ratio") is not None else "-"
            print(f"  {r['tool']:14} {r['wall_s']:9.4f} {100 * r['noise']:5.1f}% {r['cpu_s']:9.4f} "
                  f"{ratio:>7} {cpu_ratio:>6} {r['peak_rss_mib']:9.1f} {r['bytes_per_point']:9.1f} "
                  f"{r['triangles']:10d}  {' '.join(extra)}", flush=True)

    def core(self):
        self.triangle_python = triangle_python()
        if not self.triangle_python:
            self.note("Triangle (PyPI `triangle`) is not importable: skipped "
                      "(--install-triangle makes build/bench-venv with it)")
        if self.args.quick:
            plan = [("uniform", 10_000), ("uniform", 100_000), ("normal", 100_000),
                    ("clustered", 100_000)]
        else:
            plan = [("uniform", 10_000), ("uniform", 100_000), ("uniform", 1_000_000),
                    ("uniform", 10_000_000), ("normal", 1_000_000), ("clustered", 1_000_000),
                    ("grid", 1_000_000), ("meuse_floodplain_ahn5m", None)]
        for dataset, n in plan:
            path = meuse_file() if n is None else points_file(dataset, n)
            if n is None:
                with open(path, "rb") as f:
                    n = int.from_bytes(f.read(8), "little")
            self.measure_core(dataset, n, path)

    # -- end to end through qgis_process ----------------------------------------------------

    def qgis_env(self):
        env = dict(os.environ, QT_QPA_PLATFORM="offscreen", QGIS_PLUGINPATH=str(PLUGINS),
                   QGIS_CUSTOM_CONFIG_PATH=str(E2E / "profile"))
        return env

    def ours_available(self):
        env = self.qgis_env()
        (E2E / "profile").mkdir(parents=True, exist_ok=True)
        run([QGIS_PROCESS, "plugins", "enable", "optimal_tin"], timeout=120, env=env)
        listing = run([QGIS_PROCESS, "list"], timeout=120, env=env)
        return OURS_E2E in listing.stdout

    def e2e(self):
        E2E.mkdir(parents=True, exist_ok=True)
        sizes = [10_000, 100_000, 1_000_000]
        inputs = {n: points_gpkg(n) for n in sizes}
        env = self.qgis_env()
        have_ours = self.ours_available()
        if not have_ours:
            self.note(f"{OURS_E2E} is not listed by qgis_process (plugin not ready?): "
                      "its end-to-end runs are skipped")
        plan = []
        if have_ours:
            plan += [(OURS_E2E, n, 600) for n in sizes]
        plan += [("native:tinmeshcreation", 10_000, 300), ("native:tinmeshcreation", 100_000, 300),
                 ("qgis:delaunaytriangulation", 10_000, 300)]
        repeat = self.args.e2e_repeat
        for tool, n, timeout in plan:
            outs = []
            for _ in range(repeat):
                out = self.e2e_once(tool, n, inputs[n], env, timeout)
                outs.append(out)
                if out["status"] != "ok":
                    break
            good = [o for o in outs if o["status"] == "ok"]
            if not good:
                rec = dict(tool=tool, n=n, dataset="uniform_utm_gpkg", wall_s=None, cpu_s=None,
                           peak_rss_mib=None, ratio=None, baseline=OURS_E2E, kind="end_to_end",
                           status=outs[-1]["status"], limit_s=timeout,
                           error=outs[-1].get("error", "")[-500:])
                self.note(f"{tool} n={n}: {rec['status']}" + (f" after {timeout} s" if
                                                              rec["status"] == "timeout" else ""))
                self.records.append(rec)
                continue
            best = min(good, key=lambda o: o["wall_s"])
            walls = sorted(o["wall_s"] for o in good)
            rec = dict(tool=tool, n=n, dataset="uniform_utm_gpkg", wall_s=round(best["wall_s"], 3),
                       cpu_s=round(best["cpu_s"], 3),
                       peak_rss_mib=round(max(o["peak_rss_mib"] for o in good), 1),
                       ratio=None, baseline=OURS_E2E, kind="end_to_end", status="ok",
                       walls_s=[round(w, 3) for w in walls],
                       noise=round((walls[-1] - walls[0]) / walls[0], 4),
                       peak_bytes_per_point=round(max(o["peak_rss_mib"] for o in good) * MIB / n, 1))
            for key in ("phases_s", "results", "layers", "output_mib", "triangles"):
                if key in best:
                    rec[key] = best[key]
            self.records.append(rec)
            print(f"  {tool} n={n}: {rec['wall_s']:.2f} s (runs {rec['walls_s']}), "
                  f"peak {rec['peak_rss_mib']:.0f} MiB" +
                  (f", phases {rec['phases_s']}" if "phases_s" in rec else ""), flush=True)
        # ratios: the QGIS tools against ours at the same size; ours against tinmeshcreation
        ours = {r["n"]: r for r in self.records if r["tool"] == OURS_E2E and r.get("wall_s")}
        mesh = {r["n"]: r for r in self.records
                if r["tool"] == "native:tinmeshcreation" and r.get("wall_s")}
        for r in self.records:
            if r["kind"] != "end_to_end" or not r.get("wall_s"):
                continue
            if r["tool"] == OURS_E2E:
                if r["n"] in mesh:
                    r["baseline"] = "native:tinmeshcreation"
                    r["ratio"] = round(r["wall_s"] / mesh[r["n"]]["wall_s"], 3)
                else:
                    r["baseline"] = None
            elif r["n"] in ours:
                r["ratio"] = round(r["wall_s"] / ours[r["n"]]["wall_s"], 2)
        self.print_e2e()

    def e2e_once(self, tool, n, source, env, timeout):
        out_dir = E2E / "out"
        out_dir.mkdir(parents=True, exist_ok=True)
        stem = f"{tool.replace(':', '_')}_{n}"
        for old in out_dir.glob(stem + ".*"):
            old.unlink()
        stdin_text = None
        if tool == OURS_E2E:
            target = out_dir / f"{stem}.gpkg"
            cmd = [QGIS_PROCESS, "run", tool, f"--INPUT={source}"]
            for name, table in (("OUTPUT", "triangles"), ("OUTPUT_EDGES", "edges"),
                                ("OUTPUT_VERTICES", "vertices")):
                cmd.append(f"--{name}=ogr:dbname='{target}' table=\"{table}\" (geom)")
        elif tool == "native:tinmeshcreation":
            target = out_dir / f"{stem}.2dm"
            # SOURCE_DATA is a list of layers (tininputlayers): qgis_process 3.22 refuses every
            # command-line form of it and has no JSON-on-stdin input yet, so this one runs through
            # processing.run in a standalone QgsApplication (the same C++ algorithm; start-up
            # ~1 s like qgis_process, included in wall_s).
            params = {"SOURCE_DATA": [{"source": str(source), "type": 0, "attributeIndex": -1}],
                      "MESH_FORMAT": 0, "CRS_OUTPUT": "EPSG:32631", "OUTPUT_MESH": str(target)}
            cmd = [PYTHON, __file__, "--qgis-run", tool, json.dumps(params)]
        else:
            target = out_dir / f"{stem}.gpkg"
            cmd = [QGIS_PROCESS, "run", tool, f"--INPUT={source}", f"--OUTPUT={target}"]
        r = run(cmd, timeout=timeout, env=env, stdin_text=stdin_text)
        if r.timed_out:
            return {"status": "timeout"}
        if r.rc != 0 or not target.exists():
            return {"status": "failed", "error": f"rc {r.rc}\n{r.stdout[-1500:]}\n{r.stderr[-1500:]}"}
        out = {"status": "ok", "wall_s": r.wall, "cpu_s": r.cpu_s, "peak_rss_mib": r.peak_rss_mib,
               "output_mib": round(target.stat().st_size / MIB, 1)}
        if tool == OURS_E2E:
            out["phases_s"] = phases(r.lines, r.wall)
            out["results"] = parse_results(r.stdout)
        elif cmd[0] == PYTHON:
            inner = r.json_line()
            out["phases_s"] = {"startup": round(inner["startup_s"], 3),
                               "algorithm": round(inner["algorithm_s"], 3)}
        if target.suffix == ".gpkg":
            out["layers"] = gpkg_counts(target)
            polygons = [c for c, kind in out["layers"].values() if "Polygon" in kind]
            out["triangles"] = polygons[0] if polygons else None
        else:  # 2DM: one E3T line per triangle
            with open(target) as f:
                out["triangles"] = sum(1 for line in f if line.startswith("E3T"))
        return out

    def print_e2e(self):
        rows = [r for r in self.records if r["kind"] == "end_to_end"]
        if not rows:
            return
        print(f"\nend to end (qgis_process.bin run, PointZ GeoPackage in, goal for ours at 1e6: "
              f"<= {E2E_GOAL_S:.0f} s)")
        print(f"  {'tool':28} {'n':>8} {'wall_s':>8} {'noise':>6} {'cpu_s':>8} {'peak MiB':>9} "
              f"{'B/pt':>8} {'ratio':>7}  baseline")
        for r in rows:
            if not r.get("wall_s"):
                print(f"  {r['tool']:28} {r['n']:8d} {r['status']:>8}  (limit {r['limit_s']} s)")
                continue
            ratio = f"{r['ratio']:.2f}" if r["ratio"] is not None else "-"
            print(f"  {r['tool']:28} {r['n']:8d} {r['wall_s']:8.2f} {100 * r['noise']:5.1f}% "
                  f"{r['cpu_s']:8.2f} {r['peak_rss_mib']:9.1f} {r['peak_bytes_per_point']:8.0f} "
                  f"{ratio:>7}  {r['baseline'] or '-'}")
            if "phases_s" in r:
                print(f"  {'':28} phases: " + ", ".join(f"{k} {v:.2f}" for k, v in
                                                      r["phases_s"].items()))
            if "layers" in r:
                print(f"  {'':28} layers: {r['layers']}")

    # -- output -----------------------------------------------------------------------------

    def write(self):
        path = Path(self.args.jsonl) if self.args.jsonl else (None if self.args.quick else JSONL)
        if path is None:
            print("\n(--quick: nothing appended; give --jsonl PATH to keep the figures)")
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "a") as f:
            for r in self.records:
                f.write(json.dumps({**r, **self.common}) + "\n")
        print(f"\nappended {len(self.records)} measurements to {path}")


# Phase boundaries of optimaltin:delaunaytin: the log lines it prints as it enters each step.
PHASE_MARKERS = (("read", r"^Reading the points"), ("triangulate", r"^Triangulating"),
                 ("measure", r"^Measuring the TIN"), ("write", r"^Writing the outputs"))


def phases(lines, wall):
    """Seconds per phase from the arrival times of the algorithm's log lines on stdout."""
    marks = []
    for name, pattern in PHASE_MARKERS:
        for t, line in lines:
            if re.search(pattern, line.strip().lstrip(".0123456789").strip()) or re.search(
                    pattern, line.strip()):
                marks.append((name, t))
                break
    if not marks:
        return {}
    out = {"startup": round(marks[0][1], 3)}
    end_marks = [t for t, line in lines if line.strip().startswith(("Results", "NUM_POINTS"))]
    end = end_marks[0] if end_marks else wall
    for (name, t), nxt in zip(marks, marks[1:] + [("end", end)]):
        out[name] = round(nxt[1] - t, 3)
    out["shutdown"] = round(wall - end, 3)
    return out


def parse_results(stdout):
    """The KEY: value lines qgis_process prints under its "Results" heading."""
    results = {}
    lines = stdout.splitlines()
    if "Results" in lines:
        lines = lines[lines.index("Results"):]
    for line in lines:
        m = re.match(r"^([A-Z_]+):\s+(.*)$", line.strip())
        if m:
            results[m.group(1)] = m.group(2)
    return results


def gpkg_counts(path):
    from osgeo import ogr
    ds = ogr.Open(str(path))
    if ds is None:
        return {}
    counts = {}
    for i in range(ds.GetLayerCount()):
        layer = ds.GetLayer(i)
        counts[layer.GetName()] = [layer.GetFeatureCount(),
                                   ogr.GeometryTypeToName(layer.GetGeomType())]
    return counts


def points_gpkg(n):
    """A PointZ GeoPackage of n uniform points in a UTM 31N square (about 3 m spacing), made with
    OGR once and kept in build/bench-data (ascending fid, a spatial index, no fields)."""
    import numpy as np
    from osgeo import ogr, osr
    DATA.mkdir(parents=True, exist_ok=True)
    path = DATA / f"points_utm_{n}.gpkg"
    if path.exists():
        return path
    rng = np.random.default_rng(20261212 + n)
    side = 3.0 * math.sqrt(n)
    x = 600_000.0 + side * rng.random(n)
    y = 5_700_000.0 + side * rng.random(n)
    z = 50.0 + 20.0 * np.sin(x / 500.0) * np.cos(y / 700.0) + rng.normal(0.0, 0.3, n)
    tmp = path.with_suffix(".tmp.gpkg")
    if tmp.exists():
        tmp.unlink()
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(tmp))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32631)
    layer = ds.CreateLayer("points", srs, ogr.wkbPoint25D)
    defn = layer.GetLayerDefn()
    layer.StartTransaction()
    for i in range(n):
        f = ogr.Feature(defn)
        g = ogr.Geometry(ogr.wkbPoint25D)
        g.AddPoint(float(x[i]), float(y[i]), float(z[i]))
        f.SetGeometryDirectly(g)
        layer.CreateFeature(f)
    layer.CommitTransaction()
    ds = None
    tmp.rename(path)
    return path




def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="sizes up to 1e5, no QGIS")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--e2e-repeat", type=int, default=3)
    parser.add_argument("--only", choices=("core", "e2e"))
    parser.add_argument("--tools", help="comma-separated subset of the triangulation tools "
                        "(optimaltin,cgal,cgal_indexed,optimaltin_py,scipy,triangle)")
    parser.add_argument("--install-triangle", action="store_true")
    parser.add_argument("--scipy-1e7", action="store_true", help="run scipy at 1e7 anyway")
    parser.add_argument("--jsonl", help=f"append here (default {JSONL.relative_to(REPO)})")
    parser.add_argument("--child", nargs=2, metavar=("TOOL", "POINTS"), help=argparse.SUPPRESS)
    parser.add_argument("--qgis-run", nargs=2, metavar=("ALG", "JSON"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return
    if args.qgis_run:
        qgis_child(*args.qgis_run)
        return
    for exe in ("bench_delaunay", "bench_cgal_delaunay"):
        if not (NATIVE / exe).exists():
            raise SystemExit(f"{NATIVE / exe} is missing: run `make build` first")
    if args.install_triangle:
        install_triangle()
    bench = Bench(args)
    print(f"Delaunay benchmark {bench.run_id} on {os.cpu_count()} cores, commit {bench.common['commit']}, "
          f"best of {args.repeat}")
    if args.only in (None, "core"):
        bench.core()
    if not args.quick and args.only in (None, "e2e"):
        bench.e2e()
    bench.write()
    if bench.notes:
        print("\nnotes:\n" + "\n".join(f"  - {t}" for t in bench.notes))


if __name__ == "__main__":
    main()
