"""PyQGIS side of the plugin's I/O: destinations, CRS, sinks, mesh files, triangle layers.

Only data moves here (QGIS objects <-> numpy arrays of the data model); the geometry is decided by
the core. The GeoPackage writer and the point reader (``gpkg_write``, ``ogr_read``) are plain
GDAL/numpy and do not import QGIS; this module is what connects them to Processing.
"""
import os
import re
import struct
import tempfile
from dataclasses import dataclass

import numpy as np
from qgis.core import (QgsCoordinateReferenceSystem, QgsDataSourceUri, QgsFeature, QgsFeatureRequest,
                       QgsFeatureSink, QgsField, QgsFields, QgsGeometry, QgsMesh, QgsMeshLayer,
                       QgsProcessingException, QgsProcessingLayerPostProcessorInterface,
                       QgsProcessingUtils, QgsProviderRegistry, QgsVectorFileWriter, QgsWkbTypes)
from qgis.PyQt.QtCore import QVariant

from . import gpkg_write

#: Geometry names of ``gpkg_write.Layer`` -> QGIS WKB type of the equivalent feature sink.
WKB_TYPES = {
    "POLYGON Z": QgsWkbTypes.PolygonZ,
    "LINESTRING Z": QgsWkbTypes.LineStringZ,
    "POINT Z": QgsWkbTypes.PointZ,
}


# ----------------------------------------------------------------------------------------------
# Destinations

@dataclass
class GpkgTarget:
    """A GeoPackage destination of one output."""

    path: str  #: absolute file path
    table: str  #: layer name, or "" when the destination names none (a plain ``x.gpkg`` path)
    plain: bool  #: a plain file path (QGIS replaces the whole file) rather than ``ogr:dbname=...``

    @property
    def key(self):
        return os.path.normcase(os.path.realpath(self.path))


_PROVIDER_RX = re.compile(r"^(.{3,}?):(.*)$", re.DOTALL)


def gpkg_target(destination):
    """The GeoPackage behind an output destination string, or None for any other destination.

    Understands what QGIS itself accepts for a sink: a plain path ending in ``.gpkg`` and the
    ``ogr:dbname='x.gpkg' table="t" (geom)`` form (parsed as QgsProcessingUtils does, with
    QgsDataSourceUri). ``memory:``, ``TEMPORARY_OUTPUT``, other providers and other file formats
    give None: they go through a normal feature sink.
    """
    destination = (destination or "").strip()
    if not destination:
        return None
    ok, provider, uri = QgsProcessingUtils.decodeProviderKeyAndUri(destination)
    if not ok:
        match = _PROVIDER_RX.match(destination)
        if match:
            ok, provider, uri = True, match.group(1), match.group(2)
    if ok:
        if provider != "ogr":
            return None
        ds = QgsDataSourceUri(uri)
        path, table = (ds.database(), ds.table()) if ds.database() else (uri, "")
        if "|" in path:  # an ogr: path with |layername=
            parts = QgsProviderRegistry.instance().decodeUri("ogr", path)
            path, table = parts.get("path", path), parts.get("layerName") or table
        if not path.lower().endswith(".gpkg"):
            return None
        return GpkgTarget(os.path.abspath(path), table or "", plain=False)
    if destination.lower().endswith(".gpkg"):
        return GpkgTarget(os.path.abspath(destination), "", plain=True)
    return None


def gpkg_uri(path, table):
    """The OGR URI QGIS loads one GeoPackage layer from."""
    return f"{path}|layername={table}"


def remove_file_output(destination):
    """Best-effort removal of a file a feature sink wrote (used when a run fails after it)."""
    if not destination or destination.startswith("memory:"):
        return
    path = destination.split("|")[0]
    try:
        if path.lower().endswith(".shp"):
            QgsVectorFileWriter.deleteShapeFile(path)
        elif os.path.isfile(path):
            os.remove(path)
    except OSError:
        pass


# ----------------------------------------------------------------------------------------------
# CRS

def srs_from_crs(crs):
    """``gpkg_write.Srs`` of a QGIS CRS, or None when invalid.

    ``EPSG:28992`` -> organization "EPSG", code 28992; a CRS without an authority code (a custom
    WKT) is given organization "NONE" and code 0 with its WKT (the writer assigns an srs_id).
    """
    if crs is None or not crs.isValid():
        return None
    wkt = crs.toWkt(QgsCoordinateReferenceSystem.WKT_PREFERRED)
    organization, _, code = crs.authid().partition(":")
    try:
        code = int(code)
    except ValueError:
        organization, code = "NONE", 0
    return gpkg_write.Srs(organization=organization or "NONE", code=code, wkt=wkt,
                          name=crs.description())


# ----------------------------------------------------------------------------------------------
# Feature sinks (every destination that is not a GeoPackage)

def qgs_fields(fields):
    """QgsFields for an ordered ``{name: numpy array}`` (int64 -> LongLong, other ints -> Int,
    strings and objects -> String, the rest Double)."""
    out = QgsFields()
    for name, values in fields.items():
        kind = np.asarray(values).dtype
        if kind == np.bool_:
            out.append(QgsField(name, QVariant.Bool))
        elif np.issubdtype(kind, np.integer):
            wide = kind.itemsize > 4 or kind == np.uint32
            out.append(QgsField(name, QVariant.LongLong if wide else QVariant.Int))
        elif kind.kind in "UO":
            out.append(QgsField(name, QVariant.String))
        else:
            out.append(QgsField(name, QVariant.Double))
    return out


def write_sink(sink, layer, feedback=None, chunk=20000, progress=None):
    """Add every feature of a ``gpkg_write.Layer`` to a QGIS feature sink.

    Geometries are built as WKB with numpy (one ``fromWkb`` per feature, no coordinate loop in
    Python). Raises QgsProcessingException on cancel or when the sink refuses features.
    """
    wkb = gpkg_write.iso_wkb(layer)
    columns = [np.asarray(v).tolist() for v in layer.fields.values()]
    fields = qgs_fields(layer.fields)
    m = len(wkb)
    for start in range(0, m, chunk):
        if feedback is not None and feedback.isCanceled():
            raise QgsProcessingException("Canceled: no output was completed")
        stop = min(m, start + chunk)
        block = wkb[start:stop].tobytes()
        size = wkb.shape[1]
        features = []
        rows = zip(*(c[start:stop] for c in columns)) if columns else ([] for _ in range(stop - start))
        for i, row in enumerate(rows):
            f = QgsFeature(fields)
            g = QgsGeometry()
            g.fromWkb(block[i * size:(i + 1) * size])
            f.setGeometry(g)
            f.setAttributes(list(row))
            features.append(f)
        if not sink.addFeatures(features, QgsFeatureSink.FastInsert):
            message = sink.lastError() if hasattr(sink, "lastError") else ""
            raise QgsProcessingException(f"could not write the {layer.name} output: {message}")
        if progress is not None:
            progress(stop / m if m else 1.0)
    if hasattr(sink, "flushBuffer"):
        sink.flushBuffer()


# ----------------------------------------------------------------------------------------------
# Mesh files

MESH_EXTENSIONS = (".2dm", ".nc")


def write_2dm(path, xyz, triangles):
    """Write a 2DM mesh (``MESH2D``, ``ND id x y z``, ``E3T id n1 n2 n3 1``, 1-based) losslessly.

    ``%.17g`` round-trips every double (MDAL's own 2DM writer rounds to ~5 mm at UTM magnitudes).
    """
    n, m = len(xyz), len(triangles)
    nodes = np.column_stack([np.arange(1, n + 1, dtype=np.float64), np.asarray(xyz, dtype=np.float64)])
    cells = np.column_stack([np.arange(1, m + 1, dtype=np.int64),
                             np.asarray(triangles, dtype=np.int64) + 1, np.ones(m, dtype=np.int64)])
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write(f"MESH2D\nNUM_ELEMS_E3T {m}\nNUM_NODES {n}\n")
        np.savetxt(f, cells, fmt="E3T %d %d %d %d %d")
        np.savetxt(f, nodes, fmt="ND %d %.17g %.17g %.17g")


def write_mesh(path, xyz, triangles, crs):
    """Write ``path`` as 2DM (full precision) or UGRID NetCDF (``.nc``, exact, keeps the CRS).

    The file appears only when complete: it is written next to its destination under a
    temporary name and renamed. UGRID goes through MDAL: the 2DM is loaded as a mesh layer, its
    frame copied into a QgsMesh (``populateMesh``) and written by MDAL's Ugrid driver.
    """
    path = os.path.abspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in MESH_EXTENSIONS:
        raise QgsProcessingException(
            f"OUTPUT_MESH must end in .2dm or .nc (UGRID), got {os.path.basename(path)!r}")
    folder = os.path.dirname(path)
    os.makedirs(folder, exist_ok=True)
    fd, tmp_2dm = tempfile.mkstemp(suffix=".2dm", prefix=".optimaltin-", dir=folder)
    os.close(fd)
    try:
        write_2dm(tmp_2dm, xyz, triangles)
        if ext == ".2dm":
            os.replace(tmp_2dm, path)
            return path
        fd, tmp_nc = tempfile.mkstemp(suffix=".nc", prefix=".optimaltin-", dir=folder)
        os.close(fd)
        try:
            layer = QgsMeshLayer(tmp_2dm, "mesh", "mdal")
            mesh = QgsMesh()
            if layer.isValid():
                layer.dataProvider().populateMesh(mesh)
            if mesh.vertexCount() != len(xyz) or mesh.faceCount() != len(triangles):
                raise QgsProcessingException("MDAL could not read the intermediate 2DM mesh")
            metadata = QgsProviderRegistry.instance().providerMetadata("mdal")
            if metadata is None or not metadata.createMeshData(mesh, tmp_nc, "Ugrid",
                                                               crs or QgsCoordinateReferenceSystem()):
                raise QgsProcessingException(f"MDAL could not write the UGRID mesh {path}")
            del layer
            os.replace(tmp_nc, path)
            return path
        finally:
            if os.path.exists(tmp_nc):
                os.remove(tmp_nc)
    finally:
        if os.path.exists(tmp_2dm):
            os.remove(tmp_2dm)


class SetCrs(QgsProcessingLayerPostProcessorInterface):
    """Gives a loaded layer a CRS (a 2DM file has none)."""

    def __init__(self, crs):
        super().__init__()
        self.crs = QgsCoordinateReferenceSystem(crs)

    def postProcessLayer(self, layer, context, feedback):  # noqa: N802 (QGIS's name)
        if layer is not None and self.crs.isValid():
            layer.setCrs(self.crs)


#: Post-processors must outlive the algorithm object (QGIS's documented pattern).
_POST_PROCESSORS = []


def keep_post_processor(processor):
    _POST_PROCESSORS.append(processor)
    del _POST_PROCESSORS[:-32]
    return processor


# ----------------------------------------------------------------------------------------------
# Reading points

def direct_file_source(parameter_value, layer):
    """True when ``layer`` (the evaluated source) can be read straight from its GeoPackage or
    Shapefile: an OGR layer without subset string, not limited to a selection or a feature count.

    Anything else would be exported by QGIS to a temporary GeoPackage first, and that export
    rounds double attributes to the field's declared precision (a memory layer's ``double`` field
    has precision 5: a Z_FIELD value 4.405045187 comes back as 4.40505). Such sources are read
    through the QGIS feature API instead (:func:`read_points_qgis`), which is exact.
    """
    from qgis.core import QgsProcessingFeatureSourceDefinition
    if isinstance(parameter_value, QgsProcessingFeatureSourceDefinition):
        if parameter_value.selectedFeaturesOnly or parameter_value.featureLimit not in (-1, None):
            return False
    if layer is None or layer.providerType() != "ogr" or layer.subsetString():
        return False
    parts = QgsProviderRegistry.instance().decodeUri("ogr", layer.source())
    path = parts.get("path", "")
    return path.lower().endswith((".gpkg", ".shp")) and os.path.isfile(path)


@dataclass
class PointRows:
    """Points as read (the fields of ``ogr_read.read_points``' result that the plugin uses)."""

    xy: np.ndarray
    z: object  #: float64 (n,) or None
    fids: np.ndarray
    skipped: int = 0  #: features without geometry (QGIS treats a NaN coordinate as empty)
    first_skipped: object = None  #: feature id of the first of them


def read_points_qgis(source, z_field=None, feedback=None, progress=None):
    """Points of a QGIS feature source (MultiPoints exploded, parts keep the feature id).

    ``z`` comes from ``z_field`` (NULL -> NaN) or from the geometry (None when it has no Z).
    """
    fields = source.fields()
    index = fields.lookupField(z_field) if z_field else -1
    request = QgsFeatureRequest()
    request.setSubsetOfAttributes([index] if index >= 0 else [])
    has_z = QgsWkbTypes.hasZ(source.wkbType())
    total = max(source.featureCount(), 1)
    xs, ys, zs, fids, skipped, first_skipped = [], [], [], [], 0, None
    nan = float("nan")
    for count, feature in enumerate(source.getFeatures(request)):
        if count % 10000 == 0 and feedback is not None:
            if feedback.isCanceled():
                raise QgsProcessingException("Canceled: nothing was written")
            if progress is not None:
                progress(min(1.0, count / total))
        geometry = feature.geometry()
        if geometry.isNull() or geometry.isEmpty():
            skipped += 1
            first_skipped = feature.id() if first_skipped is None else first_skipped
            continue
        if index >= 0:
            value = feature.attribute(index)
            value = nan if value is None or (isinstance(value, QVariant) and value.isNull()) \
                else float(value)
        for point in geometry.constGet().vertices():
            xs.append(point.x())
            ys.append(point.y())
            zs.append(value if index >= 0 else point.z())
            fids.append(feature.id())
    xy = np.column_stack([np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)])
    z = np.asarray(zs, dtype=np.float64) if (index >= 0 or has_z) else None
    return PointRows(xy.reshape(-1, 2), z, np.asarray(fids, dtype=np.int64), skipped,
                     first_skipped)


# ----------------------------------------------------------------------------------------------
# Reading a triangles layer

_POLYGON_TYPES = {  # WKB type code -> (coordinate dimension, index of z or None)
    3: (2, None), 1003: (3, 2), 2003: (3, None), 3003: (4, 2), 0x80000003: (3, 2),
    17: (2, None), 1017: (3, 2), 2017: (3, None), 3017: (4, 2), 0x80000011: (3, 2),
}
_MULTI_TYPES = {6: 3, 1006: 1003, 2006: 2003, 3006: 3003, 0x80000006: 0x80000003,
                15: 17, 1015: 1017, 2015: 2017, 3015: 3017, 0x8000000F: 0x80000011}


@dataclass
class TriangleFeatures:
    """The triangles of a polygon layer, as read: one row per feature."""

    fids: np.ndarray  #: int64 (m,)
    xyz: np.ndarray  #: float64 (m, 3, 3): the three corners (z NaN when the layer has no Z)
    has_z: bool
    attributes: dict  #: {name: int64 (m,)} of the requested integer fields that exist


def read_triangle_features(source, id_fields=(), feedback=None, progress=None):
    """Read every feature of a polygon source as one triangle, or raise with the offenders.

    A triangle is a polygon (or a one-part multipolygon, or a Triangle) without holes whose ring
    has 3 vertices plus the closing one. Anything else is reported with a count and the first
    feature id: "tinstatistics measures a layer of triangles".
    """
    fields = source.fields()
    wanted = [name for name in id_fields if fields.lookupField(name) >= 0
              and fields.field(name).isNumeric()]
    request = QgsFeatureRequest()
    request.setSubsetOfAttributes([fields.lookupField(n) for n in wanted])
    total = source.featureCount()
    fids, blobs, attrs = [], [], {name: [] for name in wanted}
    missing = []
    for count, feature in enumerate(source.getFeatures(request)):
        if feedback is not None and count % 10000 == 0:
            if feedback.isCanceled():
                raise QgsProcessingException("Canceled: nothing was written")
            if progress is not None and total > 0:
                progress(min(1.0, count / total))
        geometry = feature.geometry()
        if geometry.isNull() or geometry.isEmpty():
            missing.append(feature.id())
            continue
        fids.append(feature.id())
        blobs.append(geometry.asWkb().data())
        for name in wanted:
            value = feature[name]
            attrs[name].append(-1 if value is None or isinstance(value, QVariant) else value)
    if missing:
        raise QgsProcessingException(
            f"{len(missing)} feature(s) of INPUT have no geometry (first: feature id {missing[0]}); "
            "tinstatistics measures a layer of triangles: remove them or filter the layer")
    fids = np.asarray(fids, dtype=np.int64)
    xyz, has_z, bad = _parse_triangles(blobs)
    if len(bad):
        raise QgsProcessingException(_NOT_TRIANGLES.format(count=len(bad), fid=int(fids[bad[0]])))
    attributes = {}
    for name in wanted:
        try:
            attributes[name] = np.asarray(attrs[name], dtype=np.int64)
        except (TypeError, ValueError, OverflowError):
            pass
    return TriangleFeatures(fids, xyz, has_z, attributes)


def read_triangle_file(path, layer_name=None, id_fields=(), feedback=None, progress=None):
    """As :func:`read_triangle_features`, straight from a GeoPackage/Shapefile with OGR's Arrow
    stream (1.3 s instead of 14 s through QGIS for 2e6 triangles). None when the Arrow route is
    not available here (the caller then iterates the QGIS source)."""
    from osgeo import gdal, ogr
    ds = gdal.OpenEx(path, gdal.OF_VECTOR | gdal.OF_READONLY)
    if ds is None:
        return None
    layer = ds.GetLayerByName(layer_name) if layer_name else ds.GetLayer(0)
    if layer is None or not hasattr(layer, "GetArrowStreamAsNumPy"):
        return None
    defn = layer.GetLayerDefn()
    names = [defn.GetFieldDefn(i).GetName() for i in range(defn.GetFieldCount())]
    wanted = [n for n in id_fields if n in names and defn.GetFieldDefn(names.index(n)).GetType()
              in (ogr.OFTInteger, ogr.OFTInteger64)]
    layer.SetIgnoredFields([n for n in names if n not in wanted] + ["OGR_STYLE"])
    fid_name = layer.GetFIDColumn() or "OGC_FID"
    geom_name = layer.GetGeometryColumn() or "wkb_geometry"
    total = max(layer.GetFeatureCount(0), 1)
    fids, xyzs, bad, attrs, has_z, done = [], [], [], {n: [] for n in wanted}, False, 0
    try:
        stream = layer.GetArrowStreamAsNumPy(options=["USE_MASKED_ARRAYS=YES"])
        for batch in stream:
            if feedback is not None and feedback.isCanceled():
                raise QgsProcessingException("Canceled: nothing was written")
            geometry = batch[geom_name]
            fid = np.ma.getdata(batch[fid_name]).astype(np.int64)
            if np.ma.getmaskarray(geometry).any():
                missing = fid[np.ma.getmaskarray(geometry)]
                raise QgsProcessingException(
                    f"{len(missing)} feature(s) of INPUT have no geometry (first: feature id "
                    f"{int(missing[0])}); tinstatistics measures a layer of triangles: remove them "
                    "or filter the layer")
            geometry = np.ma.getdata(geometry)
            if geometry.dtype.kind == "V":
                raw = np.frombuffer(geometry.tobytes(), np.uint8).reshape(len(geometry), -1)
                parsed = _parse_uniform(raw)
                if parsed is None:
                    parsed = _parse_triangles([bytes(row) for row in raw])
            else:
                parsed = _parse_triangles([bytes(g) for g in geometry])
            xyz, batch_z, batch_bad = parsed
            has_z = has_z or batch_z
            bad.append(fid[batch_bad])
            fids.append(fid)
            xyzs.append(xyz)
            for name in wanted:
                attrs[name].append(np.ma.masked_array(batch[name]).astype(np.int64).filled(-1))
            done += len(fid)
            if progress is not None:
                progress(min(1.0, done / total))
    except (RuntimeError, AttributeError, KeyError):  # no Arrow support for this layer
        return None
    bad = np.concatenate(bad) if bad else np.zeros(0, np.int64)
    if len(bad):
        raise QgsProcessingException(_NOT_TRIANGLES.format(count=len(bad), fid=int(bad[0])))
    fids = np.concatenate(fids) if fids else np.zeros(0, np.int64)
    xyz = np.concatenate(xyzs) if xyzs else np.zeros((0, 3, 3))
    return TriangleFeatures(fids, xyz, has_z, {n: np.concatenate(v) for n, v in attrs.items()
                                               if v})


_NOT_TRIANGLES = (
    "{count} feature(s) of INPUT are not triangles (first: feature id {fid}); tinstatistics "
    "measures a layer of triangles: every feature must be a polygon without holes whose ring has "
    "exactly 3 corners (e.g. the output of optimaltin:delaunaytin or qgis:delaunaytriangulation)")


def _parse_triangles(blobs):
    """(m, 3, 3) corners from WKB blobs; vectorized when all blobs share one layout."""
    m = len(blobs)
    if m == 0:
        return np.zeros((0, 3, 3)), False, np.zeros(0, dtype=np.int64)
    sizes = {len(b) for b in blobs}
    if len(sizes) == 1:
        size = sizes.pop()
        raw = np.frombuffer(b"".join(blobs), dtype=np.uint8).reshape(m, size)
        parsed = _parse_uniform(raw)
        if parsed is not None:
            return parsed
    xyz = np.full((m, 3, 3), np.nan)
    bad, has_z = [], False
    for i, blob in enumerate(blobs):
        corners = _parse_one(blob)
        if corners is None:
            bad.append(i)
            continue
        xyz[i] = corners[0]
        has_z = has_z or corners[1]
    return xyz, has_z, np.asarray(bad, dtype=np.int64)


def _u32(raw, offset):
    return raw[:, offset:offset + 4].copy().view("<u4")[:, 0]


def _parse_uniform(raw):
    """Vectorized parse of identical-layout little-endian WKB; None when not applicable."""
    if not (raw[:, 0] == 1).all():
        return None
    kind = _u32(raw, 1)
    if not (kind == kind[0]).all():
        return None
    kind = int(kind[0])
    offset = 5
    if kind in _MULTI_TYPES:
        if not (_u32(raw, 5) == 1).all() or not (raw[:, 9] == 1).all():
            return None
        if not (_u32(raw, 10) == _MULTI_TYPES[kind]).all():
            return None
        kind, offset = _MULTI_TYPES[kind], 14
    if kind not in _POLYGON_TYPES:
        return None
    dim, zi = _POLYGON_TYPES[kind]
    if raw.shape[1] != offset + 8 + 4 * dim * 8:
        return None
    if not ((_u32(raw, offset) == 1).all() and (_u32(raw, offset + 4) == 4).all()):
        return None
    coords = raw[:, offset + 8:].copy().view("<f8").reshape(len(raw), 4, dim)
    closed = (coords[:, 0, :2] == coords[:, 3, :2]).all(axis=1)
    xyz = np.full((len(raw), 3, 3), np.nan)
    xyz[:, :, :2] = coords[:, :3, :2]
    if zi is not None:
        xyz[:, :, 2] = coords[:, :3, zi]
    return xyz, zi is not None, np.flatnonzero(~closed)


def _parse_one(blob):
    """((3, 3) corners, has_z) of one WKB triangle, or None when it is not one."""
    try:
        if blob[0] != 1:
            return None
        (kind,) = struct.unpack_from("<I", blob, 1)
        offset = 5
        if kind in _MULTI_TYPES:
            (parts,) = struct.unpack_from("<I", blob, 5)
            if parts != 1 or blob[9] != 1:
                return None
            (kind,) = struct.unpack_from("<I", blob, 10)
            offset = 14
        if kind not in _POLYGON_TYPES:
            return None
        dim, zi = _POLYGON_TYPES[kind]
        rings, points = struct.unpack_from("<II", blob, offset)
        if rings != 1 or points != 4 or len(blob) != offset + 8 + 4 * dim * 8:
            return None
        coords = np.frombuffer(blob, dtype="<f8", count=4 * dim, offset=offset + 8).reshape(4, dim)
    except (struct.error, IndexError, ValueError):
        return None
    if not (coords[0, :2] == coords[3, :2]).all():
        return None
    corners = np.full((3, 3), np.nan)
    corners[:, :2] = coords[:3, :2]
    if zi is not None:
        corners[:, 2] = coords[:3, zi]
    return corners, zi is not None
