"""Tests of plugin/io: the direct GeoPackage writer and the Arrow point reader, checked through
OGR, SQLite's rtreecheck() and GDAL's GeoPackage validator.

Run: /usr/bin/python3 -m pytest tests/test_gpkg_io.py
"""
import importlib
import os
import sqlite3
import struct
import sys
import time
import types
from pathlib import Path

import numpy as np
import pytest
from osgeo import gdal, ogr, osr
from scipy.spatial import Delaunay

REPO = Path(__file__).resolve().parents[1]

# How the modules under test are imported: straight from plugin/ (not the staged copy in
# build/plugins, which may be stale or absent) under a private package name.  The placeholder
# packages below have a __path__ but run no __init__.py, because plugin/core/__init__.py imports
# the native module, which need not be built for these tests; `from ..core.errors import ...`
# in the modules resolves to plugin/core/errors.py.  The private name cannot clash with a real
# `optimal_tin` that other tests import.
PKG = "_otin_io_under_test"
for name, folder in ((PKG, "plugin"), (f"{PKG}.core", "plugin/core"), (f"{PKG}.io", "plugin/io")):
    if name not in sys.modules:
        module = types.ModuleType(name)
        module.__path__ = [str(REPO / folder)]
        sys.modules[name] = module
# The native writer optimal_tin.io._gpkg as CMake builds it (build/native/_gpkg*.so): found by
# gpkg_write's `from . import _gpkg` through the package path.  Every test runs with it and with
# the pure-Python writer (the fallback when it is missing); see the `backend` fixture.
NATIVE_DIR = str(REPO / "build" / "native")
if NATIVE_DIR not in sys.modules[f"{PKG}.io"].__path__:
    sys.modules[f"{PKG}.io"].__path__.append(NATIVE_DIR)
gw = importlib.import_module(f"{PKG}.io.gpkg_write")
NATIVE = gw._gpkg
rd = importlib.import_module(f"{PKG}.io.ogr_read")
CanceledError = importlib.import_module(f"{PKG}.core.errors").CanceledError

gdal.UseExceptions()
ogr.UseExceptions()
osr.UseExceptions()


# ---------------------------------------------------------------------------------------------
# helpers


@pytest.fixture(autouse=True, params=["native", "python"])
def backend(request, monkeypatch):
    """Run every test with the native bulk writer and with the pure-Python one."""
    if request.param == "native":
        assert NATIVE is not None, "the native module _gpkg is not built: run `make build`"
        monkeypatch.setattr(gw, "_gpkg", NATIVE)
    else:
        monkeypatch.setattr(gw, "_gpkg", None)
    return request.param


def utm_srs(code=32631):
    ref = osr.SpatialReference()
    ref.ImportFromEPSG(code)
    return gw.Srs("EPSG", code, ref.ExportToWkt(["FORMAT=WKT2_2019"]), ref.GetName())


def mesh(n=400, seed=0):
    """xyz (UTM-like doubles using all 17 digits), ccw triangles, sorted unique edges."""
    rng = np.random.default_rng(seed)
    local = rng.random((n, 2)) * 1000.0
    tri = Delaunay(local).simplices.astype(np.int64)
    a, b, c = (local[tri[:, i]] for i in range(3))
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    tri[cw] = tri[cw][:, [0, 2, 1]]
    xyz = np.column_stack([local[:, 0] + 500000.0 + 1.0 / 3.0, local[:, 1] + 6123456.0 + 1.0 / 7.0,
                           rng.random(n) * 100.0 - 20.0])
    edges = np.unique(np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]),
                              axis=1), axis=0)
    return xyz, tri, edges


def tin_layer(xyz, tri, name="tin"):
    m = len(tri)
    return gw.Layer(name, "POLYGON Z", xyz, tri, {
        "area": np.linspace(0.1, 1e6, m) / 3.0,
        "order": np.arange(m, dtype=np.int32) - 7,
        "big": np.arange(m, dtype=np.int64) * 10**12,
        "flat": np.arange(m) % 3 == 0,
    })


def features(path, layer_name):
    ds = ogr.Open(str(path))
    layer = ds.GetLayerByName(layer_name)
    out = [(f.GetFID(), f.GetGeometryRef().Clone() if f.GetGeometryRef() else None, f.items())
           for f in layer]
    return out


def rtree_ids(path, rtree, box):
    minx, maxx, miny, maxy = box
    with sqlite3.connect(path) as con:
        return sorted(r[0] for r in con.execute(
            f'SELECT id FROM "{rtree}" WHERE minx <= ? AND maxx >= ? AND miny <= ? AND maxy >= ?',
            (maxx, minx, maxy, miny)))


def sql(path, statement, *args):
    con = sqlite3.connect(path)
    try:
        return con.execute(statement, args).fetchall()
    finally:
        con.close()


def validate(path):
    from osgeo_utils.samples import validate_gpkg
    assert validate_gpkg.check(str(path), abort_at_first_error=False, extra_checks=True,
                               warning_as_error=True) == []
    assert sql(path, "PRAGMA integrity_check") == [("ok",)]


def folder_files(folder):
    return sorted(os.listdir(folder))


# ---------------------------------------------------------------------------------------------
# writer


def test_polygon_round_trip_is_bit_exact(tmp_path):
    xyz, tri, _ = mesh()
    path = tmp_path / "tin.gpkg"
    layer = tin_layer(xyz, tri)
    gw.write_layers(path, [layer], utm_srs(), replace_file=True)
    validate(path)

    ds = ogr.Open(str(path))
    lyr = ds.GetLayerByName("tin")
    assert lyr.GetGeomType() == ogr.wkbPolygon25D
    assert lyr.GetFeatureCount() == len(tri)
    assert lyr.GetFIDColumn() == "fid" and lyr.GetGeometryColumn() == "geom"
    assert lyr.GetSpatialRef().GetAuthorityCode(None) == "32631"
    defn = lyr.GetLayerDefn()
    types_ = {defn.GetFieldDefn(i).GetName(): (defn.GetFieldDefn(i).GetType(),
                                               defn.GetFieldDefn(i).GetSubType())
              for i in range(defn.GetFieldCount())}
    assert types_ == {"area": (ogr.OFTReal, ogr.OFSTNone),
                      "order": (ogr.OFTInteger, ogr.OFSTNone),  # int32: MEDIUMINT
                      "big": (ogr.OFTInteger64, ogr.OFSTNone),
                      "flat": (ogr.OFTInteger, ogr.OFSTBoolean)}
    ring = tri[:, [0, 1, 2, 0]]
    for i, feature in enumerate(lyr):
        assert feature.GetFID() == i + 1
        geom = feature.GetGeometryRef()
        assert geom.GetGeometryCount() == 1
        assert np.array_equal(np.array(geom.GetGeometryRef(0).GetPoints()), xyz[ring[i]])
        assert feature["area"] == layer.fields["area"][i]
        assert feature["order"] == layer.fields["order"][i]
        assert feature["big"] == layer.fields["big"][i]
        assert feature["flat"] == int(layer.fields["flat"][i])
    used = xyz[np.unique(tri)]
    extent = (used[:, 0].min(), used[:, 1].min(), used[:, 0].max(), used[:, 1].max())
    assert sql(path, "SELECT min_x, min_y, max_x, max_y FROM gpkg_contents") == [extent]
    minx, maxx, miny, maxy = lyr.GetExtent()  # GDAL parses the extent via 15-digit text
    assert np.allclose((minx, miny, maxx, maxy), extent, rtol=1e-14, atol=0)
    assert sql(path, "SELECT geometry_type_name, z, m, srs_id FROM gpkg_geometry_columns") == [
        ("POLYGON", 1, 0, 32631)]
    assert sql(path, "PRAGMA application_id")[0][0] == 0x47504B47
    assert sql(path, "PRAGMA user_version")[0][0] == 10200
    assert sql(path, "PRAGMA journal_mode") == [("delete",)]
    assert folder_files(tmp_path) == ["tin.gpkg"]  # no journal, WAL or temp file left


def test_lines_points_and_several_layers_in_one_file(tmp_path):
    xyz, tri, edges = mesh(300, seed=1)
    path = tmp_path / "all.gpkg"
    layers = [tin_layer(xyz, tri),
              gw.Layer("edges", "LINESTRING Z", xyz, edges, {"length": np.ones(len(edges))}),
              gw.Layer("nodes", "POINT Z", xyz, np.arange(len(xyz)), {})]
    gw.write_layers(path, layers, utm_srs(), replace_file=True)
    validate(path)
    ds = ogr.Open(str(path))
    assert sorted(ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())) == [
        "edges", "nodes", "tin"]
    edge_layer, node_layer = ds.GetLayerByName("edges"), ds.GetLayerByName("nodes")
    assert edge_layer.GetGeomType() == ogr.wkbLineString25D
    assert node_layer.GetGeomType() == ogr.wkbPoint25D
    got = np.array([f.GetGeometryRef().GetPoints() for f in edge_layer])
    assert np.array_equal(got, xyz[edges])
    got = np.array([f.GetGeometryRef().GetPoint() for f in node_layer])
    assert np.array_equal(got, xyz)
    for name in ("tin", "edges", "nodes"):
        assert sql(path, f"SELECT rtreecheck('rtree_{name}_geom')") == [("ok",)]
    assert sql(path, "SELECT count(DISTINCT srs_id) FROM gpkg_geometry_columns") == [(1,)]


@pytest.mark.parametrize("m_points", [3, 40, 60, 2000, 9000])
def test_rtree_matches_sqlite_and_brute_force(tmp_path, m_points):
    """Sizes give a root-only tree, two and three levels."""
    xyz, tri, _ = mesh(m_points, seed=m_points)
    path = tmp_path / "r.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(), replace_file=True)
    assert sql(path, "SELECT rtreecheck('rtree_tin_geom')") == [("ok",)]
    pts = xyz[tri]
    boxes = np.stack([pts[:, :, 0].min(1), pts[:, :, 0].max(1), pts[:, :, 1].min(1),
                      pts[:, :, 1].max(1)], axis=1)
    # The stored leaf boxes are exactly what SQLite's own insert would store (float32, outward).
    reference = sqlite3.connect(":memory:")
    reference.execute("CREATE VIRTUAL TABLE r USING rtree(id, minx, maxx, miny, maxy)")
    reference.executemany("INSERT INTO r VALUES (?, ?, ?, ?, ?)",
                          zip(range(1, len(tri) + 1), *boxes.T.tolist()))
    ours = sql(path, "SELECT * FROM rtree_tin_geom ORDER BY id")
    assert ours == reference.execute("SELECT * FROM r ORDER BY id").fetchall()
    boxes32 = np.array(ours)[:, 1:]
    assert (boxes32[:, 0::2] <= boxes[:, 0::2]).all()
    assert (boxes32[:, 1::2] >= boxes[:, 1::2]).all()

    rng = np.random.default_rng(5)
    ds = ogr.Open(str(path))
    lyr = ds.GetLayerByName("tin")
    geoms = {f.GetFID(): f.GetGeometryRef().Clone() for f in lyr}
    lo, hi = xyz[:, :2].min(0), xyz[:, :2].max(0)
    for _ in range(25):
        a, b = np.sort(rng.uniform(lo, hi, (2, 2)), axis=0)
        query = (a[0], b[0], a[1], b[1])
        brute32 = np.flatnonzero((boxes32[:, 0] <= b[0]) & (boxes32[:, 1] >= a[0]) &
                                 (boxes32[:, 2] <= b[1]) & (boxes32[:, 3] >= a[1])) + 1
        assert rtree_ids(path, "rtree_tin_geom", query) == brute32.tolist()
        assert rtree_ids(path, "rtree_tin_geom", query) == sorted(
            r[0] for r in reference.execute("SELECT id FROM r WHERE minx <= ? AND maxx >= ? AND "
                                            "miny <= ? AND maxy >= ?", (b[0], a[0], b[1], a[1])))
        # OGR's spatial filter (rtree candidates, then an exact geometry test) must find every
        # triangle that a brute force over the float64 boxes plus the same exact test finds.
        rect = ogr.CreateGeometryFromWkt(f"POLYGON (({a[0]} {a[1]},{b[0]} {a[1]},{b[0]} {b[1]},"
                                         f"{a[0]} {b[1]},{a[0]} {a[1]}))")
        brute64 = np.flatnonzero((boxes[:, 0] <= b[0]) & (boxes[:, 1] >= a[0]) &
                                 (boxes[:, 2] <= b[1]) & (boxes[:, 3] >= a[1])) + 1
        expected = [int(i) for i in brute64 if geoms[int(i)].Intersects(rect)]
        lyr.SetSpatialFilterRect(a[0], a[1], b[0], b[1])
        assert sorted(f.GetFID() for f in lyr) == expected
        lyr.SetSpatialFilter(None)


@pytest.mark.parametrize("page_size", [1024, 4096])
def test_rtree_bulk_load_deep_trees_and_other_page_sizes(page_size):
    """135 000 boxes: four levels with 51 cells per node (page size >= 1292), five with the
    39-cell nodes of 1024-byte pages.  Compared with SQLite's own rtree row by row and by query."""
    rng = np.random.default_rng(page_size)
    m = 135000
    lo = rng.random((m, 2)) * [1e4, 1e4] + [-5e3, 6e6]  # negative and large coordinates
    size = rng.exponential(3.0, (m, 2))
    boxes = np.column_stack([lo[:, 0], lo[:, 0] + size[:, 0], lo[:, 1], lo[:, 1] + size[:, 1]])
    con = sqlite3.connect(":memory:", isolation_level=None)
    con.execute(f"PRAGMA page_size = {page_size}")
    con.execute("BEGIN")
    con.execute("CREATE VIRTUAL TABLE r USING rtree(id, minx, maxx, miny, maxy)")
    gw.rtree_bulk_load(con, "r", boxes)
    con.execute("COMMIT")
    depth = con.execute("SELECT rtreedepth(data) FROM r_node WHERE nodeno = 1").fetchone()[0]
    assert depth >= 3
    assert con.execute("SELECT rtreecheck('r')").fetchone() == ("ok",)
    con.execute("BEGIN")
    con.execute("CREATE VIRTUAL TABLE s USING rtree(id, minx, maxx, miny, maxy)")
    con.executemany("INSERT INTO s VALUES (?, ?, ?, ?, ?)",
                    zip(range(1, m + 1), *boxes.T.tolist()))
    con.execute("COMMIT")
    assert con.execute("SELECT * FROM r ORDER BY id").fetchall() == con.execute(
        "SELECT * FROM s ORDER BY id").fetchall()
    for _ in range(20):
        x, y = rng.uniform([-5e3, 6e6], [5e3, 6e6 + 1e4])
        w = rng.exponential(200.0)
        q = ("SELECT id FROM {} WHERE minx <= ? AND maxx >= ? AND miny <= ? AND maxy >= ? "
             "ORDER BY id")
        args = (x + w, x, y + w, y)
        assert con.execute(q.format("r"), args).fetchall() == con.execute(q.format("s"),
                                                                          args).fetchall()
    # the tree stays maintainable by SQLite itself: deletes, updates and inserts
    con.execute("BEGIN")
    con.execute("DELETE FROM r WHERE id % 7 = 0")
    con.execute("UPDATE r SET minx = minx - 1000 WHERE id % 11 = 0")
    con.executemany("INSERT INTO r VALUES (?, ?, ?, ?, ?)",
                    [(m + i, i, i + 1.5, 6e6 + i, 6e6 + i + 2) for i in range(1, 2000)])
    con.execute("COMMIT")
    assert con.execute("SELECT rtreecheck('r')").fetchone() == ("ok",)
    assert con.execute("SELECT count(*) FROM r").fetchone() == (m - m // 7 + 1999,)
    con.close()


def test_triggers_keep_the_index_right_when_ogr_edits(tmp_path):
    xyz, tri, _ = mesh(500, seed=2)
    path = tmp_path / "edit.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(), replace_file=True)
    ds = ogr.Open(str(path), 1)
    lyr = ds.GetLayerByName("tin")
    feature = ogr.Feature(lyr.GetLayerDefn())
    feature.SetGeometry(ogr.CreateGeometryFromWkt("POLYGON Z ((1 2 3, 4 2 3, 1 6 3, 1 2 3))"))
    feature["order"] = 99
    assert lyr.CreateFeature(feature) == 0
    new_fid = feature.GetFID()
    moved = lyr.GetFeature(10)
    moved.SetGeometry(ogr.CreateGeometryFromWkt("POLYGON Z ((7 7 0, 9 7 0, 7 9 0, 7 7 0))"))
    assert lyr.SetFeature(moved) == 0
    assert lyr.DeleteFeature(20) == 0
    ds = None
    assert sql(path, "SELECT rtreecheck('rtree_tin_geom')") == [("ok",)]
    rows = dict((r[0], r[1:]) for r in sql(path, "SELECT * FROM rtree_tin_geom"))
    assert rows[new_fid] == (1.0, 4.0, 2.0, 6.0)
    assert rows[10] == (7.0, 9.0, 7.0, 9.0)
    assert 20 not in rows and len(rows) == len(tri)
    assert sql(path, "SELECT feature_count FROM gpkg_ogr_contents WHERE table_name = 'tin'") == [
        (len(tri),)]
    validate(path)


def test_add_table_replaces_same_name_and_keeps_others(tmp_path):
    xyz, tri, edges = mesh(200, seed=3)
    path = tmp_path / "multi.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(), replace_file=False)  # creates
    gw.write_layers(path, [gw.Layer("edges", "LINESTRING Z", xyz, edges, {})], utm_srs())
    ds = ogr.Open(str(path))
    assert sorted(ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())) == ["edges", "tin"]
    ds = None
    # Same name again (other case, other geometry, fewer rows): replaced, edges untouched.
    before_edges = features(path, "edges")
    gw.write_layers(path, [gw.Layer("TIN", "POINT Z", xyz, np.arange(5), {"v": np.arange(5.0)})],
                    utm_srs())
    ds = ogr.Open(str(path))
    names = sorted(ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount()))
    assert names == ["TIN", "edges"]
    assert ds.GetLayerByName("TIN").GetGeomType() == ogr.wkbPoint25D
    assert ds.GetLayerByName("TIN").GetFeatureCount() == 5
    ds = None
    after_edges = features(path, "edges")
    assert [(f, g.ExportToIsoWkt(), a) for f, g, a in before_edges] == [
        (f, g.ExportToIsoWkt(), a) for f, g, a in after_edges]
    # SQLite names are case-insensitive: the old rtree was dropped and "rtree_TIN_geom" is new
    assert sql(path, "SELECT name FROM sqlite_master WHERE type = 'table' AND name LIKE "
                     "'rtree_tin_geom'") == [("rtree_TIN_geom",)]
    assert sql(path, "SELECT rtreecheck('rtree_TIN_geom'), count(*) FROM rtree_TIN_geom") == [
        ("ok", 5)]
    assert sql(path, "SELECT count(*) FROM gpkg_spatial_ref_sys WHERE srs_id = 32631") == [(1,)]
    validate(path)
    # replace_file=True: only the new layer remains.
    gw.write_layers(path, [gw.Layer("only", "POINT Z", xyz, np.arange(3), {})], None,
                    replace_file=True)
    ds = ogr.Open(str(path))
    assert [ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())] == ["only"]
    assert sql(path, "SELECT srs_id FROM gpkg_geometry_columns") == [(0,)]
    validate(path)
    assert folder_files(tmp_path) == ["multi.gpkg"]


def test_add_table_to_a_gdal_made_geopackage(tmp_path):
    path = tmp_path / "gdal.gpkg"
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(path))
    ref = osr.SpatialReference()
    ref.ImportFromEPSG(32631)
    lyr = ds.CreateLayer("points", ref, ogr.wkbPoint25D)
    feature = ogr.Feature(lyr.GetLayerDefn())
    feature.SetGeometry(ogr.CreateGeometryFromWkt("POINT Z (500100 6123500 3)"))
    lyr.CreateFeature(feature)
    ds = None
    xyz, tri, _ = mesh(100, seed=4)
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs())
    validate(path)
    ds = ogr.Open(str(path))
    assert ds.GetLayerByName("points").GetFeatureCount() == 1
    assert ds.GetLayerByName("tin").GetFeatureCount() == len(tri)
    # the existing EPSG:32631 row is reused, not duplicated
    assert sql(path, "SELECT count(*) FROM gpkg_spatial_ref_sys WHERE organization_coordsys_id = "
                     "32631") == [(1,)]


def test_empty_layer_and_undefined_srs(tmp_path):
    path = tmp_path / "empty.gpkg"
    gw.write_layers(path, [gw.Layer("none", "POLYGON Z", np.zeros((0, 3)),
                                    np.zeros((0, 3), np.int32), {"a": np.zeros(0)})], None)
    validate(path)
    ds = ogr.Open(str(path))
    lyr = ds.GetLayerByName("none")
    assert lyr.GetFeatureCount() == 0 and lyr.GetGeomType() == ogr.wkbPolygon25D
    assert sql(path, "SELECT rtreecheck('rtree_none_geom')") == [("ok",)]
    assert sql(path, "SELECT min_x, srs_id FROM gpkg_contents") == [(None, 0)]


def cancel_after(calls):
    state = {"n": 0}

    def is_canceled():
        state["n"] += 1
        return state["n"] > calls
    return is_canceled


def test_cancel_of_a_new_file_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(gw, "CHUNK", 200)
    xyz, tri, _ = mesh(2000, seed=6)
    path = tmp_path / "new.gpkg"
    with pytest.raises(CanceledError):
        gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(), is_canceled=cancel_after(5))
    assert folder_files(tmp_path) == []
    with pytest.raises(CanceledError):  # in the rtree phase
        gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(), replace_file=True,
                        is_canceled=cancel_after(len(tri) // 200 + 3))
    assert folder_files(tmp_path) == []


def test_cancel_or_failure_on_an_existing_file_keeps_the_old_tables(tmp_path, monkeypatch):
    monkeypatch.setattr(gw, "CHUNK", 200)
    xyz, tri, edges = mesh(2000, seed=7)
    path = tmp_path / "old.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri), gw.Layer("edges", "LINESTRING Z", xyz, edges, {})],
                    utm_srs(), replace_file=True)
    snapshot = path.read_bytes()
    before = {name: features(path, name) for name in ("tin", "edges")}

    def unchanged():
        validate(path)
        ds = ogr.Open(str(path))
        assert sorted(ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())) == [
            "edges", "tin"]
        ds = None
        for name, rows in before.items():
            assert [(f, g.ExportToIsoWkb(), a) for f, g, a in features(path, name)] == [
                (f, g.ExportToIsoWkb(), a) for f, g, a in rows]
        assert sql(path, "SELECT rtreecheck('rtree_tin_geom')") == [("ok",)]
        assert folder_files(tmp_path) == ["old.gpkg"]

    replacement = tin_layer(xyz[::-1].copy(), tri)
    extra = gw.Layer("extra", "POINT Z", xyz, np.arange(len(xyz)), {})
    # add-table form: cancel while writing a replacement for "tin" plus a new table
    with pytest.raises(CanceledError):
        gw.write_layers(path, [extra, replacement], utm_srs(), is_canceled=cancel_after(12))
    unchanged()

    # an exception from inside the write (here from the per-chunk callback, which both writers
    # call between chunks, the native one from C++) rolls back too
    calls = []

    def failing(*args):
        calls.append(1)
        if len(calls) == 3:
            raise OSError("disk full (simulated)")
        return False
    with pytest.raises(OSError):
        gw.write_layers(path, [replacement], utm_srs(), is_canceled=failing)
    assert len(calls) == 3
    unchanged()
    with pytest.raises(OSError):  # same on the temp-file route
        calls.clear()
        gw.write_layers(path, [replacement], utm_srs(), replace_file=True, is_canceled=failing)
    assert path.read_bytes() == snapshot
    # a failure late in the add-table route: in the copy into the existing file
    real_finish = gw._finish_layer

    def failing_finish(*args, **kwargs):
        raise OSError("disk full (simulated, while copying)")
    monkeypatch.setattr(gw, "_finish_layer", failing_finish)
    with pytest.raises(OSError):
        gw.write_layers(path, [extra, replacement], utm_srs())
    monkeypatch.setattr(gw, "_finish_layer", real_finish)
    unchanged()

    # replace_file=True: the old file survives a cancel byte for byte
    with pytest.raises(CanceledError):
        gw.write_layers(path, [replacement], utm_srs(), replace_file=True,
                        is_canceled=cancel_after(8))
    assert path.read_bytes() == snapshot
    unchanged()


def test_bad_input_is_rejected_before_anything_is_written(tmp_path):
    xyz, tri, _ = mesh(100)
    path = tmp_path / "bad.gpkg"
    good = tin_layer(xyz, tri)
    bad_length = gw.Layer("bad", "POLYGON Z", xyz, tri, {"a": np.zeros(len(tri) - 1)})
    with pytest.raises(ValueError, match="field 'a' has shape"):
        gw.write_layers(path, [good, bad_length], utm_srs())
    assert folder_files(tmp_path) == []
    cases = [
        gw.Layer("x", "POLYGON Z", xyz, tri[:, :2], {}),                       # wrong width
        gw.Layer("x", "POLYGON Z", xyz, tri + len(xyz), {}),                  # out of range
        gw.Layer("x", "MULTIPOLYGON Z", xyz, tri, {}),                        # unknown geometry
        gw.Layer("gpkg_x", "POINT Z", xyz, np.arange(3), {}),                 # reserved name
        gw.Layer("x", "POINT Z", xyz, np.arange(3), {"fid": np.arange(3)}),   # taken field name
        gw.Layer("x", "POINT Z", xyz, np.arange(3), {"c": np.zeros(3, complex)}),
    ]
    nan_xyz = xyz.copy()
    nan_xyz[tri[0, 0], 2] = np.nan
    cases.append(gw.Layer("x", "POLYGON Z", nan_xyz, tri, {}))
    for layer in cases:
        with pytest.raises(ValueError):
            gw.write_layers(path, [layer], utm_srs())
    with pytest.raises(ValueError, match="share a table name"):
        gw.write_layers(path, [good, tin_layer(xyz, tri, "TIN")], utm_srs())
    assert folder_files(tmp_path) == []
    # an existing file that is not a GeoPackage is neither used nor damaged
    other = tmp_path / "notes.gpkg"
    other.write_bytes(b"not a database" * 100)
    with pytest.raises(ValueError, match="not a GeoPackage"):
        gw.write_layers(other, [good], utm_srs())
    assert other.read_bytes() == b"not a database" * 100


def test_progress_is_rate_limited_and_ends_at_one(tmp_path, monkeypatch):
    monkeypatch.setattr(gw, "CHUNK", 100)
    xyz, tri, _ = mesh(6000, seed=8)
    calls = []
    gw.write_layers(tmp_path / "p.gpkg", [tin_layer(xyz, tri)], utm_srs(),
                    progress=lambda f: calls.append((time.monotonic(), f)))
    values = [f for _, f in calls]
    assert values == sorted(values) and values[-1] == 1.0 and len(values) >= 2
    assert all(0.0 <= v <= 1.0 for v in values)
    gaps = np.diff([t for t, _ in calls[:-1]])
    assert (gaps >= 0.045).all()


def test_srs_wkt2_is_stored_as_wkt1_and_read_back(tmp_path):
    xyz, tri, _ = mesh(50)
    path = tmp_path / "crs.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs(28992), replace_file=True)
    definition = sql(path, "SELECT definition FROM gpkg_spatial_ref_sys WHERE srs_id = 28992")
    assert definition[0][0].startswith("PROJCS[")
    ds = ogr.Open(str(path))  # keep the dataset alive while its layer is used
    ref = ds.GetLayer(0).GetSpatialRef()
    expected = osr.SpatialReference()
    expected.ImportFromEPSG(28992)
    assert ref.IsSame(expected)


def test_rtree_fallback_when_shadow_tables_are_protected(tmp_path, monkeypatch, backend):
    monkeypatch.setattr(gw, "_gpkg", None)  # the Python writer's fallback (sqlite3 connections)
    def refuse(*args, **kwargs):
        raise sqlite3.OperationalError("table rtree_tin_geom_node may not be modified")
    monkeypatch.setattr(gw, "rtree_bulk_load", refuse)
    xyz, tri, _ = mesh(300)
    path = tmp_path / "fallback.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri)], utm_srs())
    assert sql(path, "SELECT rtreecheck('rtree_tin_geom')") == [("ok",)]
    assert sql(path, "SELECT count(*) FROM rtree_tin_geom") == [(len(tri),)]
    validate(path)


def dump(path):
    """Every table of the file, row by row (gpkg_contents without its timestamp)."""
    con = sqlite3.connect(path)
    try:
        schema = sorted(con.execute("SELECT type, name, tbl_name, sql FROM sqlite_master "
                                    "WHERE name NOT LIKE 'sqlite_autoindex%'"))
        tables = {}
        for kind, name, _, statement in schema:
            if kind != "table" or statement.startswith("CREATE VIRTUAL"):
                continue
            columns = "*" if name != "gpkg_contents" else (
                "table_name, data_type, identifier, description, min_x, min_y, max_x, max_y, "
                "srs_id")
            tables[name] = con.execute(f'SELECT {columns} FROM "{name}" ORDER BY 1, 2').fetchall()
        return schema, tables
    finally:
        con.close()


def test_native_and_python_writers_write_the_same_tables(tmp_path, monkeypatch, backend):
    """Table by table, byte by byte: features, blobs, metadata and the rtree shadow tables (the
    same STR node contents), on the new-file and on the add-table route."""
    # Each run of the fixture compares both writers, on a different mesh (a three-level rtree).
    size, seed = {"native": (9000, 11), "python": (9500, 12)}[backend]
    xyz, tri, edges = mesh(size, seed=seed)
    layer_sets = [
        [tin_layer(xyz, tri), gw.Layer("edges", "LINESTRING Z", xyz, edges, {
            "v0": edges[:, 0].astype(np.int64), "length": np.full(len(edges), np.nan)}),
         gw.Layer("nodes", "POINT Z", xyz, np.arange(len(xyz)), {
             "deg": np.arange(len(xyz), dtype=np.int16), "u": np.arange(len(xyz), dtype=np.uint32)})],
        [gw.Layer("more", "POINT Z", xyz, np.arange(77), {"k": np.arange(77) % 2 == 1})],
    ]
    files = {}
    for name, module in (("native", NATIVE), ("python", None)):
        monkeypatch.setattr(gw, "_gpkg", module)
        path = tmp_path / f"{name}.gpkg"
        gw.write_layers(path, layer_sets[0], utm_srs(), replace_file=True)
        new_route = dump(path)
        gw.write_layers(path, layer_sets[1], utm_srs(32632))  # add-table route, a new srs
        validate(path)
        files[name] = (path, new_route, dump(path))
    (npath, n_new, n_added), (ppath, p_new, p_added) = files["native"], files["python"]
    for native, python in ((n_new, p_new), (n_added, p_added)):
        assert native[0] == python[0]  # the same schema (tables, rtrees, triggers)
        assert native[1].keys() == python[1].keys()
        for table in python[1]:
            assert native[1][table] == python[1][table], table
    assert "rtree_tin_geom_node" in n_added[1] and len(n_added[1]["rtree_tin_geom_node"]) > 300
    for name in ("tin", "edges", "nodes", "more"):
        rtree = f"rtree_{name}_geom"
        assert sql(npath, f"SELECT rtreecheck('{rtree}')") == [("ok",)]
        box = (500200.0, 500400.0, 6123600.0, 6123800.0)
        assert rtree_ids(npath, rtree, box) == rtree_ids(ppath, rtree, box)
    assert sql(npath, "SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = 'more'") == [
        (32632,)]


# ---------------------------------------------------------------------------------------------
# reader


def ogr_points(tmp_path, name, geom_type, wkts, fields=None, driver="GPKG", options=()):
    ext = {"GPKG": "gpkg", "ESRI Shapefile": "shp", "CSV": "csv", "GeoJSON": "geojson"}[driver]
    path = tmp_path / f"{name}.{ext}"
    ds = ogr.GetDriverByName(driver).CreateDataSource(str(path))
    ref = osr.SpatialReference()
    ref.ImportFromEPSG(32631)
    lyr = ds.CreateLayer(name, ref if driver != "CSV" else None, geom_type, list(options))
    for field, kind in (fields or {}).items():
        lyr.CreateField(ogr.FieldDefn(field, kind))
    for i, wkt in enumerate(wkts):
        feature = ogr.Feature(lyr.GetLayerDefn())
        if wkt is not None:
            feature.SetGeometry(ogr.CreateGeometryFromWkt(wkt))
        for field in fields or {}:
            if fields[field] == ogr.OFTString:
                feature[field] = f"s{i}"
            elif i % 4 != 3:
                feature[field] = i * 0.25
        lyr.CreateFeature(feature)
    ds = None
    return path


def test_read_point_z_exact_and_fast_path(tmp_path):
    xyz, _, _ = mesh(3000, seed=9)
    path = tmp_path / "pz.gpkg"
    gw.write_layers(path, [gw.Layer("pts", "POINT Z", xyz, np.arange(len(xyz)), {})], utm_srs())
    calls = []
    res = rd.read_points(path, progress=calls.append)
    assert np.array_equal(res.xy, xyz[:, :2]) and np.array_equal(res.z, xyz[:, 2])
    assert res.xy.dtype == np.float64 and res.xy.flags.c_contiguous
    assert res.fids.tolist() == list(range(1, len(xyz) + 1))
    assert res.geometry_type == "POINT Z" and res.has_z and res.skipped == 0
    assert "32631" in res.srs_wkt
    assert calls[-1] == 1.0
    # the feature-loop fallback gives the same arrays
    ds = ogr.Open(str(path))
    slow = rd._read_loop(ds.GetLayer(0), None, -1, None, None)
    assert np.array_equal(np.concatenate(slow[0]), np.column_stack([res.xy, res.z]))


def test_read_fallback_loop_when_arrow_is_unavailable(tmp_path, monkeypatch):
    path = ogr_points(tmp_path, "mp", ogr.wkbMultiPoint25D,
                      ["MULTIPOINT Z ((1 2 3), (4 5 6))", None, "MULTIPOINT Z ((7 8 9))"],
                      {"h": ogr.OFTReal})
    fast = rd.read_points(path, z_field="h")
    monkeypatch.setattr(rd, "_read_arrow", lambda *a: None)
    slow = rd.read_points(path, z_field="h")
    for a, b in ((fast.xy, slow.xy), (fast.z, slow.z), (fast.fids, slow.fids)):
        assert np.array_equal(a, b, equal_nan=True)
    assert fast.skipped == slow.skipped == 1
    assert fast.first_skipped == slow.first_skipped == 2


def test_read_xy_points_with_z_field_and_nulls(tmp_path):
    wkts = [f"POINT ({500000 + i / 3} {6e6 + i / 7})" for i in range(8)] + [None, "POINT EMPTY"]
    path = ogr_points(tmp_path, "p2", ogr.wkbPoint, wkts, {"height": ogr.OFTReal,
                                                           "label": ogr.OFTString})
    res = rd.read_points(path)
    assert res.z is None and not res.has_z and res.geometry_type == "POINT"
    assert res.skipped == 2 and res.first_skipped == 9 and len(res.xy) == 8
    assert res.xy[:, 0].tolist() == [500000 + i / 3 for i in range(8)]
    res = rd.read_points(path, z_field="HEIGHT")  # OGR field names are case-insensitive
    expected = [i * 0.25 if i % 4 != 3 else np.nan for i in range(8)]  # NULL -> NaN
    assert np.array_equal(res.z, expected, equal_nan=True)
    with pytest.raises(ValueError, match="'label'"):
        rd.read_points(path, z_field="label")
    with pytest.raises(ValueError, match="'nope'"):
        rd.read_points(path, z_field="nope")


def test_read_multipoint_is_exploded_with_the_feature_fid(tmp_path):
    path = ogr_points(tmp_path, "mpz", ogr.wkbMultiPoint25D, [
        "MULTIPOINT Z ((1 2 3), (4 5 6))", "MULTIPOINT Z ((7 8 9))", "MULTIPOINT Z EMPTY",
        "MULTIPOINT Z ((10 11 12), (13 14 15), (16 17 18))"])
    res = rd.read_points(path)
    assert res.geometry_type == "MULTIPOINT Z" and res.has_z
    assert res.xy.tolist() == [[1, 2], [4, 5], [7, 8], [10, 11], [13, 14], [16, 17]]
    assert res.z.tolist() == [3, 6, 9, 12, 15, 18]
    assert res.fids.tolist() == [1, 1, 2, 4, 4, 4]
    assert res.skipped == 1 and res.first_skipped == 3


def test_read_rejects_non_point_layers_and_reads_empty_ones(tmp_path):
    xyz, tri, edges = mesh(30)
    path = tmp_path / "mixed.gpkg"
    gw.write_layers(path, [tin_layer(xyz, tri),
                           gw.Layer("edges", "LINESTRING Z", xyz, edges, {}),
                           gw.Layer("nothing", "POINT Z", xyz, np.zeros(0, np.int64), {})],
                    utm_srs())
    with pytest.raises(ValueError, match="'tin' is a POLYGON Z layer; choose a point layer"):
        rd.read_points(path, "tin")
    with pytest.raises(ValueError, match="LINESTRING Z layer"):
        rd.read_points(f"{path}|layername=edges")
    with pytest.raises(ValueError, match="no layer 'missing'"):
        rd.read_points(path, "missing")
    res = rd.read_points(path, "nothing")
    assert res.xy.shape == (0, 2) and res.z.shape == (0,) and res.fids.shape == (0,)
    assert res.skipped == 0 and res.first_skipped is None and res.has_z


@pytest.mark.parametrize("driver,options", [("ESRI Shapefile", ()), ("GeoJSON", ()),
                                            ("CSV", ("GEOMETRY=AS_WKT",))])
def test_read_other_drivers(tmp_path, driver, options):
    if driver == "CSV":  # OGR writes CSV WKT with 15 significant digits
        coords = [(500000 + i / 4, 6e6 + i / 8, i * 1.5) for i in range(20)]
    else:
        coords = [(500000 + i / 3, 6e6 + i / 7, i * 1.5) for i in range(20)]
    wkts = ["POINT Z (%r %r %r)" % c for c in coords]
    path = ogr_points(tmp_path, "o", ogr.wkbPoint25D, wkts, {"h": ogr.OFTReal}, driver, options)
    res = rd.read_points(path)
    assert np.array_equal(np.column_stack([res.xy, res.z]), coords)
    first_fid = 0 if driver in ("ESRI Shapefile", "GeoJSON") else 1
    assert res.fids.tolist() == list(range(first_fid, first_fid + 20))
    if driver != "CSV":  # CSV fields are strings unless typed
        z = rd.read_points(path, z_field="h").z
        assert np.array_equal(z, [i * 0.25 if i % 4 != 3 else np.nan for i in range(20)],
                              equal_nan=True)


def wkb_point(x, y, z=None, m=None, little=True, style="iso"):
    e = "<" if little else ">"
    dims = (z is not None, m is not None)
    if style == "iso":
        code = 1 + {(False, False): 0, (True, False): 1000, (False, True): 2000,
                    (True, True): 3000}[dims]
    else:  # "25D": the old OGC/OGR high-bit flags
        code = 1 | (0x80000000 if dims[0] else 0) | (0x40000000 if dims[1] else 0)
    values = [v for v in (x, y, z, m) if v is not None]
    return struct.pack(f"{e}BI{len(values)}d", 1 if little else 0, code, *values)


def wkb_multipoint(points, little=True, z=True):
    e = "<" if little else ">"
    return struct.pack(f"{e}BII", 1 if little else 0, 1004 if z else 4, len(points)) + b"".join(
        points)


def test_wkb_parser_byte_orders_and_type_styles():
    records = [
        wkb_point(1.5, 2.5, 3.5),                                  # ISO PointZ LE
        wkb_point(4.0, 5.0, 6.0, little=False),                    # ISO PointZ BE
        wkb_point(7.0, 8.0, 9.0, style="25D"),                     # 0x80000001 LE
        wkb_point(10.0, 11.0, 12.0, little=False, style="25D"),    # 0x80000001 BE
        None,
        wkb_point(13.0, 14.0),                                     # XY
        wkb_point(15.0, 16.0, 17.0, 18.0),                         # ZM: M dropped
        wkb_point(19.0, 20.0, m=21.0, little=False),               # M only: no z
        wkb_multipoint([wkb_point(22.0, 23.0, 24.0, little=False), wkb_point(25.0, 26.0, 27.0)],
                       little=False),
        wkb_point(float("nan"), float("nan"), float("nan")),       # POINT Z EMPTY
    ]
    for blob in records:  # the fixtures are valid WKB
        if blob is not None:
            ogr.CreateGeometryFromWkb(blob)
    xyz, owner, skipped = rd._parse_wkb_column(np.array(records, dtype=object))
    nan = np.nan
    assert np.array_equal(xyz, [[1.5, 2.5, 3.5], [4, 5, 6], [7, 8, 9], [10, 11, 12],
                                [13, 14, nan], [15, 16, 17], [19, 20, nan], [22, 23, 24],
                                [25, 26, 27]], equal_nan=True)
    assert owner.tolist() == [0, 1, 2, 3, 5, 6, 7, 8, 8] and skipped.tolist() == [4, 9]
    # the fixed-size (void array) form of the same records
    same = [wkb_point(i, i + 0.5, -i, little=i % 2 == 0, style=("iso", "25D")[i % 3 == 0])
            for i in range(10)]
    xyz, owner, skipped = rd._parse_wkb_column(np.array(same, dtype="V29"))
    assert xyz.tolist() == [[i, i + 0.5, -i] for i in range(10)] and len(skipped) == 0
    with pytest.raises(ValueError, match="not a point"):
        line = np.empty(1, object)
        line[0] = bytes(ogr.CreateGeometryFromWkt("LINESTRING (0 0, 1 1)").ExportToIsoWkb())
        rd._parse_wkb_column(line)


def test_read_big_endian_25d_blobs_stored_in_a_geopackage(tmp_path):
    """Other software may store 25D or big-endian WKB; GDAL passes it through the Arrow stream."""
    xyz, _, _ = mesh(50)
    path = tmp_path / "be.gpkg"
    gw.write_layers(path, [gw.Layer("pts", "POINT Z", xyz, np.arange(len(xyz)), {})], utm_srs())
    con = sqlite3.connect(path)
    # the rtree triggers need the ST_* functions GDAL/QGIS provide; these stand-ins suffice
    envelope = lambda blob: ogr.CreateGeometryFromWkb(bytes(blob[8:])).GetEnvelope()  # noqa: E731
    con.create_function("ST_IsEmpty", 1, lambda blob: 0)
    for i, name in enumerate(("ST_MinX", "ST_MaxX", "ST_MinY", "ST_MaxY")):
        con.create_function(name, 1, lambda blob, i=i: envelope(blob)[i])
    for fid, (x, y, z) in enumerate(xyz.tolist(), start=1):
        header = b"GP\x00\x01" + struct.pack("<i", 32631)
        con.execute("UPDATE pts SET geom = ? WHERE fid = ?",
                    (header + wkb_point(x, y, z, little=fid % 2 == 0, style="25D"), fid))
    con.commit()
    con.close()
    assert sql(path, "SELECT rtreecheck('rtree_pts_geom')") == [("ok",)]
    res = rd.read_points(path)
    assert np.array_equal(np.column_stack([res.xy, res.z]), xyz)


def test_read_cancel(tmp_path):
    xyz, _, _ = mesh(100)
    path = tmp_path / "c.gpkg"
    gw.write_layers(path, [gw.Layer("pts", "POINT Z", xyz, np.arange(len(xyz)), {})], utm_srs())
    with pytest.raises(CanceledError):
        rd.read_points(path, is_canceled=lambda: True)
