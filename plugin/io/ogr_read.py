"""Fast point reader: OGR's Arrow stream + vectorised WKB parsing (no QGIS import).

Why: a feature loop (QGIS or OGR) costs 2.3-3.6 s per 1e6 points; ``GetArrowStreamAsNumPy``
(GDAL >= 3.6, no pyarrow needed) hands over whole batches of WKB, which numpy decodes in
~0.2 s.  Drivers or GDAL builds without the Arrow route fall back to a plain feature loop.
"""
import itertools
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["PointsRead", "read_points"]


@dataclass
class PointsRead:
    xy: np.ndarray             # float64 (n, 2): exactly the doubles stored in the file
    z: Optional[np.ndarray]    # float64 (n,): geometry Z, or z_field (NULL -> NaN); else None
    fids: np.ndarray           # int64 (n,): feature id of each point (MultiPoint parts share it)
    geometry_type: str         # layer geometry type, WKT style: "POINT Z", "MULTIPOINT", ...
    has_z: bool                # the geometries carry Z
    srs_wkt: Optional[str]     # layer CRS as WKT2_2019, None when the layer has none
    skipped: int = 0           # features with a null or empty geometry (not in the arrays)
    first_skipped: Optional[int] = None  # fid of the first of them, for error messages


_WKB_POINT, _WKB_MULTIPOINT = 1, 4
_FLAG_Z, _FLAG_M, _FLAG_SRID = 0x80000000, 0x40000000, 0x20000000  # "25D"/EWKB flags


def _type_name(ogr, geom_type):
    flat = ogr.GT_Flatten(geom_type)
    names = {ogr.wkbUnknown: "GEOMETRY", ogr.wkbPoint: "POINT", ogr.wkbLineString: "LINESTRING",
             ogr.wkbPolygon: "POLYGON", ogr.wkbMultiPoint: "MULTIPOINT",
             ogr.wkbMultiLineString: "MULTILINESTRING", ogr.wkbMultiPolygon: "MULTIPOLYGON",
             ogr.wkbGeometryCollection: "GEOMETRYCOLLECTION", ogr.wkbNone: "NONE"}
    name = names.get(flat) or ogr.GeometryTypeToName(flat).upper().replace(" ", "")
    suffix = ("Z" if ogr.GT_HasZ(geom_type) else "") + ("M" if ogr.GT_HasM(geom_type) else "")
    return f"{name} {suffix}" if suffix else name


def _throttled(progress):
    """progress, forwarded at most every 50 ms (a batch takes ~15 ms)."""
    if progress is None:
        return None
    last = [float("-inf")]

    def report(fraction):
        now = time.monotonic()
        if now - last[0] >= 0.05:
            last[0] = now
            progress(fraction)
    return report


def _canceled(is_canceled):
    if is_canceled is not None and is_canceled():
        from ..core.errors import CanceledError  # lazy: keeps this module importable alone
        raise CanceledError("reading the points was canceled")


# ---------------------------------------------------------------------------------------------
# WKB


def _uint32(rec, offset, little):
    raw = np.ascontiguousarray(rec[:, offset:offset + 4])
    return np.where(little, raw.view("<u4").ravel(), raw.view(">u4").ravel())


def _float64(rec, offset, count, little):
    raw = np.ascontiguousarray(rec[:, offset:offset + 8 * count])
    if little.all():
        return raw.view("<f8")
    if not little.any():
        return raw.view(">f8").astype(np.float64)
    return np.where(little[:, None], raw.view("<f8"), raw.view(">f8"))


def _parse_points(rec):
    """rec: uint8 (c, L), records of the same length.  -> (xyz (k, 3) with NaN z for XY points,
    owner (k,) row of rec each point comes from).  Points and MultiPoints, ISO or 25D types,
    either byte order; anything else raises ValueError."""
    c, length = rec.shape
    if c == 0:
        return np.zeros((0, 3)), np.zeros(0, np.int64)
    little = rec[:, 0] == 1
    code = _uint32(rec, 1, little)
    if (code & _FLAG_SRID).any():
        raise ValueError("EWKB with an embedded SRID is not supported")
    iso = code & 0x0FFFFFFF
    kind, dim = iso % 1000, iso // 1000
    has_z = ((code & _FLAG_Z) != 0) | (dim == 1) | (dim == 3)
    has_m = ((code & _FLAG_M) != 0) | (dim == 2) | (dim == 3)
    out_xyz, out_owner = [np.zeros((0, 3))], [np.zeros(0, np.int64)]
    for k in np.unique(kind):
        rows = np.flatnonzero(kind == k)
        if k == _WKB_POINT:
            layout = 2 * has_z[rows] + has_m[rows]
            for code_zm in np.unique(layout):
                sub = rows[layout == code_zm]
                z_, m_ = bool(code_zm & 2), bool(code_zm & 1)
                ndim = 2 + z_ + m_
                if length != 5 + 8 * ndim:
                    raise ValueError(f"malformed point WKB of {length} bytes")
                coords = _float64(rec[sub], 5, ndim, little[sub])
                xyz = np.full((len(sub), 3), np.nan)
                xyz[:, :2] = coords[:, :2]
                if z_:
                    xyz[:, 2] = coords[:, 2]
                out_xyz.append(xyz)
                out_owner.append(sub)
        elif k == _WKB_MULTIPOINT:
            parts = _uint32(rec[rows], 5, little[rows])
            for n_parts in np.unique(parts):
                sub = rows[parts == n_parts]
                if n_parts == 0:
                    continue  # MULTIPOINT EMPTY
                if (length - 9) % n_parts:
                    raise ValueError(f"malformed multipoint WKB of {length} bytes")
                # parts are complete point WKBs of equal size: parse them as point records
                part_rec = rec[sub, 9:].reshape(len(sub) * int(n_parts), (length - 9) // n_parts)
                xyz, owner = _parse_points(part_rec)
                out_xyz.append(xyz)
                out_owner.append(sub[owner // n_parts])
        else:
            raise ValueError(f"WKB geometry type {int(iso[rows[0]])} is not a point; choose a "
                             "point layer")
    if len(out_xyz) == 2:  # the usual case: one layout, already in row order
        return out_xyz[1], out_owner[1]
    xyz, owner = np.concatenate(out_xyz), np.concatenate(out_owner)
    order = np.argsort(owner, kind="stable")  # back to feature order, parts in their order
    return xyz[order], owner[order]


def _parse_wkb_column(geom):
    """Arrow geometry column -> (xyz, owner row, rows without any point).  GDAL
    returns a fixed-size void array when every WKB of the batch has the same length (the
    all-PointZ case: one reshape, no Python loop), else an object array of bytes/None."""
    mask = np.ma.getmaskarray(geom)
    geom = np.ma.getdata(geom)
    if geom.dtype.kind == "V" and not mask.any():
        rec = np.frombuffer(geom.tobytes(), np.uint8).reshape(len(geom), geom.dtype.itemsize)
        xyz, owner = _parse_points(rec)
    else:
        present = np.flatnonzero([g is not None and not m for g, m in zip(geom, mask)])
        blobs = [bytes(g) for g in geom[present]]
        lengths = np.fromiter(map(len, blobs), np.int64, len(blobs))
        buf = np.frombuffer(b"".join(blobs), np.uint8)
        starts = np.cumsum(lengths) - lengths
        parts_xyz, parts_owner = [np.zeros((0, 3))], [np.zeros(0, np.int64)]
        for length in np.unique(lengths):
            rows = np.flatnonzero(lengths == length)
            xyz, owner = _parse_points(buf[starts[rows, None] + np.arange(length)])
            parts_xyz.append(xyz)
            parts_owner.append(present[rows[owner]])
        xyz, owner = np.concatenate(parts_xyz), np.concatenate(parts_owner)
        order = np.argsort(owner, kind="stable")
        xyz, owner = xyz[order], owner[order]
    # POINT EMPTY is written as NaN x/y in WKB; MULTIPOINT EMPTY has no parts.
    keep = ~(np.isnan(xyz[:, 0]) & np.isnan(xyz[:, 1]))
    xyz, owner = xyz[keep], owner[keep]
    without = np.ones(len(geom), bool)
    without[owner] = False
    return xyz, owner, np.flatnonzero(without)


# ---------------------------------------------------------------------------------------------
# Readers


def _read_arrow(layer, z_name, total, progress, is_canceled):
    """Batches through the Arrow stream, or None when this GDAL/driver cannot provide one."""
    fid_name = layer.GetFIDColumn() or "OGC_FID"
    geom_name = layer.GetGeometryColumn() or "wkb_geometry"
    try:
        batches = iter(layer.GetArrowStreamAsNumPy(options=["USE_MASKED_ARRAYS=YES"]))
        first = next(batches, None)
    except Exception:  # noqa: BLE001 - no numpy bridge, no Arrow support in this driver, ...
        return None
    xys, fields, fids, skipped, first_skipped, done = [], [], [], 0, None, 0
    for batch in itertools.chain([first] if first is not None else [], batches):
        _canceled(is_canceled)
        xyz, owner, empty = _parse_wkb_column(batch[geom_name])
        fid = np.ma.getdata(batch[fid_name]).astype(np.int64)
        if len(empty) and first_skipped is None:
            first_skipped = int(fid[empty[0]])
        skipped += len(empty)
        xys.append(xyz)
        fids.append(fid[owner])
        if z_name is not None:
            values = np.ma.masked_array(batch[z_name]).astype(np.float64)
            fields.append(values.filled(np.nan)[owner])
        done += len(fid)
        if progress is not None and total > 0:
            progress(min(done / total, 1.0))
    return xys, fields, fids, skipped, first_skipped


def _read_loop(layer, z_name, total, progress, is_canceled):
    from osgeo import ogr
    xys, fields, fids, skipped, first_skipped, done = [], [], [], 0, None, 0
    chunk_xyz, chunk_z, chunk_fid = [], [], []
    layer.ResetReading()
    for feature in layer:
        done += 1
        if done % 16384 == 0:
            _canceled(is_canceled)
            if progress is not None and total > 0:
                progress(min(done / total, 1.0))
        geom = feature.GetGeometryRef()
        if geom is None or geom.IsEmpty():
            skipped += 1
            first_skipped = feature.GetFID() if first_skipped is None else first_skipped
            continue
        flat = ogr.GT_Flatten(geom.GetGeometryType())
        if flat == ogr.wkbPoint:
            parts = [geom]
        elif flat == ogr.wkbMultiPoint:
            parts = [geom.GetGeometryRef(i) for i in range(geom.GetGeometryCount())]
        else:
            raise ValueError(f"feature {feature.GetFID()} is a {geom.GetGeometryName()}; "
                             "choose a point layer")
        has_z = ogr.GT_HasZ(geom.GetGeometryType())
        zval = np.nan
        if z_name is not None and feature.IsFieldSetAndNotNull(z_name):
            zval = feature.GetFieldAsDouble(z_name)
        for part in parts:
            if part.IsEmpty():
                continue
            chunk_xyz.append((part.GetX(), part.GetY(), part.GetZ() if has_z else np.nan))
            chunk_z.append(zval)
            chunk_fid.append(feature.GetFID())
    xys.append(np.array(chunk_xyz, np.float64).reshape(-1, 3))
    fields.append(np.array(chunk_z, np.float64))
    fids.append(np.array(chunk_fid, np.int64))
    return xys, fields if z_name is not None else [], fids, skipped, first_skipped


def _open_layer(path, layer_name):
    from osgeo import gdal
    path = str(path)
    if layer_name is None and "|layername=" in path:  # a QGIS layer source
        path, _, rest = path.partition("|layername=")
        layer_name = rest.split("|")[0]
    ds = gdal.OpenEx(path, gdal.OF_VECTOR | gdal.OF_READONLY)
    if ds is None:
        raise ValueError(f"cannot open {path} as a vector dataset")
    layer = ds.GetLayer(0) if layer_name is None else ds.GetLayerByName(layer_name)
    if layer is None:
        names = [ds.GetLayer(i).GetName() for i in range(ds.GetLayerCount())]
        raise ValueError(f"{path} has no layer {layer_name!r}; layers: {names}")
    return ds, layer


def read_points(path, layer_name=None, z_field=None, progress=None, is_canceled=None):
    """-> PointsRead(xy float64 (n,2), z float64 (n,) or None, fids int64 (n,), geometry_type,
    has_z, srs_wkt, skipped, first_skipped).

    Reads a point layer with OGR's Arrow stream (GDAL >= 3.6), falling back to a plain OGR
    feature loop when the Arrow route is not available.  z is the geometry Z, or the numeric
    field z_field when given (NULL -> NaN; None when neither exists).  MultiPoint(Z) features are
    exploded (each part keeps the feature's fid).  Null/empty geometries are skipped and counted
    in `skipped`.  Non-point layers raise ValueError.
    """
    from osgeo import ogr
    ds, layer = _open_layer(path, layer_name)
    geom_type = layer.GetGeomType()
    type_name = _type_name(ogr, geom_type)
    if geom_type == ogr.wkbNone or layer.GetLayerDefn().GetGeomFieldCount() == 0:
        raise ValueError(f"layer {layer.GetName()!r} has no geometry; choose a point layer")
    if ogr.GT_Flatten(geom_type) not in (ogr.wkbPoint, ogr.wkbMultiPoint, ogr.wkbUnknown):
        raise ValueError(f"layer {layer.GetName()!r} is a {type_name} layer; choose a point layer")

    defn = layer.GetLayerDefn()
    z_name = None
    if z_field is not None:
        index = defn.GetFieldIndex(z_field)
        if index < 0:
            names = [defn.GetFieldDefn(i).GetName() for i in range(defn.GetFieldCount())]
            raise ValueError(f"field {z_field!r} is not in layer {layer.GetName()!r}; "
                             f"fields: {names}")
        field = defn.GetFieldDefn(index)
        if field.GetType() not in (ogr.OFTInteger, ogr.OFTInteger64, ogr.OFTReal):
            kind = field.GetFieldTypeName(field.GetType())
            raise ValueError(f"field {field.GetName()!r} is {kind}, not numeric; choose a numeric "
                             "field for z")
        z_name = field.GetName()
    # Only the geometry, the fid and the z field cross the Arrow bridge.
    layer.SetIgnoredFields([defn.GetFieldDefn(i).GetName() for i in range(defn.GetFieldCount())
                            if defn.GetFieldDefn(i).GetName() != z_name] + ["OGR_STYLE"])
    total = layer.GetFeatureCount(0)  # 0: only if cheap (GeoPackage keeps it); -1 otherwise

    result, report = None, _throttled(progress)
    if hasattr(layer, "GetArrowStreamAsNumPy"):
        result = _read_arrow(layer, z_name, total, report, is_canceled)
    if result is None:  # the Arrow route is not available here: the slow way
        result = _read_loop(layer, z_name, total, report, is_canceled)
    xys, fields, fids, skipped, first_skipped = result

    xyz = np.concatenate(xys) if xys else np.zeros((0, 3))
    fids = np.concatenate(fids) if fids else np.zeros(0, np.int64)
    has_z = bool(ogr.GT_HasZ(geom_type)) or bool(len(xyz) and not np.isnan(xyz[:, 2]).all())
    if z_name is not None:
        z = np.concatenate(fields) if fields else np.zeros(0)
    else:
        z = np.ascontiguousarray(xyz[:, 2]) if has_z else None
    ref = layer.GetSpatialRef()
    # GDAL reports GeoPackage srs_id 0 / -1 as a placeholder CRS with one of these names.
    undefined = ref is None or ref.GetName() in ("Undefined geographic SRS",
                                                 "Undefined Cartesian SRS")
    srs_wkt = None if undefined else ref.ExportToWkt(["FORMAT=WKT2_2019"])
    if progress is not None:
        progress(1.0)
    del layer, ds
    return PointsRead(np.ascontiguousarray(xyz[:, :2]), z, fids, type_name, has_z, srs_wkt,
                      int(skipped), first_skipped)
