"""I/O benchmark: our GeoPackage writer and point reader against OGR's feature loops.

    /usr/bin/python3 tests/benchmarks/bench_io.py [--sizes 200000,2000000] [--points 1000000]
        [--tin-points 1000000] [--no-ogr-write] [--no-rtree-routes]

Needs the native module built (make build): build/native/_gpkg*.so.  Writes 2e5 and 2e6
PolygonZ triangles (scipy Delaunay of uniform points at UTM-like coordinates, 3 fields) with
  ours (native)  write_layers with native/gpkg (the default when the module is built): new file,
                 and the add-table route (tables copied into an existing GeoPackage)
  ours (python)  write_layers with the pure-Python writer (the fallback): total, table only
                 (index step skipped), index only (rtree_bulk_load)
  ogr            feature loop in one transaction, SPATIAL_INDEX=NO and =YES (GDAL's deferred rtree)
  rtree (a-d)    the ways of filling the rtree that were considered for the writer
then the three layers of a 1e6-point TIN in one file (triangles, edges, vertices with the
fields the delaunaytin algorithm writes; native vs python), and reads 1e6 PointZ with
read_points (Arrow) vs an OGR feature loop.

Every measurement runs in its own fresh process (so peak RSS means something: VmHWM is reset
after the inputs are loaded, so it is the resident inputs plus what the step itself needs).
Prints a table and appends one JSON line per measurement to docs/benchmarks/io.jsonl:
{tool, n, dataset, wall_s, cpu_s, peak_rss_mib, ratio}, ratio = wall_s / wall_s of our tool for
the same task and n (ours = 1.0; 25 means 25x slower than ours).
"""
import argparse
import datetime
import importlib
import json
import os
import resource
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
PKG = "_otin_io_bench"


def load_io():
    """plugin/io modules under a private package name (see tests/test_gpkg_io.py for why), with
    the native writer from build/native."""
    for name, folder in ((PKG, "plugin"), (f"{PKG}.core", "plugin/core"),
                         (f"{PKG}.io", "plugin/io")):
        if name not in sys.modules:
            module = types.ModuleType(name)
            module.__path__ = [str(REPO / folder)]
            sys.modules[name] = module
    native = str(REPO / "build" / "native")
    if native not in sys.modules[f"{PKG}.io"].__path__:
        sys.modules[f"{PKG}.io"].__path__.append(native)
    return (importlib.import_module(f"{PKG}.io.gpkg_write"),
            importlib.import_module(f"{PKG}.io.ogr_read"))


# ---------------------------------------------------------------------------------------------
# inputs


def make_mesh(n_triangles, folder):
    from scipy.spatial import Delaunay
    path = folder / f"mesh_{n_triangles}.npz"
    rng = np.random.default_rng(n_triangles)
    n = n_triangles // 2 + 2  # a Delaunay triangulation of n points has ~2n triangles
    local = rng.random((n, 2)) * np.sqrt(n) * 10.0  # ~10 m spacing, like a LiDAR ground model
    tri = Delaunay(local).simplices.astype(np.int32)
    xyz = np.column_stack([local[:, 0] + 512345.678901, local[:, 1] + 6123456.789012,
                           rng.random(n) * 50.0])
    m = len(tri)
    np.savez(path, xyz=xyz, tri=tri, area=rng.random(m) * 100.0, slope=rng.random(m) * 45.0,
             order=rng.integers(0, 5, m).astype(np.int32))
    return path


def make_tin(n_points, folder):
    """The arrays delaunaytin writes for n_points (scipy Delaunay of uniform points)."""
    from scipy.spatial import Delaunay
    path = folder / f"tin_{n_points}.npz"
    rng = np.random.default_rng(n_points + 1)
    local = rng.random((n_points, 2)) * np.sqrt(n_points) * 10.0
    tri = Delaunay(local).simplices.astype(np.int32)
    xyz = np.column_stack([local[:, 0] + 512345.678901, local[:, 1] + 6123456.789012,
                           rng.random(n_points) * 50.0])
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    key = np.unique(e[:, 0].astype(np.int64) * n_points + e[:, 1])  # sorted unique edges
    edges = np.column_stack([key // n_points, key % n_points]).astype(np.int32)
    m, k = len(tri), len(edges)
    np.savez(path, xyz=xyz, tri=tri, edges=edges, ids=np.arange(1, n_points + 1),
             order=rng.integers(0, 9, m).astype(np.int32), area=rng.random(m) * 100,
             slope=rng.random(m) * 45, aspect=rng.random(m) * 360, angle=rng.random(m) * 60,
             length=rng.random(k) * 20, degree=rng.integers(3, 9, n_points).astype(np.int32))
    return path


def tin_layers(gw, tin):
    xyz, t, e, ids = tin["xyz"], tin["tri"], tin["edges"], tin["ids"]
    n = len(xyz)
    return [
        gw.Layer("triangles", "POLYGON Z", xyz, t, {
            "v0": ids[t[:, 0]], "v1": ids[t[:, 1]], "v2": ids[t[:, 2]], "order": tin["order"],
            "area": tin["area"], "slope_deg": tin["slope"], "aspect_deg": tin["aspect"],
            "min_angle_deg": tin["angle"]}),
        gw.Layer("edges", "LINESTRING Z", xyz, e, {
            "v0": ids[e[:, 0]], "v1": ids[e[:, 1]], "length": tin["length"]}),
        gw.Layer("vertices", "POINT Z", xyz, np.arange(n, dtype=np.int64), {
            "fid_in": ids, "z": xyz[:, 2], "degree": tin["degree"],
            "on_hull": np.zeros(n, np.int32), "local_min": np.zeros(n, np.int32)})]


def make_points(n, folder, gw):
    path = folder / f"points_{n}.gpkg"
    rng = np.random.default_rng(n)
    xyz = np.column_stack([rng.random(n) * 1e4 + 512345.678901, rng.random(n) * 1e4 + 6123456.7,
                           rng.random(n) * 50.0])
    gw.write_layers(path, [gw.Layer("points", "POINT Z", xyz, np.arange(n), {})],
                    gw.Srs("EPSG", 32631, _utm_wkt(), "WGS 84 / UTM zone 31N"), replace_file=True)
    return path


def _utm_wkt():
    from osgeo import osr
    ref = osr.SpatialReference()
    ref.ImportFromEPSG(32631)
    return ref.ExportToWkt()


def boxes_of(xyz, tri):
    pts = xyz[tri]
    return np.stack([pts[:, :, 0].min(1), pts[:, :, 0].max(1), pts[:, :, 1].min(1),
                     pts[:, :, 1].max(1)], axis=1)


# ---------------------------------------------------------------------------------------------
# one measurement per process


def cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def reset_peak_rss():
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets VmHWM to the current RSS (Linux >= 4.0)
    except OSError:
        pass


def peak_rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def fresh_rtree_db(path):
    if os.path.exists(path):
        os.remove(path)
    con = sqlite3.connect(path, isolation_level=None)
    for pragma in ("journal_mode = OFF", "synchronous = OFF", "cache_size = -262144"):
        con.execute(f"PRAGMA {pragma}")
    con.execute("BEGIN")
    con.execute("CREATE VIRTUAL TABLE r USING rtree(id, minx, maxx, miny, maxy)")
    return con


def ogr_write(mesh, out, spatial_index):
    from osgeo import ogr, osr
    xyz, tri = mesh["xyz"], mesh["tri"]
    area, slope, order = mesh["area"].tolist(), mesh["slope"].tolist(), mesh["order"].tolist()
    ref = osr.SpatialReference()
    ref.ImportFromEPSG(32631)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(out))
    layer = ds.CreateLayer("tin", ref, ogr.wkbPolygon25D,
                           [f"SPATIAL_INDEX={'YES' if spatial_index else 'NO'}"])
    for name, kind in (("area", ogr.OFTReal), ("slope", ogr.OFTReal), ("order", ogr.OFTInteger)):
        layer.CreateField(ogr.FieldDefn(name, kind))
    defn = layer.GetLayerDefn()
    layer.StartTransaction()
    for i, (a, b, c) in enumerate(tri.tolist()):
        ring = ogr.Geometry(ogr.wkbLinearRing)
        for v in (a, b, c, a):
            x, y, z = xyz[v]
            ring.AddPoint(x, y, z)
        poly = ogr.Geometry(ogr.wkbPolygon25D)
        poly.AddGeometry(ring)
        feature = ogr.Feature(defn)
        feature.SetGeometryDirectly(poly)
        feature.SetField(0, area[i])
        feature.SetField(1, slope[i])
        feature.SetField(2, order[i])
        layer.CreateFeature(feature)
    layer.CommitTransaction()
    ds = None  # GDAL builds its deferred rtree here


def worker(task):
    """Run one measurement described by task (a dict) and return its result dict."""
    gw, rd = load_io()
    out = Path(task["out"])
    if task["kind"] == "write":
        mesh = dict(np.load(task["input"]))
        xyz, tri = mesh["xyz"], mesh["tri"]
        layer = gw.Layer("tin", "POLYGON Z", xyz, tri, {
            "area": mesh["area"], "slope": mesh["slope"], "order": mesh["order"]})
        srs = gw.Srs("EPSG", 32631, _utm_wkt(), "WGS 84 / UTM zone 31N")
        tool = task["tool"]
        if tool.startswith("ours (python)"):
            gw._gpkg = None
        elif tool.startswith("ours (native)") and gw._gpkg is None:
            raise RuntimeError("build the native module first: make build")
        if tool == "ours (python): index only (rtree_bulk_load)":
            boxes = boxes_of(xyz, tri)
            con = fresh_rtree_db(out)
        if tool == "ours (native): add table to an existing file":
            gw.write_layers(out, [gw.Layer("other", "POINT Z", xyz, np.arange(10), {})], srs,
                            replace_file=True)
        reset_peak_rss()
        t0, c0 = time.perf_counter(), cpu_seconds()
        if tool in ("ours (native): table + index", "ours (python): table + index"):
            gw.write_layers(out, [layer], srs, replace_file=True)
        elif tool == "ours (native): add table to an existing file":
            gw.write_layers(out, [layer], srs, replace_file=False)
        elif tool == "ours (python): table only (index step skipped)":
            gw.rtree_bulk_load = lambda *args, **kwargs: None
            gw.write_layers(out, [layer], srs, replace_file=True)
        elif tool == "ours (python): index only (rtree_bulk_load)":
            gw.rtree_bulk_load(con, "r", boxes)
            con.execute("COMMIT")
        elif tool.startswith("ogr: feature loop"):
            ogr_write(mesh, out, spatial_index="SPATIAL_INDEX=YES" in tool)
        t1, c1 = time.perf_counter(), cpu_seconds()
        check = verify_write(tool, out, len(tri))
    elif task["kind"] == "write3":
        tin = dict(np.load(task["input"]))
        layers = tin_layers(gw, tin)
        srs = gw.Srs("EPSG", 32631, _utm_wkt(), "WGS 84 / UTM zone 31N")
        if task["tool"].startswith("ours (python)"):
            gw._gpkg = None
        elif gw._gpkg is None:
            raise RuntimeError("build the native module first: make build")
        reset_peak_rss()
        t0, c0 = time.perf_counter(), cpu_seconds()
        gw.write_layers(out, layers, srs, replace_file=False)  # as delaunaytin: a new file
        t1, c1 = time.perf_counter(), cpu_seconds()
        con = sqlite3.connect(out)
        check = ", ".join(
            f"{layer.name} {con.execute(f'SELECT count(*) FROM {layer.name}').fetchone()[0]} "
            f"rtree {con.execute(f'SELECT rtreecheck(?)', (f'rtree_{layer.name}_geom',)).fetchone()[0]}"
            for layer in layers)
        check += f", {os.path.getsize(out) / 2**20:.0f} MiB"
        con.close()
    elif task["kind"] == "rtree":
        mesh = dict(np.load(task["input"]))
        boxes = boxes_of(mesh["xyz"], mesh["tri"])
        m = len(boxes)
        con = fresh_rtree_db(out)
        route = task["tool"]
        if route.startswith("rtree (a)"):
            con.execute("CREATE TABLE b (id INTEGER PRIMARY KEY, minx, maxx, miny, maxy)")
            con.executemany("INSERT INTO b VALUES (?, ?, ?, ?, ?)",
                            zip(range(1, m + 1), *boxes.T.tolist()))
        if route.startswith(("rtree (b)", "rtree (c)")):
            rows = list(zip(range(1, m + 1), *boxes.T.tolist()))
            if route.startswith("rtree (c)"):
                rows = [rows[i] for i in gw.str_order(boxes, 51).tolist()]
        reset_peak_rss()
        t0, c0 = time.perf_counter(), cpu_seconds()
        if route.startswith("rtree (a)"):
            con.execute("INSERT INTO r SELECT * FROM b")
        elif route.startswith(("rtree (b)", "rtree (c)")):
            con.executemany("INSERT INTO r VALUES (?, ?, ?, ?, ?)", rows)
        elif route.startswith("rtree (d)"):
            gw.rtree_bulk_load(con, "r", boxes)
        con.execute("COMMIT")
        t1, c1 = time.perf_counter(), cpu_seconds()
        check = con.execute("SELECT rtreecheck('r')").fetchone()[0]
        check += f", {con.execute('SELECT count(*) FROM r').fetchone()[0]} rows"
        con.close()
    elif task["kind"] == "read":
        reset_peak_rss()
        t0, c0 = time.perf_counter(), cpu_seconds()
        if task["tool"] == "ours: read_points (Arrow)":
            res = rd.read_points(task["input"])
            xyz = np.column_stack([res.xy, res.z])
        else:
            from osgeo import ogr
            ds = ogr.Open(task["input"])
            layer = ds.GetLayer(0)
            coords, fids = [], []
            for feature in layer:
                geom = feature.GetGeometryRef()
                coords.append((geom.GetX(), geom.GetY(), geom.GetZ()))
                fids.append(feature.GetFID())
            xyz, fids = np.array(coords), np.array(fids, np.int64)
        t1, c1 = time.perf_counter(), cpu_seconds()
        check = f"{len(xyz)} points, checksum {float(np.abs(xyz).sum()):.6f}"
    return {"wall_s": t1 - t0, "cpu_s": c1 - c0, "peak_rss_mib": peak_rss_mib(), "check": check}


def verify_write(tool, out, m):
    """Not timed: the file the tool wrote is what it should be."""
    con = sqlite3.connect(out)
    try:
        if "index only" in tool:
            return con.execute("SELECT rtreecheck('r')").fetchone()[0]
        count = con.execute("SELECT count(*) FROM tin").fetchone()[0]
        index = "no index"
        if con.execute("SELECT 1 FROM sqlite_master WHERE name = 'rtree_tin_geom'").fetchone():
            index = con.execute("SELECT rtreecheck('rtree_tin_geom')").fetchone()[0]
            rows = con.execute("SELECT count(*) FROM rtree_tin_geom").fetchone()[0]
            index = f"rtree {index}, {rows} rows"
        assert count == m, (count, m)
        return f"{count} features, {index}"
    finally:
        con.close()


# ---------------------------------------------------------------------------------------------
# driver


def run(task):
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.run([sys.executable, __file__, "--worker", json.dumps(task)],
                          capture_output=True, text=True, env=env)
    if proc.returncode:
        raise RuntimeError(f"{task['tool']} failed:\n{proc.stderr}")
    if os.path.exists(task["out"]):
        os.remove(task["out"])
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="200000,2000000", help="triangle counts")
    parser.add_argument("--points", type=int, default=1000000, help="points to read")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--tin-points", type=int, default=1000000,
                        help="points of the three-layer TIN file (0: skip)")
    parser.add_argument("--no-ogr-write", action="store_true", help="skip the slow OGR writers")
    parser.add_argument("--no-rtree-routes", action="store_true",
                        help="skip the rtree (a)-(d) comparison")
    parser.add_argument("--jsonl", default=str(REPO / "docs" / "benchmarks" / "io.jsonl"))
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return

    gw, _ = load_io()
    folder = Path(tempfile.mkdtemp(prefix="bench_io_"))
    results = []
    try:
        plan = []
        for size in [int(s) for s in args.sizes.split(",") if s]:
            t = time.perf_counter()
            mesh_path = make_mesh(size, folder)
            m = len(np.load(mesh_path)["tri"])
            print(f"mesh of {m} triangles: {time.perf_counter() - t:.1f} s", flush=True)
            dataset = f"PolygonZ Delaunay, uniform points at UTM coordinates, 3 fields"
            write_tools = ["ours (native): table + index",
                           "ours (native): add table to an existing file",
                           "ours (python): table + index",
                           "ours (python): table only (index step skipped)",
                           "ours (python): index only (rtree_bulk_load)"]
            if not args.no_ogr_write:
                write_tools += ["ogr: feature loop, SPATIAL_INDEX=NO",
                                "ogr: feature loop, SPATIAL_INDEX=YES"]
            for tool in write_tools:
                plan.append(({"kind": "write", "tool": tool, "input": str(mesh_path),
                              "out": str(folder / "out.gpkg")}, m, dataset, "write"))
            for tool in () if args.no_rtree_routes else (
                    "rtree (a) INSERT INTO rtree SELECT from a bbox table",
                    "rtree (b) executemany, fid order",
                    "rtree (c) executemany, STR order",
                    "rtree (d) STR bulk load into shadow tables"):
                plan.append(({"kind": "rtree", "tool": tool, "input": str(mesh_path),
                              "out": str(folder / "rtree.sqlite")}, m,
                             "bboxes of the triangles, rtree fill only", "rtree"))
        if args.tin_points:
            t = time.perf_counter()
            tin_path = make_tin(args.tin_points, folder)
            tin = np.load(tin_path)
            m = len(tin["tri"]) + len(tin["edges"]) + args.tin_points
            print(f"TIN of {args.tin_points} points ({m} features): "
                  f"{time.perf_counter() - t:.1f} s", flush=True)
            for tool in ("ours (native): 3 layers, one file", "ours (python): 3 layers, one file"):
                plan.append(({"kind": "write3", "tool": tool, "input": str(tin_path),
                              "out": str(folder / "tin.gpkg")}, m,
                             f"triangles + edges + vertices of a {args.tin_points}-point TIN "
                             "with the delaunaytin fields", "write3"))
        if args.points:
            points_path = make_points(args.points, folder, gw)
            for tool in ("ours: read_points (Arrow)", "ogr: feature loop"):
                plan.append(({"kind": "read", "tool": tool, "input": str(points_path),
                              "out": str(folder / "none")}, args.points,
                             "PointZ GeoPackage, uniform points at UTM coordinates", "read"))
        for task, n, dataset, group in plan:
            result = run(task)
            row = {"tool": task["tool"], "n": n, "dataset": dataset, **result, "group": group}
            results.append(row)
            print(f"  {task['tool']:<48} n={n:>8}  {result['wall_s']:8.2f} s wall  "
                  f"{result['cpu_s']:8.2f} s cpu  {result['peak_rss_mib']:7.0f} MiB  "
                  f"[{result['check']}]", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)

    reference = {}
    for row in results:
        if row["tool"] in ("ours (native): table + index", "ours (native): 3 layers, one file",
                           "ours: read_points (Arrow)",
                           "rtree (d) STR bulk load into shadow tables"):
            reference[(row["group"], row["n"])] = row["wall_s"]
    when = datetime.datetime.now().isoformat(timespec="seconds")
    print()
    print(f"| tool | n | wall s | cpu s | peak RSS MiB | x ours |")
    print("|---|---|---|---|---|---|")
    with open(args.jsonl, "a") as out:
        for row in results:
            ref = reference.get((row["group"], row["n"]))
            ratio = row["wall_s"] / ref if ref else None
            print(f"| {row['tool']} | {row['n']} | {row['wall_s']:.2f} | {row['cpu_s']:.2f} | "
                  f"{row['peak_rss_mib']:.0f} | {ratio:.2f} |" if ratio else "")
            out.write(json.dumps({
                "tool": row["tool"], "n": row["n"], "dataset": row["dataset"],
                "wall_s": round(row["wall_s"], 4), "cpu_s": round(row["cpu_s"], 4),
                "peak_rss_mib": round(row["peak_rss_mib"], 1),
                "ratio": round(ratio, 3) if ratio else None,
                "check": row["check"], "date": when}) + "\n")
    print(f"\nappended {len(results)} lines to {args.jsonl}")


if __name__ == "__main__":
    main()
