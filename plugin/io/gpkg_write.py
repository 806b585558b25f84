"""Direct GeoPackage writer: no OGR/QGIS feature loop.

Why: an OGR or QGIS feature loop costs ~15 µs per feature plus 8-12 µs for GDAL's spatial index,
i.e. ~50 s for 2e6 triangles.  Here the rows of a table and its R-tree go into the file in bulk:
by the native module ``_gpkg`` (native/gpkg/gpkg_bulk.cpp: one prepared INSERT bound straight
from the numpy buffers, GIL released) or, when that module is missing, by sqlite3 + numpy (blobs
of a chunk built by one structured-array assignment, multi-row INSERT statements); both bulk-load
the R-tree (sort-tile-recursive) straight into the shadow tables of SQLite's rtree module.
See docs/benchmarks/io.jsonl (tests/benchmarks/bench_io.py) for the measured figures.

The file is a plain GeoPackage 1.2 as GDAL 3.6 writes it (same metadata tables, the same rtree
triggers, ``gpkg_ogr_contents`` with feature counts), so QGIS/GDAL read and later edit it normally.
No QGIS import here: the module needs sqlite3, numpy and (optionally, for WKT2 -> WKT1) osgeo.osr.
"""
import itertools
import math
import os
import sqlite3
import time
from dataclasses import dataclass

import numpy as np

try:
    # The native bulk writer (native/gpkg/gpkg_bulk.cpp, staged next to this file): the same
    # tables ~3x faster.  When it is missing (not built, or built for another Python) the
    # pure-Python writer below, the reference implementation, writes them instead.
    from . import _gpkg
except ImportError:
    _gpkg = None

__all__ = ["Srs", "Layer", "write_layers"]

APPLICATION_ID = 0x47504B47  # 'GPKG'
USER_VERSION = 10200         # GeoPackage 1.2.0, what GDAL 3.6 writes
RTREE_EXTENSION = "http://www.geopackage.org/spec120/#extension_rtree"
CHUNK = 16384                # rows per chunk (~15 ms): the cancel/progress granularity

_WGS84_WKT = (
    'GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,'
    'AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,'
    'AUTHORITY["EPSG","8901"]],UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],'
    'AXIS["Latitude",NORTH],AXIS["Longitude",EAST],AUTHORITY["EPSG","4326"]]')

# The core tables, declared as GDAL 3.6 declares them.
_BASE_SCHEMA = """
CREATE TABLE gpkg_spatial_ref_sys (srs_name TEXT NOT NULL,srs_id INTEGER NOT NULL PRIMARY KEY,
  organization TEXT NOT NULL,organization_coordsys_id INTEGER NOT NULL,definition TEXT NOT NULL,
  description TEXT);
CREATE TABLE gpkg_contents (table_name TEXT NOT NULL PRIMARY KEY,data_type TEXT NOT NULL,
  identifier TEXT UNIQUE,description TEXT DEFAULT '',last_change DATETIME NOT NULL DEFAULT
  (strftime('%Y-%m-%dT%H:%M:%fZ','now')),min_x DOUBLE, min_y DOUBLE,max_x DOUBLE, max_y DOUBLE,
  srs_id INTEGER,CONSTRAINT fk_gc_r_srs_id FOREIGN KEY (srs_id) REFERENCES
  gpkg_spatial_ref_sys(srs_id));
CREATE TABLE gpkg_ogr_contents(table_name TEXT NOT NULL PRIMARY KEY,feature_count INTEGER
  DEFAULT NULL);
CREATE TABLE gpkg_geometry_columns (table_name TEXT NOT NULL,column_name TEXT NOT NULL,
  geometry_type_name TEXT NOT NULL,srs_id INTEGER NOT NULL,z TINYINT NOT NULL,m TINYINT NOT NULL,
  CONSTRAINT pk_geom_cols PRIMARY KEY (table_name, column_name),CONSTRAINT uk_gc_table_name
  UNIQUE (table_name),CONSTRAINT fk_gc_tn FOREIGN KEY (table_name) REFERENCES
  gpkg_contents(table_name),CONSTRAINT fk_gc_srs FOREIGN KEY (srs_id) REFERENCES
  gpkg_spatial_ref_sys (srs_id));
CREATE TABLE gpkg_extensions (table_name TEXT,column_name TEXT,extension_name TEXT NOT NULL,
  definition TEXT NOT NULL,scope TEXT NOT NULL,CONSTRAINT ge_tce UNIQUE (table_name, column_name,
  extension_name));
"""

# The rtree maintenance triggers of the GeoPackage spec (F.3), in GDAL's spelling.  {t} is the
# quoted table, {r} the quoted rtree name, {n} the bare rtree name.  ST_* are provided by
# GDAL/QGIS/SpatiaLite at edit time; they are created after the bulk load so our inserts skip them.
_RTREE_TRIGGERS = [
    'CREATE TRIGGER "{n}_insert" AFTER INSERT ON {t} WHEN (new."geom" NOT NULL AND NOT '
    'ST_IsEmpty(NEW."geom")) BEGIN INSERT OR REPLACE INTO {r} VALUES (NEW."fid",'
    'ST_MinX(NEW."geom"), ST_MaxX(NEW."geom"),ST_MinY(NEW."geom"), ST_MaxY(NEW."geom")); END',
    'CREATE TRIGGER "{n}_update1" AFTER UPDATE OF "geom" ON {t} WHEN OLD."fid" = NEW."fid" AND '
    '(NEW."geom" NOTNULL AND NOT ST_IsEmpty(NEW."geom")) BEGIN INSERT OR REPLACE INTO {r} VALUES '
    '(NEW."fid",ST_MinX(NEW."geom"), ST_MaxX(NEW."geom"),ST_MinY(NEW."geom"), '
    'ST_MaxY(NEW."geom")); END',
    'CREATE TRIGGER "{n}_update2" AFTER UPDATE OF "geom" ON {t} WHEN OLD."fid" = NEW."fid" AND '
    '(NEW."geom" ISNULL OR ST_IsEmpty(NEW."geom")) BEGIN DELETE FROM {r} WHERE id = OLD."fid"; '
    'END',
    'CREATE TRIGGER "{n}_update3" AFTER UPDATE ON {t} WHEN OLD."fid" != NEW."fid" AND '
    '(NEW."geom" NOTNULL AND NOT ST_IsEmpty(NEW."geom")) BEGIN DELETE FROM {r} WHERE id = '
    'OLD."fid"; INSERT OR REPLACE INTO {r} VALUES (NEW."fid",ST_MinX(NEW."geom"), '
    'ST_MaxX(NEW."geom"),ST_MinY(NEW."geom"), ST_MaxY(NEW."geom")); END',
    'CREATE TRIGGER "{n}_update4" AFTER UPDATE ON {t} WHEN OLD."fid" != NEW."fid" AND '
    '(NEW."geom" ISNULL OR ST_IsEmpty(NEW."geom")) BEGIN DELETE FROM {r} WHERE id IN '
    '(OLD."fid", NEW."fid"); END',
    'CREATE TRIGGER "{n}_delete" AFTER DELETE ON {t} WHEN old."geom" NOT NULL BEGIN DELETE FROM '
    '{r} WHERE id = OLD."fid"; END',
]
# GDAL's feature-count bookkeeping (gpkg_ogr_contents), so featureCount() stays instant and right.
_COUNT_TRIGGERS = [
    'CREATE TRIGGER "trigger_insert_feature_count_{b}" AFTER INSERT ON {t} BEGIN UPDATE '
    'gpkg_ogr_contents SET feature_count = feature_count + 1 WHERE lower(table_name) = '
    'lower({s}); END',
    'CREATE TRIGGER "trigger_delete_feature_count_{b}" AFTER DELETE ON {t} BEGIN UPDATE '
    'gpkg_ogr_contents SET feature_count = feature_count - 1 WHERE lower(table_name) = '
    'lower({s}); END',
]


@dataclass
class Srs:
    """The layer CRS; pass None to write_layers for "undefined" (srs_id 0, as GDAL does)."""
    organization: str  # e.g. "EPSG"
    code: int          # e.g. 28992
    wkt: str           # definition (WKT1 or WKT2 string)
    name: str = ""


@dataclass
class Layer:
    name: str                    # table name
    geometry: str                # "POLYGON Z" | "LINESTRING Z" | "POINT Z"
    xyz: np.ndarray              # float64 (n, 3): vertex coordinates shared by all features
    connectivity: np.ndarray     # int (m, 3) triangles (ccw) | (m, 2) edges | (m,) point indices
    fields: dict                 # ordered {field name: numpy array (m,)}


@dataclass(frozen=True)
class _Kind:
    type_name: str   # gpkg_geometry_columns.geometry_type_name
    wkb_type: int    # ISO WKB type code
    ring: tuple      # which connectivity column each WKB point comes from (polygon: closed ring)


_KINDS = {
    "POLYGON Z": _Kind("POLYGON", 1003, (0, 1, 2, 0)),
    "LINESTRING Z": _Kind("LINESTRING", 1002, (0, 1)),
    "POINT Z": _Kind("POINT", 1001, (0,)),
}


def _q(name):
    """Quote an SQL identifier."""
    return '"' + name.replace('"', '""') + '"'


def _s(text):
    """Quote an SQL string literal (only for DDL, where parameters are not allowed)."""
    return "'" + text.replace("'", "''") + "'"


class _Progress:
    """Fraction of rows done, reported at most every 50 ms; also the cancel check."""

    def __init__(self, callback, is_canceled, total):
        self.callback, self.is_canceled = callback, is_canceled
        self.total, self.done, self.last = max(total, 1), 0, 0.0

    def step(self, rows):
        if self.is_canceled is not None and self.is_canceled():
            from ..core.errors import CanceledError  # lazy: keeps this module importable alone
            raise CanceledError("writing the GeoPackage was canceled")
        self.done += rows
        now = time.monotonic()
        if self.callback is not None and now - self.last >= 0.05:
            self.last = now
            self.callback(min(self.done / self.total, 1.0))


# ---------------------------------------------------------------------------------------------
# Geometry blobs


def _blob_dtype(kind):
    """Packed record = GeoPackage header + envelope (lines/polygons) + little-endian ISO WKB."""
    k = len(kind.ring)
    wkb_head = 9 if kind.wkb_type == 1002 else (13 if kind.wkb_type == 1003 else 5)
    fields = [("gp", "V8")]
    if k > 1:  # GDAL writes an XYZ envelope for 3D lines/polygons and none for points
        fields.append(("env", "<f8", (6,)))
    fields += [("wkb", f"V{wkb_head}"), ("xyz", "<f8", (k, 3))]
    return np.dtype(fields)


def _blob_constants(kind, srs_id):
    k = len(kind.ring)
    flags = 0x05 if k > 1 else 0x01  # bit 0: little endian; bits 1-3: envelope 2 = XYZ, 0 = none
    gp = b"GP\x00" + bytes([flags]) + int(srs_id).to_bytes(4, "little", signed=True)
    wkb = b"\x01" + kind.wkb_type.to_bytes(4, "little")
    if kind.wkb_type == 1003:
        wkb += (1).to_bytes(4, "little") + k.to_bytes(4, "little")
    elif kind.wkb_type == 1002:
        wkb += k.to_bytes(4, "little")
    return np.frombuffer(gp, "V8")[0], np.frombuffer(wkb, f"V{len(wkb)}")[0]


def iso_wkb(layer):
    """Little-endian ISO WKB of every feature of ``layer``, as one (m, size) uint8 array (the
    same bytes as the WKB part of the GeoPackage blobs; the feature-sink route uses it)."""
    kind = _KINDS[layer.geometry]
    conn = np.asarray(layer.connectivity)
    conn = conn.reshape(len(conn), -1)
    dtype = _blob_dtype(kind)
    dtype = np.dtype([(name, dtype.fields[name][0]) for name in ("wkb", "xyz")])
    rec = np.empty(len(conn), dtype)
    rec["wkb"] = _blob_constants(kind, 0)[1]
    xyz = np.asarray(layer.xyz, dtype=np.float64)
    for slot, j in enumerate(kind.ring):
        rec["xyz"][:, slot] = xyz[conn[:, j]]
    return rec.view(np.uint8).reshape(len(conn), -1)


def _blobs(kind, dtype, consts, xyz, conn):
    """Blobs (list of bytes) and float64 (c, 4) boxes minx, maxx, miny, maxy for a chunk."""
    corners = [xyz[conn[:, j]] for j in range(conn.shape[1])] if conn.ndim == 2 else [xyz[conn]]
    rec = np.empty(len(conn), dtype)
    rec["gp"], rec["wkb"] = consts
    for slot, j in enumerate(kind.ring):
        rec["xyz"][:, slot] = corners[j]
    lo, hi = corners[0].copy(), corners[0].copy()
    for c in corners[1:]:  # pairwise minimum/maximum: faster than a reduce over a short axis
        np.minimum(lo, c, out=lo)
        np.maximum(hi, c, out=hi)
    boxes = np.stack([lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1]], axis=1)
    if "env" in dtype.names:
        rec["env"][:, :4] = boxes
        rec["env"][:, 4], rec["env"][:, 5] = lo[:, 2], hi[:, 2]
    return rec.view(f"V{dtype.itemsize}").tolist(), boxes


def _insert_rows(con, table, columns):
    """INSERT the rows given as columns (Python lists of equal length).

    Why not executemany row by row: Python's per-statement overhead (~1.5 µs) dominates.  A
    multi-row VALUES statement of up to 999 parameters (the historic SQLite limit) binds the same
    values with one step per statement; measured 2.0 s instead of 3.6 s CPU for 2e6 triangles."""
    n, width = len(columns[0]), len(columns)
    per = max(1, 999 // width)
    row = "(" + ", ".join("?" * width) + ")"
    flat = itertools.chain.from_iterable(zip(*columns))
    if n >= per:
        con.executemany(f"INSERT INTO {table} VALUES " + ", ".join([row] * per),
                        itertools.islice(zip(*[flat] * (width * per)), n // per))
    if n % per:
        con.executemany(f"INSERT INTO {table} VALUES {row}", zip(*[flat] * width))


# ---------------------------------------------------------------------------------------------
# R-tree: sort-tile-recursive bulk load into the shadow tables of SQLite's rtree module.
# Node format (ext/rtree/rtree.c): a node is a blob of the root node's size; bytes 0-1 hold the
# tree depth (root only), bytes 2-3 the number of cells, then cells of an 8-byte rowid/child node
# number and minx, maxx, miny, maxy as 4-byte floats, all big-endian.  %_rowid maps a feature id
# to its leaf, %_parent a non-root node to its parent; the root is node 1.

_RNDTOWARDS = 1.0 - 1.0 / 8388608.0
_RNDAWAY = 1.0 + 1.0 / 8388608.0


def rtree_boxes32(boxes):
    """float64 (m, 4) minx, maxx, miny, maxy -> the float32 boxes SQLite's rtree would store:
    minima rounded down, maxima up, with rtree.c's arithmetic (rtreeValueDown/rtreeValueUp)."""
    f = boxes.astype(np.float32)
    down = (boxes * np.where(boxes < 0, _RNDAWAY, _RNDTOWARDS)).astype(np.float32)
    up = (boxes * np.where(boxes < 0, _RNDTOWARDS, _RNDAWAY)).astype(np.float32)
    out = np.where(f > boxes, down, f)
    out[:, 1::2] = np.where(f[:, 1::2] < boxes[:, 1::2], up[:, 1::2], f[:, 1::2])
    return out


def str_order(boxes, cap):
    """Sort-tile-recursive order: vertical slices of ~sqrt(P) nodes by x-centre, each slice by
    y-centre (one argsort of slice + y in [0, 1); the order only affects query speed).  Stable
    sorts (ties by position: float32 centres tie often) give the order of native/gpkg exactly."""
    n = len(boxes)
    per_slice = cap * math.ceil(math.sqrt(-(-n // cap)))
    cx = boxes[:, 0].astype(np.float64) + boxes[:, 1]
    cy = boxes[:, 2].astype(np.float64) + boxes[:, 3]
    key = np.empty(n, np.float64)
    key[np.argsort(cx, kind="stable")] = np.arange(n) // per_slice
    span = cy.max() - cy.min()
    key += (cy - cy.min()) / (span * 1.000001) if span > 0 else 0.0
    return np.argsort(key, kind="stable")


def _write_nodes(con, rtree, numbers, entries, boxes, cap, node_size, depth=None):
    """Pack entries (in node order, cap per node) into the nodes `numbers` and store them."""
    sql = f"INSERT OR REPLACE INTO {_q(rtree + '_node')} VALUES (?, ?)"  # node 1 exists already
    per_batch = 4096  # nodes packed at a time: bounds the temporary buffer to ~5 MB
    for first in range(0, len(numbers), per_batch):
        nos = numbers[first:first + per_batch]
        lo, hi = first * cap, min((first + len(nos)) * cap, len(entries))
        cells = np.zeros(len(nos) * cap, [("id", ">i8"), ("box", ">f4", (4,))])
        cells["id"][:hi - lo], cells["box"][:hi - lo] = entries[lo:hi], boxes[lo:hi]
        buf = np.zeros((len(nos), node_size), np.uint8)
        buf[:, 4:4 + cap * 24] = cells.view(np.uint8).reshape(len(nos), cap * 24)
        ncell = np.minimum(cap, (hi - lo) - np.arange(len(nos)) * cap)
        buf[:, 2], buf[:, 3] = ncell >> 8, ncell & 0xFF
        if depth is not None:  # the root: its first two bytes hold the depth of the tree
            buf[0, 0], buf[0, 1] = depth >> 8, depth & 0xFF
        con.executemany(sql, zip(nos.tolist(), buf.view(f"V{node_size}").ravel().tolist()))


def rtree_bulk_load(con, rtree, boxes, progress=None):
    """Fill the freshly created, empty rtree virtual table `rtree` with ids 1..m and float64
    boxes (m, 4) minx, maxx, miny, maxy, writing its shadow tables directly: an STR-packed tree
    (full nodes, no splits) instead of m R*-tree insertions.  ~10x faster than any INSERT route."""
    node_size = con.execute(f"SELECT length(data) FROM {_q(rtree + '_node')} WHERE nodeno = 1"
                            ).fetchone()[0]
    cap = (node_size - 4) // 24  # 51 for the usual 1228-byte nodes (page size >= 1292)
    m = len(boxes)
    tick = progress.step if progress is not None else (lambda rows: None)
    entries, level_boxes = np.arange(1, m + 1, dtype=np.int64), rtree_boxes32(boxes)
    leaf_of_fid = np.ones(m, np.int64)  # the root, unless the tree has more than one level
    next_no, depth = 2, 0
    while len(entries) > cap:
        tick(0)
        order = str_order(level_boxes, cap)
        tick(0)
        entries, level_boxes = entries[order], level_boxes[order]
        count = -(-len(entries) // cap)
        numbers = np.arange(next_no, next_no + count, dtype=np.int64)
        next_no += count
        owner = numbers[np.arange(len(entries)) // cap]
        if depth == 0:
            leaf_of_fid[entries - 1] = owner
        else:
            _insert_rows(con, _q(rtree + "_parent"), [entries.tolist(), owner.tolist()])
        _write_nodes(con, rtree, numbers, entries, level_boxes, cap, node_size)
        starts = np.arange(0, len(entries), cap)
        level_boxes = np.stack([np.minimum.reduceat(level_boxes[:, 0], starts),
                                np.maximum.reduceat(level_boxes[:, 1], starts),
                                np.minimum.reduceat(level_boxes[:, 2], starts),
                                np.maximum.reduceat(level_boxes[:, 3], starts)], axis=1)
        entries = numbers
        depth += 1
    if depth:
        _insert_rows(con, _q(rtree + "_parent"), [entries.tolist(), [1] * len(entries)])
    _write_nodes(con, rtree, np.ones(1, np.int64), entries, level_boxes, cap, node_size, depth)
    # %_rowid in fid order: appending to its b-tree is the cheap case.
    for lo in range(0, m, 4 * CHUNK):
        hi = min(lo + 4 * CHUNK, m)
        _insert_rows(con, _q(rtree + "_rowid"), [list(range(lo + 1, hi + 1)),
                                                 leaf_of_fid[lo:hi].tolist()])
        tick(hi - lo)


def _rtree_insert(con, rtree, boxes, progress=None):
    """Fallback when the shadow tables are write-protected (SQLITE_DBCONFIG_DEFENSIVE): ordinary
    inserts in fid order (measured faster than feeding them in STR order)."""
    for lo in range(0, len(boxes), CHUNK):
        hi = min(lo + CHUNK, len(boxes))
        _insert_rows(con, _q(rtree), [list(range(lo + 1, hi + 1)), *boxes[lo:hi].T.tolist()])
        if progress is not None:
            progress.step(hi - lo)


# ---------------------------------------------------------------------------------------------
# Layers


# Native field kinds (the FieldKind enum of native/gpkg/gpkg_bulk.cpp): how the buffer is read.
_INT64, _INT32, _FLOAT64, _INT8 = 0, 1, 2, 3


def _field_columns(layer, m):
    """[(name, declared SQL type, values, native kind)] with the caller's mistakes reported.
    Values stay numpy arrays (the Python writer converts them chunk by chunk, the native one reads
    the buffers): int64 (INTEGER: OGR Integer64), int32 (MEDIUMINT: OGR Integer, as GDAL declares
    32-bit fields), int8 (BOOLEAN 0/1), float64 (REAL, NaN -> NULL) or objects (TEXT: kind None,
    written by the Python writer only)."""
    out, seen = [], {"fid", "geom"}
    for name, values in layer.fields.items():
        if not isinstance(name, str) or not name or name.lower() in seen:
            raise ValueError(f"layer {layer.name!r}: field name {name!r} is empty or used twice "
                             "(fid and geom are taken)")
        seen.add(name.lower())
        values = np.asarray(values)
        if values.shape != (m,):
            raise ValueError(f"layer {layer.name!r}: field {name!r} has shape {values.shape}, "
                             f"expected ({m},): one value per feature")
        if values.dtype.kind == "b":
            out.append((name, "BOOLEAN", values.astype(np.int8), _INT8))  # 0/1; OGR: boolean
        elif values.dtype.kind in "iu":
            if values.dtype.kind == "u" and m and values.max() > np.iinfo(np.int64).max:
                raise ValueError(f"layer {layer.name!r}: field {name!r} exceeds 64-bit integers")
            if values.dtype.itemsize < 4 or values.dtype == np.int32:
                out.append((name, "MEDIUMINT", np.ascontiguousarray(values, np.int32), _INT32))
            else:
                out.append((name, "INTEGER", np.ascontiguousarray(values, np.int64), _INT64))
        elif values.dtype.kind == "f":
            out.append((name, "REAL", np.ascontiguousarray(values, np.float64), _FLOAT64))
        elif values.dtype.kind in "UO":
            out.append((name, "TEXT", np.array([None if v is None else str(v)
                                                for v in values.tolist()], dtype=object), None))
        else:
            raise ValueError(f"layer {layer.name!r}: field {name!r} has unsupported dtype "
                             f"{values.dtype}")
    return out


def _check_layer(layer):
    kind = _KINDS.get(layer.geometry)
    if kind is None:
        raise ValueError(f"layer {layer.name!r}: geometry {layer.geometry!r} is not one of "
                         f"{', '.join(_KINDS)}")
    name = layer.name
    if not isinstance(name, str) or not name.strip() or name.lower().startswith(
            ("gpkg_", "rtree_", "sqlite_")):
        raise ValueError(f"invalid table name {name!r}")
    xyz = np.ascontiguousarray(layer.xyz, dtype=np.float64)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f"layer {name!r}: xyz has shape {xyz.shape}, expected (n, 3)")
    conn = np.asarray(layer.connectivity)
    width = len(set(kind.ring))
    if conn.dtype.kind not in "iu" or (conn.ndim, conn.shape[1:]) != (
            (1, ()) if width == 1 else (2, (width,))):
        raise ValueError(f"layer {name!r}: connectivity has shape {conn.shape} dtype "
                         f"{conn.dtype}; {layer.geometry} needs integer "
                         + ("(m,)" if width == 1 else f"(m, {width})"))
    if conn.size and (conn.min() < 0 or conn.max() >= len(xyz)):
        raise ValueError(f"layer {name!r}: connectivity refers to vertices outside "
                         f"0..{len(xyz) - 1}")
    bad = ~np.isfinite(xyz).all(axis=1)
    if bad.any() and bad[conn].any():
        raise ValueError(f"layer {name!r}: features use vertices with NaN or infinite coordinates")
    return kind, xyz, conn, _field_columns(layer, len(conn))


def _srs_definition(srs):
    """WKT1 for gpkg_spatial_ref_sys.definition (GeoPackage 1.2 core); WKT2 is converted."""
    wkt, name = srs.wkt.strip(), srs.name
    wkt1 = wkt.startswith(("PROJCS", "GEOGCS", "GEOCCS", "COMPD_CS", "VERT_CS", "LOCAL_CS"))
    try:
        from osgeo import osr
        ref = osr.SpatialReference()
        if ref.ImportFromWkt(wkt) == 0:
            name = name or ref.GetName() or ""
            if not wkt1:
                wkt = ref.ExportToWkt()
    except Exception:  # noqa: BLE001 - no osr, or not expressible in WKT1: keep the text as given
        pass
    return wkt, name


def _srs_id(con, srs):
    if srs is None:
        return 0
    org, code = (srs.organization or "NONE").strip(), int(srs.code)
    definition, name = _srs_definition(srs)
    if code > 0 and org.upper() != "NONE":
        row = con.execute("SELECT srs_id FROM gpkg_spatial_ref_sys WHERE lower(organization) = "
                          "lower(?) AND organization_coordsys_id = ?", (org, code)).fetchone()
        if row:
            return row[0]
    row = con.execute("SELECT srs_id FROM gpkg_spatial_ref_sys WHERE definition = ?",
                      (definition,)).fetchone()
    if row:
        return row[0]
    taken = {r[0] for r in con.execute("SELECT srs_id FROM gpkg_spatial_ref_sys")}
    srs_id = code if org.upper() == "EPSG" and code > 0 and code not in taken else max(
        max(taken) + 1, 100000)
    con.execute("INSERT INTO gpkg_spatial_ref_sys VALUES (?, ?, ?, ?, ?, NULL)",
                (name or "Unnamed", srs_id, org, code, definition))
    return srs_id


def _create_base(con):
    con.execute(f"PRAGMA application_id = {APPLICATION_ID}")
    con.execute(f"PRAGMA user_version = {USER_VERSION}")
    for statement in _BASE_SCHEMA.split(";"):
        if statement.strip():
            con.execute(" ".join(statement.split()))  # one line each in sqlite_master
    con.executemany("INSERT INTO gpkg_spatial_ref_sys VALUES (?, ?, ?, ?, ?, ?)", [
        ("Undefined Cartesian SRS", -1, "NONE", -1, "undefined",
         "undefined Cartesian coordinate reference system"),
        ("Undefined geographic SRS", 0, "NONE", 0, "undefined",
         "undefined geographic coordinate reference system"),
        ("WGS 84 geodetic", 4326, "EPSG", 4326, _WGS84_WKT,
         "longitude/latitude coordinates in decimal degrees on the WGS 84 spheroid")])


def _exists(con, name, kind="table"):
    return con.execute("SELECT 1 FROM sqlite_master WHERE type = ? AND name = ?",
                       (kind, name)).fetchone() is not None


def _drop_table(con, name):
    """Remove table `name` (any case) with its rtree and every metadata row (the add-table form
    replaces a table of the same name, like QGIS's overwrite of an ogr: table)."""
    con.execute(f"DROP TABLE IF EXISTS {_q(f'rtree_{name}_geom')}")  # ours, even if orphaned
    rows = con.execute("SELECT name, type FROM sqlite_master WHERE type IN ('table', 'view') AND "
                       "lower(name) = lower(?)", (name,)).fetchall()
    if not rows:
        return
    old = rows[0][0]
    columns = [r[0] for r in con.execute("SELECT column_name FROM gpkg_geometry_columns WHERE "
                                         "lower(table_name) = lower(?)", (old,))]
    for column in columns:
        con.execute(f"DROP TABLE IF EXISTS {_q(f'rtree_{old}_{column}')}")
    con.execute(f"DROP {'VIEW' if rows[0][1] == 'view' else 'TABLE'} {_q(old)}")
    for table in ("gpkg_extensions", "gpkg_geometry_columns", "gpkg_ogr_contents",
                  "gpkg_data_columns", "gpkg_metadata_reference", "gpkg_contents"):
        if _exists(con, table):
            con.execute(f"DELETE FROM {table} WHERE lower(table_name) = lower(?)", (old,))


def _create_layer_tables(con, layer, kind, fields):
    """The empty feature table and its empty rtree (the rtree module creates the root node)."""
    columns = "".join(f", {_q(f)} {t}" for f, t, _, _ in fields)
    con.execute(f'CREATE TABLE {_q(layer.name)} ("fid" INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, '
                f'"geom" {kind.type_name}{columns})')
    con.execute(f"CREATE VIRTUAL TABLE {_q(_rtree_name(layer.name))} USING rtree(id, minx, maxx, "
                "miny, maxy)")


def _rtree_name(name):
    return f"rtree_{name}_geom"


def _rtree_tables(name):
    """The feature table and the shadow tables of its rtree: what the add-table route copies."""
    rtree = _rtree_name(name)
    return [name, rtree + "_node", rtree + "_parent", rtree + "_rowid"]


def _open_scratch(path):
    """A connection to the private temporary file: no journal, no fsync (a failure deletes it)."""
    con = sqlite3.connect(path, isolation_level=None, timeout=30)
    con.execute("PRAGMA journal_mode = OFF")
    con.execute("PRAGMA synchronous = OFF")
    con.execute("PRAGMA cache_size = -65536")  # 64 MiB page cache: more buys nothing here
    con.execute("PRAGMA temp_store = MEMORY")
    return con


def _fill_python(path, layer, kind, xyz, conn, fields, srs_id, progress):
    """Rows and rtree of one layer with sqlite3 + numpy (the reference implementation and the
    fallback when the native module is missing).  Returns the extent (minx, miny, maxx, maxy)."""
    m = len(conn)
    table = _q(layer.name)
    con = _open_scratch(path)
    try:
        con.execute("BEGIN IMMEDIATE")
        dtype, consts = _blob_dtype(kind), _blob_constants(kind, srs_id)
        boxes = np.empty((m, 4), np.float64)
        for lo in range(0, m, CHUNK):
            hi = min(lo + CHUNK, m)
            blobs, boxes[lo:hi] = _blobs(kind, dtype, consts, xyz, conn[lo:hi])
            _insert_rows(con, table, [range(lo + 1, hi + 1), blobs,
                                      *(values[lo:hi].tolist() for _, _, values, _ in fields)])
            progress.step(hi - lo)
        rtree = _rtree_name(layer.name)
        if m:
            try:
                rtree_bulk_load(con, rtree, boxes, progress)
            except sqlite3.OperationalError as error:  # defensive mode: shadow tables read-only
                if "may not be modified" not in str(error):
                    raise
                _rtree_insert(con, rtree, boxes, progress)
        con.execute("COMMIT")
    finally:
        con.close()
    if not m:
        return None
    return (boxes[:, 0].min(), boxes[:, 2].min(), boxes[:, 1].max(), boxes[:, 3].max())


def _fill_native(path, layer, kind, xyz, conn, fields, srs_id, progress):
    """The same rows and rtree written by native/gpkg (GIL released, buffers bound directly)."""
    return _gpkg.write_table(path, _q(layer.name), _rtree_name(layer.name), kind.wkb_type,
                             int(srs_id), xyz, conn, [(k, v) for _, _, v, k in fields], CHUNK,
                             progress.step)


def _fill(path, layer, kind, xyz, conn, fields, srs_id, progress):
    # The native writer takes numeric fields only; a layer with a TEXT field goes the Python way.
    if _gpkg is not None and all(k is not None for _, _, _, k in fields):
        return _fill_native(path, layer, kind, xyz, conn, fields, srs_id, progress)
    return _fill_python(path, layer, kind, xyz, conn, fields, srs_id, progress)


def _finish_layer(con, layer, kind, srs_id, m, extent, schema=""):
    """Metadata rows and triggers of a filled layer (`schema`: "main." while a file is attached)."""
    name = layer.name
    table = _q(name)
    rtree = _rtree_name(name)
    identifier_taken = con.execute("SELECT 1 FROM gpkg_contents WHERE identifier = ?",
                                   (name,)).fetchone()
    con.execute("INSERT INTO gpkg_contents (table_name, data_type, identifier, description, "
                "last_change, min_x, min_y, max_x, max_y, srs_id) VALUES (?, 'features', ?, '', "
                "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?, ?, ?, ?, ?)",
                (name, None if identifier_taken else name,
                 *map(_float_or_none, extent or (None,) * 4), srs_id))
    con.execute("INSERT INTO gpkg_geometry_columns VALUES (?, 'geom', ?, ?, 1, 0)",
                (name, kind.type_name, srs_id))
    con.execute("INSERT INTO gpkg_extensions VALUES (?, 'geom', 'gpkg_rtree_index', ?, "
                "'write-only')", (name, RTREE_EXTENSION))
    # A schema-qualified trigger name puts the trigger (and the tables its body names) in that
    # database, whatever else is attached.
    for trigger in _RTREE_TRIGGERS:
        con.execute(trigger.format(t=table, r=_q(rtree), n=rtree.replace('"', '""'))
                    .replace('CREATE TRIGGER "', f'CREATE TRIGGER {schema}"', 1))
    if _exists(con, "gpkg_ogr_contents"):
        con.execute("INSERT INTO gpkg_ogr_contents VALUES (?, ?)", (name, m))
        for trigger in _COUNT_TRIGGERS:
            con.execute(trigger.format(t=table, s=_s(name), b=name.replace('"', '""'))
                        .replace('CREATE TRIGGER "', f'CREATE TRIGGER {schema}"', 1))


def _float_or_none(v):
    return None if v is None else float(v)


def _is_geopackage(con):
    return (con.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
            or _exists(con, "gpkg_contents")) and _exists(con, "gpkg_spatial_ref_sys")


def _temp_path(path):
    """A new empty private file next to path (same filesystem: os.replace is a rename)."""
    folder, base = os.path.split(os.path.abspath(path))
    temp = os.path.join(folder, f".{base}.{os.getpid()}.{time.monotonic_ns()}.tmp")
    os.close(os.open(temp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
    return temp


def _sync(path, progress, units):
    """fsync (synchronous=OFF skipped every one), reporting progress: `units` steps in all."""
    if _gpkg is not None:
        pieces = max(1, -(-os.path.getsize(path) // _SYNC_PIECE))
        _gpkg.sync_file(path, _SYNC_PIECE, lambda one: progress.step(units / pieces))
    else:
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        progress.step(units)


_SYNC_PIECE = 64 << 20  # bytes flushed between two progress reports during the final fsync
_ATTACHED = "_optimal_tin_scratch"  # schema name of the temporary file on the add-table route


def write_layers(path, layers, srs=None, replace_file=False, progress=None, is_canceled=None):
    """Write layers into the GeoPackage at path, all or nothing.

    replace_file=True: an existing file is replaced (like QGIS for a plain 'x.gpkg' output);
    otherwise layers are added to an existing file and a table of the same name is replaced
    (like QGIS's ogr:dbname=... table=... form). On any exception or cancel (is_canceled() ->
    True raises CanceledError) nothing is left behind: the file is removed if this call created
    it, otherwise the previous tables survive. progress(fraction 0..1) is called at most every
    ~50 ms.

    How: the rows and rtrees are always written into a private temporary GeoPackage next to the
    target, without journal or fsync (native/gpkg when the module is built, else sqlite3 +
    numpy).  A new or replaced file is that temporary file, finished (metadata, triggers, journal
    mode DELETE, fsync) and renamed over path.  Tables for an existing file are copied into it
    in ONE transaction of that file (ATTACH; INSERT INTO main.t SELECT * FROM scratch.t for the
    feature table and the three rtree shadow tables, which SQLite copies page-efficiently and
    which give the same, valid rtree), then the temporary file is deleted.
    """
    path = os.fspath(path)
    checked = [_check_layer(layer) for layer in layers]
    names = [layer.name.lower() for layer in layers]
    if len(set(names)) != len(names):
        raise ValueError(f"two layers share a table name: {[layer.name for layer in layers]}")
    rows = sum(len(conn) for _, _, conn, _ in checked)
    final = max(rows // 2, 1)  # progress units of the last phase (fsync, or copy into the file)
    steps = _Progress(progress, is_canceled, 2 * rows + final)
    steps.step(0)

    new_file = replace_file or not os.path.exists(path)
    target = None  # the existing GeoPackage (add-table route), kept in a write transaction
    temp = None
    con = None
    try:
        if not new_file:
            target = sqlite3.connect(path, isolation_level=None, timeout=30)
            try:
                is_gpkg = _is_geopackage(target)
            except sqlite3.DatabaseError:  # not an SQLite file at all
                is_gpkg = False
            if not is_gpkg:
                raise ValueError(f"{path} exists but is not a GeoPackage; choose another file "
                                 "or let the output replace it")
            # The file's own journal (rollback journal, or WAL if QGIS holds it in WAL) and
            # synchronous setting stay: the old tables must survive a failure or a crash.
            target.execute("PRAGMA cache_size = -65536")
            target.execute("PRAGMA temp_store = MEMORY")
            page_size = target.execute("PRAGMA page_size").fetchone()[0]
            # The write lock is taken now, so that the srs_id in the blobs stays right.
            target.execute("BEGIN IMMEDIATE")
            srs_id = _srs_id(target, srs)
            for layer, (kind, _, _, fields) in zip(layers, checked):
                _drop_table(target, layer.name)
                _create_layer_tables(target, layer, kind, fields)

        # A new file is written under a temporary name in the same folder and renamed at the end:
        # the target never holds a half-written file and a replaced file survives a failure.
        temp = _temp_path(path)
        if new_file and os.path.isfile(path):  # a replaced file keeps its permissions
            os.chmod(temp, os.stat(path).st_mode & 0o7777)
        con = _open_scratch(temp)
        if not new_file:
            con.execute(f"PRAGMA page_size = {int(page_size)}")  # the same rtree node size
        con.execute("BEGIN")
        if new_file:
            _create_base(con)
            srs_id = _srs_id(con, srs)
        for layer, (kind, _, _, fields) in zip(layers, checked):
            _create_layer_tables(con, layer, kind, fields)
        con.execute("COMMIT")
        con.close()
        con = None

        extents = [_fill(temp, layer, kind, xyz, conn, fields, srs_id, steps)
                   for layer, (kind, xyz, conn, fields) in zip(layers, checked)]
        steps.step(0)

        if new_file:
            con = _open_scratch(temp)  # synchronous=OFF: the fsync below reports progress
            con.execute("BEGIN IMMEDIATE")
            for layer, (kind, _, conn, _), extent in zip(layers, checked, extents):
                _finish_layer(con, layer, kind, srs_id, len(conn), extent)
            con.execute("COMMIT")
            con.execute("PRAGMA journal_mode = DELETE")  # leave a normal rollback-journal file
            con.close()
            con = None
            _sync(temp, steps, final)
            os.replace(temp, path)
            temp = None
        else:
            target.execute("ATTACH DATABASE ? AS " + _ATTACHED, (temp,))
            for layer, (kind, _, conn, _), extent in zip(layers, checked, extents):
                tables = _rtree_tables(layer.name)
                target.execute(f"DELETE FROM main.{_q(tables[1])}")  # the empty root node
                for table in tables:
                    target.execute(f"INSERT INTO main.{_q(table)} SELECT * FROM "
                                   f"{_ATTACHED}.{_q(table)}")
                    steps.step(0)
                steps.step(final * len(conn) / rows if rows else final)
                _finish_layer(target, layer, kind, srs_id, len(conn), extent, schema="main.")
            target.execute("COMMIT")
            target.execute("DETACH DATABASE " + _ATTACHED)
            target.close()
            target = None
    except BaseException:
        for connection in (con, target):
            if connection is None:
                continue
            if connection.in_transaction:
                try:
                    connection.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
            connection.close()
        raise
    finally:
        if temp is not None:
            for leftover in (temp, temp + "-journal"):
                if os.path.exists(leftover):
                    os.remove(leftover)
    if progress is not None:
        progress(1.0)
