#!/usr/bin/python3
"""Polygon order-k benchmark: a polygon with 1e5 boundary vertices and 1e5 points inside, k = 3,
timed against the order-k point-set run on the same points (``make bench-polygon``).

A script, not a test. It imports a private snapshot of build/plugins (``make build``), so that a
rebuild during the run cannot mix two builds; the snapshot's .so hash is in every record.

Instance ("wavy star", seeded): the closed curve r(t) = 1 + 0.3 sin 7t + 0.1 sin 31t sampled at N
vertices equally spaced along its length (spacing h_b = perimeter / N), and N points uniform inside
it, rejecting those closer than ``--margin`` h_b (default 0.5) to the boundary: a point almost on a
boundary edge where the boundary is concave forces that edge's triangle to have a circle holding
many vertices (the near_boundary lines; measured once with smallest_order, one such point 0.03 h_b
from an edge made a 1e4 instance need k = 10, at 0.01 h_b k = 44). z everywhere (vertices too) is
bench_orderk's synthetic terrain sin 6u + sin(9v + 1) + 0.5 sin 23(u + v) + 0.05 N(0, 1), with
(u, v) the bounding box scaled to the unit square.

Per size N (``--sizes``, default 1e3, 1e4, 1e5) and objective (``--objectives``, default the
decomposable ones 0-4): ``polygon_tin`` and ``orderk`` on the same 2N points (the ring vertices and
the points inside, same order, same z), in this process, each the best wall of up to ``--repeat``
runs (fewer, but 2, once 20 s are spent); the native stages from ``report.stats``; the peak RSS of
each measurement's first run (VmHWM, reset before it through /proc/self/clear_refs); ratio =
polygon / point set. The point-set TIN covers the convex hull (the bays between the lobes too), so
the two values are not comparable; the times are the point of the comparison. Outside the timing:
the polygon TIN has 2 N_in + N_b - 2 triangles, all boundary edges, no triangle of order > k (else
a problem: exit 1). Then (not with --quick) the feasibility lines: the smallest k of each instance
(``smallest_order``), and whether order k is feasible with one extra point delta h_b inside an edge
at a concave vertex (``has_triangulation``, in a child process), delta = 0.5, 0.1, 0.05, 0.03.

Objectives 5-7 (most convex edges, smallest largest adjacent area ratio, smallest largest vertex
degree): the ring_only lines time their dynamic programs (Theorems 2 and 4) on the wavy star
without points inside against least length on the same polygon; the coupled_program lines time
the integer program on uniform point sets (1e3, 3e3, 1e4 points, k = 1 and 3) against the
least-length run on the same points.

``--quick``: N = 1e4 only (coupled program: 1e3 points, k = 1), one repetition, no feasibility
lines, nothing appended unless
``--jsonl``. Otherwise one JSON object per measurement is appended to docs/benchmarks/polygon.jsonl
(section sweep | ring_only | coupled_program | feasibility | near_boundary, dataset, n, k, objective, wall_s, ratio, baseline,
peak_rss_mib, details, run_id, host information).

Usage: /usr/bin/python3 tests/benchmarks/bench_polygon.py [--quick] [--sizes 1000,10000,100000]
       [--k 3] [--objectives 0,1] [--repeat 3] [--margin 0.5] [--time-limit 120] [--jsonl PATH]
"""
import argparse
import datetime
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from bench_common import Recorder, native_info, status_mib

REPO = Path(__file__).resolve().parents[2]
PLUGINS = REPO / "build" / "plugins"
JSONL = REPO / "docs" / "benchmarks" / "polygon.jsonl"
MIB = 1024.0 * 1024.0
REPEAT_BUDGET_S = 20.0
COUPLED = (5, 6, 7)  # most convex edges, smallest largest area ratio, smallest largest degree
Z_FORMULA = "sin(6u)+sin(9v+1)+0.5sin(23(u+v))+0.05N(0,1), (u,v) = bbox scaled to [0,1]^2"
STAGES = ("seconds_delaunay", "seconds_candidates", "seconds_subdivision", "seconds_optimize")


# ----------------------------------------------------------------------------------------------
# The plugin, from a private snapshot of build/plugins.

def import_snapshot(attempts=20):
    """Copy build/plugins/optimal_tin to a temporary folder and import it from there (a build in
    progress can leave build/plugins without its module: wait 30 s and retry)."""
    for attempt in range(attempts):
        tmp = Path(tempfile.mkdtemp(prefix="bench_polygon_"))
        try:
            shutil.copytree(PLUGINS / "optimal_tin", tmp / "optimal_tin")
            sys.path.insert(0, str(tmp))
            from optimal_tin import core
            from optimal_tin.core import _native  # noqa: F401
            return core, tmp
        except (ImportError, OSError, shutil.Error) as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            if str(tmp) in sys.path:
                sys.path.remove(str(tmp))
            for name in [m for m in sys.modules if m.startswith("optimal_tin")]:
                del sys.modules[name]
            if attempt == attempts - 1:
                raise SystemExit(f"build/plugins does not import ({exc}): run `make build`")
            print(f"  (build/plugins not importable: {exc}; retrying in 30 s)", flush=True)
            time.sleep(30)


def head_commit():
    """Short hash of HEAD read from .git itself (no git process: a commit may be under way)."""
    git = REPO / ".git"
    try:
        head = (git / "HEAD").read_text().strip()
        if not head.startswith("ref: "):
            return head[:7]
        ref = head[5:]
        if (git / ref).exists():
            return (git / ref).read_text().strip()[:7]
        for line in (git / "packed-refs").read_text().splitlines():
            if line.endswith(" " + ref):
                return line.split()[0][:7]
    except OSError:
        pass
    return ""


# ----------------------------------------------------------------------------------------------
# The instance.

def curve(t):
    r = 1 + 0.3 * np.sin(7 * t) + 0.1 * np.sin(31 * t)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def wavy_ring(n):
    """n vertices of the curve equally spaced along its length (counter-clockwise) and the
    spacing: equal angles would crowd the vertices where the lobes are steep."""
    t = np.linspace(0.0, 2 * np.pi, 16 * n + 1)
    p = curve(t)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    ring = curve(np.interp(np.arange(n) * s[-1] / n, s, t))
    return ring, s[-1] / n


def boundary_distance(ring, tree, p):
    """Distance of points to the ring: to the two edges at the nearest vertex (enough for a
    smooth, densely sampled curve)."""
    _, i = tree.query(p)
    best = np.full(len(p), np.inf)
    for j in (i - 1, i):
        a, b = ring[j % len(ring)], ring[(j + 1) % len(ring)]
        ab = b - a
        s = np.clip(((p - a) * ab).sum(axis=1) / (ab * ab).sum(axis=1), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(p - a - s[:, None] * ab).T))
    return best


def terrain(xy, rng):
    u = (xy[:, 0] + 1.4) / 2.8
    v = (xy[:, 1] + 1.4) / 2.8
    return (np.sin(6 * u) + np.sin(9 * v + 1) + 0.5 * np.sin(23 * (u + v))
            + 0.05 * rng.normal(size=len(xy)))


def make_instance(n_boundary, n_inside, margin, seed):
    """(ring, inner, vertex_z, inner_z, info): rejection sampling in the curve's bounding box;
    kept points are inside the curve and at least margin * h_b from the ring (the chord between
    two vertices is within h_b^2 / 8 of the curve, so they are inside the polygon too)."""
    rng = np.random.default_rng([seed, n_boundary, n_inside])
    ring, spacing = wavy_ring(n_boundary)
    tree = cKDTree(ring)
    kept, rejected, closest_raw = [], 0, np.inf
    while sum(len(c) for c in kept) < n_inside:
        c = rng.uniform(-1.4, 1.4, (2 * n_inside + 100, 2))
        r = np.hypot(c[:, 0], c[:, 1])
        c = c[r < 1 + 0.3 * np.sin(7 * np.arctan2(c[:, 1], c[:, 0]))
              + 0.1 * np.sin(31 * np.arctan2(c[:, 1], c[:, 0]))]
        d = boundary_distance(ring, tree, c)
        closest_raw = min(closest_raw, float(d.min()))
        rejected += int((d < margin * spacing).sum())
        kept.append(c[d >= margin * spacing])
    inner = np.concatenate(kept)[:n_inside]
    closest = float(boundary_distance(ring, tree, inner).min())
    info = dict(boundary_spacing=spacing,
                inner_spacing=float(np.sqrt(polygon_area(ring) / n_inside)), margin_h_b=margin,
                rejected_near_boundary=rejected, closest_sampled_h_b=closest_raw / spacing,
                closest_kept_h_b=closest / spacing)
    return ring, inner, terrain(ring, rng), terrain(inner, rng), info


def polygon_area(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def near_boundary_polygon(core, n, delta, margin, seed):
    """The instance plus one point delta h_b inside the middle of the edge after the ring's
    innermost vertex (a concave spot: a circle through that edge's ends and the point takes in
    the ring beyond them)."""
    ring, inner, vz, iz, info = make_instance(n, n, margin, seed)
    i = int(np.argmin(np.hypot(ring[:, 0], ring[:, 1])))
    a, b = ring[i], ring[(i + 1) % len(ring)]
    inward = np.array([a[1] - b[1], b[0] - a[0]]) / np.hypot(*(b - a))  # the ring is CCW
    point = (a + b) / 2 + delta * info["boundary_spacing"] * inward
    return core.prepare_polygon(ring, (), np.vstack([inner, point]), np.append(iz, iz.mean()),
                                vertex_z=vz)


def near_boundary_child(spec_json, plugins):
    """Child mode: has_triangulation of one near_boundary_polygon; one JSON line on stdout."""
    spec = json.loads(spec_json)
    sys.path.insert(0, plugins)
    from optimal_tin import core
    from optimal_tin.core.polygon import has_triangulation
    polygon = near_boundary_polygon(core, spec["n"], spec["delta"], spec["margin"], spec["seed"])
    t0 = time.perf_counter()
    feasible = has_triangulation(polygon, spec["k"], time_limit=spec["time_limit"])
    print(json.dumps(dict(feasible=feasible, seconds=round(time.perf_counter() - t0, 3))))


# ----------------------------------------------------------------------------------------------
# Measurement.

def reset_peak():
    """Reset VmHWM to the current RSS (Linux >= 4.0), so that each measurement has its own peak."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def measure(run, repeat):
    """Best wall of up to ``repeat`` runs (fewer, but 2, once REPEAT_BUDGET_S is spent), the
    result of the best run, the peak RSS of the first run and its growth over the RSS before
    (later runs would also count the result kept from an earlier one)."""
    resettable = reset_peak()
    rss_before = status_mib("VmRSS")
    walls, best, peak, cpu = [], None, None, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        result = run()
        walls.append(time.perf_counter() - t0)
        peak = status_mib("VmHWM") if peak is None else peak
        if walls[-1] == min(walls):
            best, cpu = result, time.process_time() - c0  # all threads: robust to other load
        del result
        if sum(walls) > REPEAT_BUDGET_S and len(walls) >= 2:  # one run alone is too noisy
            break
    return dict(walls=walls, wall=min(walls), cpu=cpu, tin=best,
                peak_mib=peak if resettable else None,
                step_mib=peak - rss_before if resettable else None)


def stage_split(stats, wall):
    out = {key[8:]: round(float(stats.get(key, 0.0)), 4) for key in STAGES}
    out["python"] = round(wall - sum(out.values()), 4)  # integer programs, measures, Tin
    return out


def stats_dict(stats):
    return {key: (round(v, 6) if isinstance(v, float) else v) for key, v in stats.items()}


class Bench(Recorder):
    def __init__(self, args, core, plugins):
        self.args, self.core, self.plugins = args, core, plugins
        self.problems, self.notes, self.rows, self.count = [], [], [], 0
        self.run_id = datetime.datetime.now().strftime("%Y-%m-%dT%H:%M:%S")
        self.common = {"run_id": self.run_id, "date": datetime.date.today().isoformat(),
                       "cores": os.cpu_count(), "host": platform.node(), "commit": head_commit(),
                       "quick": args.quick, "python": platform.python_version(),
                       "numpy": np.__version__, **native_info(plugins)}
        self.jsonl = Path(args.jsonl) if args.jsonl else (None if args.quick else JSONL)

    # -- objectives 5-7 --------------------------------------------------------------------------

    def ring_only(self, sizes):
        """Theorems 2 and 4: the wavy star without points inside, objectives 5-7 against the
        length program (Theorem 1) on the same polygon."""
        core, args = self.core, self.args
        repeat = args.repeat or (1 if args.quick else 3)
        print(f"\n== ring only (no points inside), k = {args.k}: the dynamic programs of "
              "objectives 5-7 against least length on the same polygon ==", flush=True)
        for n in sizes:
            ring, _, vz, _, _ = make_instance(n, n, args.margin, args.seed)  # the sweep's ring
            polygon = core.prepare_polygon(ring, vertex_z=vz)
            base = measure(lambda: core.polygon_tin(polygon, args.k, core.OBJECTIVE_LENGTH,
                                                    smallest=False), repeat)
            for objective in COUPLED:
                run = measure(lambda: core.polygon_tin(polygon, args.k, objective,
                                                       smallest=False), repeat)
                r = run["tin"].report
                self.check(n, core.OBJECTIVES[objective], polygon, run["tin"])
                print(f"  N={n:<7d} {short(core.OBJECTIVES[objective]):8} {run['wall']:7.2f} s, "
                      f"length {base['wall']:6.2f} s: x{run['wall'] / base['wall']:.2f}; value "
                      f"{fmt(r.value)}; peak {run['peak_mib'] or 0:.0f} MiB", flush=True)
                self.record(dict(section="ring_only", dataset="wavy_star", n_boundary=n,
                                 n_inside=0, n=n, k=args.k, objective=objective,
                                 objective_name=core.OBJECTIVES[objective],
                                 wall_s=round(run["wall"], 4),
                                 ratio=round(run["wall"] / base["wall"], 2),
                                 baseline="polygon_tin_length", baseline_wall_s=round(base["wall"], 4),
                                 peak_rss_mib=round(run["peak_mib"], 1) if run["peak_mib"] else None,
                                 value=r.value, optimal=r.optimal, stats=stats_dict(r.stats)))

    def coupled_program(self, sizes=(1_000, 3_000, 10_000), ks=(1, 3)):
        """Objectives 5-7 on point sets: one integer program over all order-k triangles, against
        the least-length run (dynamic programs) on the same points."""
        core, args = self.core, self.args
        print("\n== point sets, objectives 5-7 by the integer program, against least length "
              "on the same points (uniform, the synthetic terrain) ==", flush=True)
        for n in sizes:
            rng = np.random.default_rng([args.seed, n])
            xy = rng.random((n, 2))
            z = terrain(xy, rng)
            points = core.prepare_points(xy, z)
            for k in ks:
                base = measure(lambda: core.orderk(points, k=k, objective=core.OBJECTIVE_LENGTH), 1)
                for objective in COUPLED:
                    run = measure(lambda: core.orderk(points, k=k, objective=objective,
                                                      time_limit=args.time_limit), 1)
                    r = run["tin"].report
                    size = r.faces[0]["candidate_triangles"] if r.faces else None
                    print(f"  n={n:<6d} k={k} {short(core.OBJECTIVES[objective]):8} "
                          f"{run['wall']:7.2f} s (length {base['wall']:5.2f} s), {size} order-k "
                          f"triangles, value {fmt(r.value)} (Delaunay {fmt(r.delaunay_value)}), "
                          f"{'OPTIMAL' if r.optimal else 'not proven optimal'}", flush=True)
                    self.record(dict(section="coupled_program", dataset="uniform", n=n, k=k,
                                     objective=objective, objective_name=core.OBJECTIVES[objective],
                                     wall_s=round(run["wall"], 4),
                                     ratio=round(run["wall"] / base["wall"], 2),
                                     baseline="orderk_length", baseline_wall_s=round(base["wall"], 4),
                                     peak_rss_mib=round(run["peak_mib"], 1) if run["peak_mib"] else None,
                                     value=r.value, delaunay_value=r.delaunay_value,
                                     optimal=r.optimal, candidate_triangles=size))

    # -- feasibility: the smallest k, and why the margin -----------------------------------------

    def feasibility(self, sizes, near_n=10_000):
        """Smallest k of each sweep instance, then whether k is feasible with one extra point
        delta h_b from the boundary (``near_boundary_polygon``)."""
        core, args = self.core, self.args
        print("\n== feasibility ==", flush=True)
        for n in sizes:
            ring, inner, vz, iz, info = make_instance(n, n, args.margin, args.seed)
            polygon = core.prepare_polygon(ring, (), inner, iz, vertex_z=vz)
            t0 = time.perf_counter()
            least = core.smallest_order(polygon, time_limit=args.time_limit)
            seconds = time.perf_counter() - t0
            print(f"  N={n}: smallest k with a triangulation {least} ({seconds:.1f} s)", flush=True)
            self.record(dict(section="feasibility", dataset="wavy_star", n_boundary=n, n_inside=n,
                             n=len(polygon.z), k=None, objective=None, wall_s=round(seconds, 3),
                             ratio=None, baseline=None, peak_rss_mib=None, smallest_k=least,
                             seed=args.seed, **rounded(info)))
        print(f"  N={near_n}, one more point delta h_b inside an edge at a concave vertex: an "
              f"order-{args.k} triangulation? (each in a child process: a crash is reported)",
              flush=True)
        for delta in (0.5, 0.1, 0.05, 0.03):
            spec = dict(n=near_n, delta=delta, k=args.k, margin=args.margin, seed=args.seed,
                        time_limit=args.time_limit)
            cmd = [sys.executable, __file__, "--near-child", json.dumps(spec), "--plugins",
                   str(self.plugins)]
            try:
                out = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
                rc, result = out.returncode, (json.loads(out.stdout.strip().splitlines()[-1])
                                              if out.returncode == 0 else None)
            except subprocess.TimeoutExpired:
                rc, result = None, None
            if result is None:
                why = ("timed out after 1800 s" if rc is None else
                       f"crashed (signal {-rc})" if rc < 0 else
                       f"failed (rc {rc}): {out.stderr.strip()[-300:]}")
                self.problem(f"has_triangulation, N={near_n}, point {delta} h_b from the boundary, "
                             f"k={args.k}: {why}")
                result = dict(feasible=None, seconds=None, status=why)
            else:
                print(f"    delta {delta:4.2f}: {'yes' if result['feasible'] else 'NO'} "
                      f"({result['seconds']:.1f} s)", flush=True)
            self.record(dict(section="near_boundary", dataset="wavy_star", n_boundary=near_n,
                             n_inside=near_n + 1, n=2 * near_n + 1, k=args.k, objective=None,
                             wall_s=result["seconds"], ratio=None, baseline=None,
                             peak_rss_mib=None, delta_h_b=delta, feasible=result["feasible"],
                             status=result.get("status", "ok"), seed=args.seed))

    # -- sweep ------------------------------------------------------------------------------------

    def sizes(self):
        if self.args.sizes:
            return [int(float(s)) for s in self.args.sizes.split(",")]
        return [10_000] if self.args.quick else [1_000, 10_000, 100_000]

    def sweep(self):
        core, args = self.core, self.args
        sizes = self.sizes()
        objectives = ([int(j) for j in args.objectives.split(",")] if args.objectives
                      else list(range(core.OBJECTIVE_CONVEX_EDGES)))
        repeat = args.repeat or (1 if args.quick else 3)
        print(f"\n== polygon_tin vs orderk on the same points, k = {args.k}, best of up to "
              f"{repeat} (fewer, but 2, once {REPEAT_BUDGET_S:.0f} s are spent), time_limit "
              f"{args.time_limit:.0f} s ==")
        print("  (N: boundary vertices = points inside; poly_s, pts_s: polygon_tin, orderk wall; "
              "ratio: poly_s / pts_s;\n   cpu x: the same for CPU seconds (all threads; less "
              "sensitive to other load); us/pt: polygon_tin per point (2N);\n   DT cand subd "
              "opt py: polygon_tin native stages and the rest (integer programs, measures), s; "
              "pts cand: orderk's\n   candidates stage; peak: VmHWM of each measurement, whole "
              "process; regions, maxsize, ILP: polygon_tin's fixed-edge\n   regions, largest "
              "region in triangles, faces given to the integer program; OPT: proven optimal "
              "(polygon/point set))")
        print(f"  {'N':>6} {'obj':>6} {'poly_s':>7} {'pts_s':>6} {'ratio':>5} {'cpu x':>5} "
              f"{'us/pt':>6} {'DT':>5} {'cand':>6} {'subd':>5} {'opt':>5} {'py':>5} "
              f"{'pts cand':>8} "
              f"{'peak MiB':>11} {'regions':>7} {'maxsize':>7} {'ILP':>4} {'OPT':>5}  value "
              "(polygon | point set)", flush=True)
        for n in sizes:
            t0 = time.perf_counter()
            ring, inner, vz, iz, info = make_instance(n, n, args.margin, args.seed)
            polygon = core.prepare_polygon(ring, (), inner, iz, vertex_z=vz)
            prepare_s = time.perf_counter() - t0
            points = core.prepare_points(polygon.xy, polygon.z)  # same points, order and z
            if polygon.dropped:
                self.problem(f"N={n}: prepare_polygon dropped {polygon.dropped} points the "
                             "sampler kept")
            print(f"  N={n}: h_b {info['boundary_spacing']:.3g}, inner spacing "
                  f"{info['inner_spacing']:.3g}, {info['rejected_near_boundary']} samples within "
                  f"{args.margin} h_b of the boundary rejected, closest kept "
                  f"{info['closest_kept_h_b']:.2f} h_b; instance + prepare_polygon "
                  f"{prepare_s:.1f} s", flush=True)
            for objective in objectives:
                self.one(n, objective, polygon, points, info, prepare_s, repeat)
                sys.stdout.flush()

    def one(self, n, objective, polygon, points, info, prepare_s, repeat):
        core, k = self.core, self.args.k
        name = core.OBJECTIVES[objective] if objective < len(core.OBJECTIVES) else str(objective)
        try:
            poly = measure(lambda: core.polygon_tin(
                polygon, k, objective, time_limit=self.args.time_limit, smallest=False), repeat)
        except core.NoTriangulationError as exc:
            self.note(f"N={n} {name}: no order-{k} triangulation ({exc})")
            return
        except core.InputError as exc:  # objectives the polygon API does not take
            self.note(f"N={n} {name}: polygon_tin refuses it: {exc}")
            return
        pts = measure(lambda: core.orderk(points, k=k, objective=objective, hull_minima=False,
                                          time_limit=self.args.time_limit), repeat)
        tin, r, ptin = poly["tin"], poly["tin"].report, pts["tin"]
        self.check(n, name, polygon, tin)
        total = len(polygon.z)
        split = stage_split(r.stats, poly["wall"])
        rec = dict(section="sweep", dataset="wavy_star", n_boundary=polygon.num_boundary,
                   n_inside=total - polygon.num_boundary, n=total, k=k, objective=objective,
                   objective_name=name, wall_s=round(poly["wall"], 4),
                   ratio=round(poly["wall"] / pts["wall"], 2), baseline="orderk_pointset",
                   peak_rss_mib=round(poly["peak_mib"], 1) if poly["peak_mib"] else None,
                   walls_s=[round(w, 4) for w in poly["walls"]], cpu_s=round(poly["cpu"], 4),
                   cpu_ratio=round(poly["cpu"] / pts["cpu"], 2),
                   us_per_point=round(1e6 * poly["wall"] / total, 2),
                   step_bytes_per_point=round(poly["step_mib"] * MIB / total, 1)
                   if poly["step_mib"] is not None else None,
                   stages_s=split, report_seconds=round(r.seconds, 4),
                   value=r.value, optimal=r.optimal, num_polygons=r.num_polygons,
                   max_polygon_triangles=r.max_polygon_triangles,
                   exact_fallback_faces=r.exact_fallback_faces,
                   faces_not_optimal=sum(1 for f in r.faces if not f["optimal"]),
                   stats=stats_dict(r.stats),
                   pointset_wall_s=round(pts["wall"], 4),
                   pointset_walls_s=[round(w, 4) for w in pts["walls"]],
                   pointset_cpu_s=round(pts["cpu"], 4),
                   pointset_peak_rss_mib=round(pts["peak_mib"], 1) if pts["peak_mib"] else None,
                   pointset_step_bytes_per_point=round(pts["step_mib"] * MIB / total, 1)
                   if pts["step_mib"] is not None else None,
                   pointset_stages_s=stage_split(ptin.report.stats, pts["wall"]),
                   pointset_value=ptin.report.value, pointset_optimal=ptin.report.optimal,
                   pointset_num_polygons=ptin.report.num_polygons,
                   pointset_max_polygon_triangles=ptin.report.max_polygon_triangles,
                   pointset_exact_fallback_faces=ptin.report.exact_fallback_faces,
                   pointset_stats=stats_dict(ptin.report.stats),
                   prepare_polygon_s=round(prepare_s, 3), time_limit_s=self.args.time_limit,
                   seed=self.args.seed, z=Z_FORMULA, **rounded(info))
        self.record(rec)
        self.rows.append(rec)
        peak = (f"{rec['peak_rss_mib'] or 0:.0f}/{rec['pointset_peak_rss_mib'] or 0:.0f}")
        optimal = f"{'yes' if r.optimal else 'NO'}/{'yes' if ptin.report.optimal else 'NO'}"
        print(f"  {n:6d} {short(name):>6} {poly['wall']:7.2f} {pts['wall']:6.2f} "
              f"{rec['ratio']:5.2f} {rec['cpu_ratio']:5.2f} {rec['us_per_point']:6.1f} "
              f"{split['delaunay']:5.2f} "
              f"{split['candidates']:6.2f} {split['subdivision']:5.2f} {split['optimize']:5.2f} "
              f"{split['python']:5.2f} {rec['pointset_stages_s']['candidates']:8.2f} {peak:>11} "
              f"{r.num_polygons:7d} {r.max_polygon_triangles:7d} {r.exact_fallback_faces:4d} "
              f"{optimal:>5}  {fmt(r.value)} | {fmt(ptin.report.value)}", flush=True)

    def check(self, n, name, polygon, tin):
        """The polygon TIN is a triangulation of the polygon with orders <= k (cheap checks)."""
        nb, total = polygon.num_boundary, len(polygon.z)
        if len(tin.triangles) != 2 * (total - nb) + nb - 2:
            self.problem(f"N={n} {name}: {len(tin.triangles)} triangles, a polygon with {nb} "
                         f"vertices and {total - nb} points inside has {2 * (total - nb) + nb - 2}")
        t = tin.triangles.astype(np.int64)
        keys = np.concatenate([np.minimum(t[:, a], t[:, b]) * total + np.maximum(t[:, a], t[:, b])
                               for a, b in ((0, 1), (1, 2), (2, 0))])
        e = polygon.boundary.astype(np.int64)
        missing = ~np.isin(e.min(axis=1) * total + e.max(axis=1), keys)
        if missing.any():
            self.problem(f"N={n} {name}: {int(missing.sum())} boundary edges not in the TIN")
        top = int(tin.order.max())
        if top > self.args.k:
            self.problem(f"N={n} {name}: a triangle of order {top} > k = {self.args.k}")

    def summary(self):
        big = max((r["n_boundary"] for r in self.rows), default=None)
        if big is None:
            return
        print(f"\nthe issue's benchmark: N_b = N_in = {big}, k = {self.args.k}")
        for r in (r for r in self.rows if r["n_boundary"] == big):
            print(f"  {r['objective_name']:30} polygon_tin {r['wall_s']:6.2f} s, orderk "
                  f"{r['pointset_wall_s']:6.2f} s: x{r['ratio']:.2f} (CPU x{r['cpu_ratio']:.2f}); "
                  "peak "
                  f"{r['peak_rss_mib']} / {r['pointset_peak_rss_mib']} MiB (growth "
                  f"{r['step_bytes_per_point']} / {r['pointset_step_bytes_per_point']} B per "
                  "point); "
                  f"{'OPTIMAL' if r['optimal'] else 'not proven optimal'}")
        print("time per point (us, polygon_tin / orderk), per N:")
        for n in sorted({r["n_boundary"] for r in self.rows}):
            cells = [f"{short(r['objective_name'])} {r['us_per_point']:.1f} / "
                     f"{1e6 * r['pointset_wall_s'] / r['n']:.1f}"
                     for r in self.rows if r["n_boundary"] == n]
            print(f"  N={n:<7d} " + ";  ".join(cells))


def rounded(info):
    return {key: (round(v, 6) if isinstance(v, float) else v) for key, v in info.items()}


def short(name):
    return {"fewest local minima": "minima", "least total edge length": "length",
            "largest smallest angle": "angle", "smallest largest triangle area": "area",
            "shortest longest edge": "edge", "most convex edges": "convex",
            "smallest largest area ratio of adjacent triangles": "ratio",
            "smallest largest vertex degree": "degree"}.get(name, name[:6])


def fmt(value):
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.6g}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="N = 1e4, one run, no feasibility")
    parser.add_argument("--sizes", help="comma-separated N (default 1000,10000,100000)")
    parser.add_argument("--k", type=int, default=3)
    parser.add_argument("--objectives", help="comma-separated objectives (default: all)")
    parser.add_argument("--repeat", type=int, help="runs per measurement (default 3; quick 1)")
    parser.add_argument("--margin", type=float, default=0.5,
                        help="reject points closer than this many boundary spacings (0.5)")
    parser.add_argument("--seed", type=int, default=20261217)
    parser.add_argument("--time-limit", type=float, default=120.0,
                        help="seconds for the integer programs of one run (default 120)")
    parser.add_argument("--jsonl", help=f"append here (default {JSONL.relative_to(REPO)}; "
                        "--quick appends only with this option)")
    parser.add_argument("--near-child", help=argparse.SUPPRESS)
    parser.add_argument("--plugins", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.near_child:
        near_boundary_child(args.near_child, args.plugins)
        return
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # still remove the snapshot
    core, plugins = import_snapshot()
    try:
        bench = Bench(args, core, plugins)
        print(f"Polygon benchmark {bench.run_id} on {os.cpu_count()} cores, commit "
              f"{bench.common['commit']}, native module {bench.common.get('native_sha1')} built "
              f"{bench.common.get('native_mtime')}, load average {os.getloadavg()[0]:.2f}",
              flush=True)
        bench.sweep()
        bench.summary()
        bench.ring_only(bench.sizes())
        bench.coupled_program(*(((1_000,), (1,)) if args.quick else ()))
        if not args.quick:  # last: an infeasible polygon takes the native code's rarer paths
            bench.feasibility(bench.sizes())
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
