"""What every Optimal TIN algorithm shares: parameters, input reading, outputs, writing.

An algorithm that makes a TIN from points is "parameters + one façade call + common writing"
(orderk_tin.py is the model):

    class OrderKTinAlgorithm(PointTinAlgorithm):
        ALGORITHM_ID, DISPLAY_NAME, HELP = "orderktin", "Optimal order-k TIN", "..."

        def initExtraParameters(self):
            self.addParameter(QgsProcessingParameterNumber(K, ...))

        def triangulate(self, points, parameters, context, feedback):
            k = self.parameterAsInt(parameters, K, context)
            return core.orderk(points, k=k, **callbacks(feedback))

Own results are declared in ``initExtraOutputs`` and returned by ``extraResults(tin)``.

The base class reads and validates INPUT/Z_FIELD/DUPLICATES into a ``core.PointSet``, calls the
hook, computes every measure, and only then writes: GeoPackage destinations in one all-or-nothing
``write_layers`` call per file (the fast path), everything else through QGIS feature sinks, and
the optional mesh file. A cancel or an error at any point raises QgsProcessingException and leaves
no output file behind.
"""
import configparser
import glob
import os

import numpy as np
from qgis.core import (QgsProcessing, QgsProcessingAlgorithm, QgsProcessingContext,
                       QgsProcessingException, QgsProcessingMultiStepFeedback,
                       QgsProcessingOutputBoolean, QgsProcessingOutputLayerDefinition,
                       QgsProcessingOutputNumber, QgsProcessingParameterEnum,
                       QgsProcessingParameterFeatureSink, QgsProcessingParameterFeatureSource,
                       QgsProcessingParameterField, QgsProcessingParameterFileDestination,
                       QgsProcessingUtils, QgsWkbTypes)
from qgis.PyQt.QtGui import QIcon

from ..io import gpkg_write, qgis_io

try:  # the native module may be missing (not built) or built for another Python
    from .. import core
    NATIVE_IMPORT_ERROR = None
except ImportError as exc:  # pragma: no cover - exercised by hand, see the provider docstring
    core = None
    NATIVE_IMPORT_ERROR = exc

PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICON = os.path.join(PLUGIN_DIR, "resources", "icon.svg")

# Parameter names: a contract with pipelines and the later algorithms.
INPUT = "INPUT"
Z_FIELD = "Z_FIELD"
DUPLICATES = "DUPLICATES"
OUTPUT = "OUTPUT"
OUTPUT_EDGES = "OUTPUT_EDGES"
OUTPUT_VERTICES = "OUTPUT_VERTICES"
OUTPUT_MESH = "OUTPUT_MESH"
OUTPUT_STAB = "OUTPUT_STAB"

#: Values of DUPLICATES (the same numbers as core.DUPLICATES_*).
DUPLICATE_OPTIONS = ("Error: stop and count them", "Merge: keep the lowest z",
                     "Merge: keep the highest z", "Merge: mean z")

#: Layer outputs: name -> (description, geometry of gpkg_write.Layer, default GeoPackage table).
LAYER_OUTPUTS = {
    OUTPUT: ("Triangles", "POLYGON Z", "triangles"),
    OUTPUT_EDGES: ("Edges", "LINESTRING Z", "edges"),
    OUTPUT_VERTICES: ("Vertices", "POINT Z", "vertices"),
    OUTPUT_STAB: ("Stabbing lines (crossing the most edges)", "LINESTRING Z", "stab_lines"),
}

#: Results of every TIN algorithm (keys of ``Tin.summary()``).
SUMMARY_OUTPUTS = (
    ("NUM_POINTS", "Number of points (after merging duplicates)", QgsProcessingOutputNumber),
    ("NUM_TRIANGLES", "Number of triangles", QgsProcessingOutputNumber),
    ("LOCAL_MINIMA", "Local minima (hull vertices not counted)", QgsProcessingOutputNumber),
    ("LOCAL_MINIMA_WITH_HULL", "Local minima (hull vertices counted)", QgsProcessingOutputNumber),
    ("TOTAL_LENGTH", "Total edge length (2D)", QgsProcessingOutputNumber),
    ("MAX_ORDER", "Maximum triangle order", QgsProcessingOutputNumber),
    ("MIN_ANGLE", "Smallest angle of any triangle (degrees)", QgsProcessingOutputNumber),
    ("STABBING_NUMBER", "Most edges crossed by one axis-parallel line", QgsProcessingOutputNumber),
    ("OPTIMAL", "Proven optimal for the algorithm's objective", QgsProcessingOutputBoolean),
)

HELP_DEFINITIONS = """
<h3>Definitions</h3>
<p><b>Local minimum</b>: a vertex all of whose TIN neighbours are higher, where "higher" compares
(z, input order): ties in z are broken by input order (ascending feature id for a GeoPackage), so
a flat pit counts exactly once. <b>Hull vertices</b> (every point on the boundary of the convex hull,
including points in the middle of a hull edge) are not counted in LOCAL_MINIMA; they are in
LOCAL_MINIMA_WITH_HULL.</p>
<p><b>Order</b> of a triangle: the number of input points strictly inside its circumcircle (points on
the circle do not count). A Delaunay TIN has order 0 everywhere.</p>
"""

HELP_POINT_INPUT = """
<h3>Parameters</h3>
<p><b>INPUT</b>: a point layer (Point or PointZ; MultiPoints are exploded, every part keeps the
feature id). Use a projected CRS: triangulating longitude/latitude degrees distorts lengths,
angles, slopes and the triangulation itself. A geographic CRS gives a warning and the run
continues; reproject the layer first (e.g. to UTM) for meaningful results.</p>
<p><b>Z_FIELD</b> (optional): a numeric field holding the elevation. Without it the geometry's Z is
used; a layer with neither is refused with a message saying which to provide. A NULL z is an
error like NaN.</p>
<p><b>DUPLICATES</b>: points with identical x and y. 0 = error (the message counts them), 1 = merge
each group keeping the lowest z, 2 = keep the highest z, 3 = mean z. A merged group sits where its
first member was in the input order.</p>
"""

HELP_OUTPUTS = """
<h3>Outputs</h3>
<p><b>OUTPUT</b> triangles (PolygonZ): <code>v0, v1, v2</code> input feature ids of the corners
(counter-clockwise), <code>order</code>, <code>area</code> (2D), <code>slope_deg</code>,
<code>aspect_deg</code> (downhill direction clockwise from north, -1 on flat facets) and
<code>min_angle_deg</code>.<br>
<b>OUTPUT_EDGES</b> (optional) edges (LineStringZ): <code>v0, v1, length</code> (2D length).<br>
<b>OUTPUT_VERTICES</b> (optional) vertices (PointZ): <code>fid_in</code> (input feature id),
<code>z</code>, <code>degree</code> (number of TIN neighbours), <code>on_hull</code> and
<code>local_min</code> as integers 0/1 (they work in every format, including Shapefile, and sum to
the counts: the sum of <code>local_min</code> is LOCAL_MINIMA).<br>
<b>OUTPUT_MESH</b> (optional) a mesh file loaded as a QGIS mesh layer ("Bed Elevation" = z):
<code>.2dm</code> (written with full double precision; 2DM has no CRS, the loaded layer is given
the input CRS) or <code>.nc</code> (UGRID NetCDF through MDAL: exact, keeps the CRS).</p>
<p>Outputs keep the input CRS. A GeoPackage destination (<code>x.gpkg</code> or
<code>ogr:dbname='x.gpkg' table="t" (geom)</code>) is written directly, with its spatial index, all
outputs of one file in one all-or-nothing step; several outputs into one file become separate
layers (a plain path names the layer after the file when it is the only output there, otherwise
<code>triangles</code>, <code>edges</code>, <code>vertices</code>). Other destinations (temporary
layers, Shapefile, GeoJSON, ...) go through QGIS's writers; Shapefile truncates
<code>min_angle_deg</code> to 10 characters.</p>
<p>Results: NUM_POINTS, NUM_TRIANGLES, LOCAL_MINIMA, LOCAL_MINIMA_WITH_HULL, TOTAL_LENGTH,
MAX_ORDER, MIN_ANGLE, STABBING_NUMBER (the most edges one axis-parallel line through no input
point crosses) and OPTIMAL (true when the TIN is proven optimal for the algorithm's objective).</p>
<p>Everything is computed before anything is written: a canceled or failed run raises an error
and leaves no output file behind.</p>
"""


def plugin_version():
    """``version`` from metadata.txt (next to the package when staged)."""
    parser = configparser.ConfigParser(interpolation=None)
    parser.read(os.path.join(PLUGIN_DIR, "metadata.txt"), encoding="utf-8")
    return parser.get("general", "version", fallback="")


def callbacks(feedback):
    """The façade's ``progress`` (fraction 0..1) and ``is_canceled`` bound to a feedback."""
    return dict(progress=lambda fraction: feedback.setProgress(100.0 * fraction),
                is_canceled=feedback.isCanceled)


def sub_feedback(steps, feedback):
    """QgsProcessingMultiStepFeedback over ``feedback`` that is canceled if ``feedback`` already is.

    A multi-step feedback only follows its parent's ``canceled`` signal from its creation on, so
    one made after the parent was canceled would never report the cancel.
    """
    multi = QgsProcessingMultiStepFeedback(max(steps, 1), feedback)
    if feedback is not None and feedback.isCanceled():
        multi.cancel()
    return multi


def forget_load(context, keys):
    """Remove ``keys`` from the context's layers to load on completion."""
    if not keys:
        return
    layers = context.layersToLoadOnCompletion()
    for key in keys:
        layers.pop(key, None)
    context.setLayersToLoadOnCompletion(layers)


def warn_if_geographic(crs, what, feedback):
    """Degrees as coordinates distort every length and angle: say so, and go on."""
    if crs.isValid() and crs.isGeographic():
        feedback.pushWarning(
            f"{what} is in a geographic CRS ({crs.authid() or crs.description()}): "
            "triangulating degrees distorts lengths, angles and slopes. Reproject the layer "
            "to a projected CRS (e.g. its UTM zone) for meaningful results; continuing.")


def check_canceled(feedback):
    if feedback.isCanceled():
        raise QgsProcessingException("Canceled: nothing was written")


def measure(tin, feedback):
    """``tin.summary()`` with progress, raising on cancel between its measures."""
    try:
        return tin.summary(**callbacks(feedback))
    except core.CanceledError as exc:
        raise QgsProcessingException("Canceled: nothing was written") from exc


class OutputPlan:
    """Where one requested layer output goes, decided before any work starts."""

    def __init__(self, name, destination, target, value):
        self.name = name
        self.destination = destination
        self.target = target  # qgis_io.GpkgTarget, or None for a feature sink
        self.value = value  # the raw parameter value (for load-on-completion details)
        self.table = target.table if target is not None else ""


class TinAlgorithmBase(QgsProcessingAlgorithm):
    """Metadata, native-module check, output planning and writing shared by every algorithm."""

    ALGORITHM_ID = ""
    DISPLAY_NAME = ""
    HELP = ""

    def name(self):
        return self.ALGORITHM_ID

    def displayName(self):  # noqa: N802 (QGIS's names from here on)
        return self.DISPLAY_NAME

    def group(self):
        return "TIN"

    def groupId(self):
        return "tin"

    def shortHelpString(self):
        return self.HELP

    def helpUrl(self):
        return "https://github.com/optimal-tin/optimal-tin"

    def icon(self):
        return QIcon(ICON)

    def svgIconPath(self):
        return ICON

    def createInstance(self):
        return type(self)()

    def canExecute(self):
        if NATIVE_IMPORT_ERROR is not None:
            core_dir = os.path.join(PLUGIN_DIR, "core")
            if not glob.glob(os.path.join(core_dir, "_native*.so")) + glob.glob(
                    os.path.join(core_dir, "_native*.pyd")):
                problem = f"is not built (there is no _native module in {core_dir})"
            else:
                problem = (f"could not be imported ({NATIVE_IMPORT_ERROR}); it was probably built "
                           "for another Python than the one QGIS runs")
            return False, (
                f"The Optimal TIN native module {problem}. Build and install the plugin from its "
                "source folder with `make install` (it builds against the Python QGIS uses) and "
                "restart QGIS.")
        return True, ""

    def requireNative(self):
        ok, message = self.canExecute()
        if not ok:
            raise QgsProcessingException(message)

    # -- outputs ---------------------------------------------------------------------------

    def addLayerOutputParameters(self, names, optional=()):
        for name in names:
            description, _, _ = LAYER_OUTPUTS[name]
            kind = {OUTPUT: QgsProcessing.TypeVectorPolygon,
                    OUTPUT_EDGES: QgsProcessing.TypeVectorLine,
                    OUTPUT_VERTICES: QgsProcessing.TypeVectorPoint,
                    OUTPUT_STAB: QgsProcessing.TypeVectorLine}[name]
            is_optional = name in optional
            self.addParameter(QgsProcessingParameterFeatureSink(
                name, description, kind, optional=is_optional, createByDefault=not is_optional))

    def addSummaryOutputs(self, names=None):
        for name, description, cls in SUMMARY_OUTPUTS:
            if names is None or name in names:
                self.addOutput(cls(name, description))

    def planOutputs(self, parameters, context, names):
        """Evaluate the layer destinations and fix GeoPackage table names; fail early."""
        plans = []
        for name in names:
            registered = set(context.layersToLoadOnCompletion())
            destination = self.parameterAsOutputLayer(parameters, name, context)
            # parameterAsOutputLayer registers the raw destination for loading when a project is
            # set (the GUI, runAndLoadResults): forget it, the writing registers the real layer.
            forget_load(context, set(context.layersToLoadOnCompletion()) - registered)
            if not destination:
                continue
            plans.append(OutputPlan(name, destination, qgis_io.gpkg_target(destination),
                                    parameters.get(name)))
        files = [p.destination for p in plans
                 if p.target is None and not p.destination.startswith("memory:")]
        for destination in files:
            if files.count(destination) > 1:
                raise QgsProcessingException(
                    f"two outputs write the same file {destination}: give each its own file "
                    "(only a GeoPackage takes several outputs as separate layers)")
        by_file = {}
        for plan in plans:
            if plan.target is not None:
                by_file.setdefault(plan.target.key, []).append(plan)
        for group in by_file.values():
            plain = [p for p in group if not p.table]
            for p in plain:
                stem = os.path.splitext(os.path.basename(p.target.path))[0]
                p.table = stem if len(plain) == 1 and len(group) == 1 else LAYER_OUTPUTS[p.name][2]
            tables = [p.table.lower() for p in group]
            for p in group:
                if tables.count(p.table.lower()) > 1:
                    raise QgsProcessingException(
                        f"two outputs write the layer {p.table!r} of {p.target.path}: give each "
                        "output its own table (ogr:dbname='x.gpkg' table=\"name\" (geom))")
        return plans

    def writeOutputs(self, plans, layers, crs, parameters, context, feedback, mesh=None):
        """Write every planned layer (``layers``: output name -> gpkg_write.Layer) and the mesh.

        Feature sinks first, then the mesh, then one ``write_layers`` call per GeoPackage. If any
        step fails or is canceled, the files already written by this run are removed.
        """
        results, written = {}, []
        sink_plans = [p for p in plans if p.target is None]
        groups = {}
        for plan in plans:
            if plan.target is not None:
                groups.setdefault(plan.target.key, []).append(plan)
        steps = len(sink_plans) + (mesh is not None) + len(groups)
        multi = sub_feedback(steps, feedback)
        step = 0
        try:
            for plan in sink_plans:
                multi.setCurrentStep(step)
                step += 1
                layer = layers[plan.name]
                sink, dest_id = self.parameterAsSink(
                    parameters, plan.name, context, qgis_io.qgs_fields(layer.fields),
                    qgis_io.WKB_TYPES[layer.geometry], crs)
                if sink is None:
                    raise QgsProcessingException(self.invalidSinkError(parameters, plan.name))
                written.append(("sink", plan.destination))
                try:
                    qgis_io.write_sink(sink, layer, multi,
                                       progress=lambda f: multi.setProgress(100.0 * f))
                finally:
                    del sink
                results[plan.name] = dest_id
            if mesh is not None:
                multi.setCurrentStep(step)
                step += 1
                check_canceled(multi)
                path, xyz, triangles = mesh
                results[OUTPUT_MESH] = qgis_io.write_mesh(path, xyz, triangles, crs)
                written.append(("file", results[OUTPUT_MESH]))
                self.loadMeshOnCompletion(results[OUTPUT_MESH], crs, context)
            srs = qgis_io.srs_from_crs(crs)
            for group in groups.values():
                multi.setCurrentStep(step)
                step += 1
                path = group[0].target.path
                replace = any(p.target.plain for p in group)
                gpkg_layers = []
                for plan in group:
                    layer = layers[plan.name]
                    gpkg_layers.append(gpkg_write.Layer(plan.table, layer.geometry, layer.xyz,
                                                        layer.connectivity, layer.fields))
                os.makedirs(os.path.dirname(path), exist_ok=True)
                existed = os.path.exists(path)
                gpkg_write.write_layers(path, gpkg_layers, srs=srs, replace_file=replace,
                                        **callbacks(multi))
                if replace or not existed:
                    written.append(("file", path))
                for plan in group:
                    results[plan.name] = qgis_io.gpkg_uri(path, plan.table)
                    self.loadLayerOnCompletion(plan, results[plan.name], context)
        except core.CanceledError as exc:
            self._remove(written)
            raise QgsProcessingException("Canceled: nothing was written") from exc
        except (ValueError, OSError) as exc:
            self._remove(written)
            raise QgsProcessingException(f"Could not write the outputs: {exc}") from exc
        except BaseException:
            self._remove(written)
            raise
        return results

    @staticmethod
    def _remove(written):
        for kind, destination in written:
            if kind == "sink":
                qgis_io.remove_file_output(destination)
            elif os.path.isfile(destination):
                os.remove(destination)

    def loadLayerOnCompletion(self, plan, uri, context):
        """As a feature sink does: load when the caller asked (a destination project is set)."""
        value = plan.value
        if isinstance(value, QgsProcessingOutputLayerDefinition) and value.destinationProject:
            name = value.destinationName or LAYER_OUTPUTS[plan.name][0]
            context.addLayerToLoadOnCompletion(uri, QgsProcessingContext.LayerDetails(
                name, value.destinationProject, plan.name, QgsProcessingUtils.LayerHint.Vector))

    def loadMeshOnCompletion(self, path, crs, context):
        project = context.project()
        if project is None:
            return
        details = QgsProcessingContext.LayerDetails(
            "Mesh", project, OUTPUT_MESH, QgsProcessingUtils.LayerHint.Mesh)
        if path.lower().endswith(".2dm") and crs is not None and crs.isValid():
            details.setPostProcessor(qgis_io.keep_post_processor(qgis_io.SetCrs(crs)))
        context.addLayerToLoadOnCompletion(path, details)

    # -- TIN to layers ----------------------------------------------------------------------

    @staticmethod
    def tinLayers(tin, names, feedback):
        """gpkg_write.Layer objects of the requested outputs (the table name is set later)."""
        xyz = np.column_stack([tin.xy, tin.z])
        ids = tin.ids
        layers = {}
        check_canceled(feedback)
        if OUTPUT in names:
            t = tin.triangles
            attributes = tin.attributes
            layers[OUTPUT] = gpkg_write.Layer("triangles", "POLYGON Z", xyz, t, {
                "v0": ids[t[:, 0]], "v1": ids[t[:, 1]], "v2": ids[t[:, 2]],
                "order": np.asarray(tin.order, dtype=np.int32),
                "area": attributes["area"], "slope_deg": attributes["slope_deg"],
                "aspect_deg": attributes["aspect_deg"], "min_angle_deg": attributes["min_angle_deg"]})
        check_canceled(feedback)
        if OUTPUT_EDGES in names:
            e = tin.edges
            layers[OUTPUT_EDGES] = gpkg_write.Layer("edges", "LINESTRING Z", xyz, e, {
                "v0": ids[e[:, 0]], "v1": ids[e[:, 1]], "length": tin.edge_lengths})
        check_canceled(feedback)
        if OUTPUT_VERTICES in names:
            layers[OUTPUT_VERTICES] = gpkg_write.Layer(
                "vertices", "POINT Z", xyz, np.arange(len(xyz), dtype=np.int64), {
                    "fid_in": ids, "z": tin.z, "degree": np.asarray(tin.degree, dtype=np.int32),
                    "on_hull": np.asarray(tin.on_hull, dtype=np.int32),
                    "local_min": np.asarray(tin.local_min, dtype=np.int32)})
        return layers

    # -- input ------------------------------------------------------------------------------

    def readPoints(self, parameters, context, feedback, input_name=INPUT, z_name=Z_FIELD,
                   duplicates_name=DUPLICATES, what="INPUT", z_required=True):
        """Validate and read a point layer into a ``core.PointSet``; returns (points, crs).

        Without ``z_required`` a layer with no elevation (no Z, no Z_FIELD) gets z = 0.

        The layer is read from its file (GeoPackage or Shapefile, else exported to a temporary
        GeoPackage by QGIS) with ``ogr_read.read_points``; all checks QGIS does not do are here.
        """
        from ..io import ogr_read  # noqa: PLC0415 - keeps the provider loadable without it

        source = self.parameterAsSource(parameters, input_name, context)
        if source is None:
            raise QgsProcessingException(self.invalidSourceError(parameters, input_name))
        wkb_type = source.wkbType()
        if QgsWkbTypes.geometryType(wkb_type) != QgsWkbTypes.PointGeometry:
            raise QgsProcessingException(
                f"{what} must be a point layer (Point, PointZ or MultiPoint); it is "
                f"{QgsWkbTypes.displayString(wkb_type) or 'a table without geometry'}. "
                "Choose the elevation points (for a triangles layer use optimaltin:tinstatistics)")
        fields = source.fields()
        numeric = [f.name() for f in fields if f.isNumeric()]
        z_field = self.parameterAsString(parameters, z_name, context) if z_name else ""
        if z_field:
            index = fields.lookupField(z_field)
            if index < 0:
                raise QgsProcessingException(
                    f"{z_name} {z_field!r} is not a field of {what}; "
                    + (f"its numeric fields are: {', '.join(numeric)}" if numeric else
                       "it has no numeric field: use a PointZ layer and leave it empty"))
            if not fields.at(index).isNumeric():
                raise QgsProcessingException(
                    f"{z_name} {z_field!r} is a {fields.at(index).typeName()} field, not numeric; "
                    + (f"choose one of: {', '.join(numeric)}" if numeric else
                       "convert it to a number (e.g. with the Field calculator, to_real()) first"))
            z_field = fields.at(index).name()
        elif not QgsWkbTypes.hasZ(wkb_type) and z_required:
            raise QgsProcessingException(
                f"{what} has no elevation: its geometry is {QgsWkbTypes.displayString(wkb_type)} "
                f"(no Z). Set {z_name} to the field holding the elevation"
                + (f" (numeric fields: {', '.join(numeric)})" if numeric else "")
                + " or use a PointZ layer")
        crs = source.sourceCrs()
        warn_if_geographic(crs, what, feedback)
        layer = self.parameterAsVectorLayer(parameters, input_name, context)
        try:
            if qgis_io.direct_file_source(parameters.get(input_name), layer):
                # The fast route: GDAL reads the file into numpy (0.2 s per million points).
                path, layer_name = self.parameterAsCompatibleSourceLayerPathAndLayerName(
                    parameters, input_name, context, ["gpkg", "shp"], "gpkg", feedback)
                check_canceled(feedback)
                data = ogr_read.read_points(path, layer_name or None, z_field or None,
                                            **callbacks(feedback))
            else:
                # Memory layers, selections, filtered layers, other providers: exact and
                # without a temporary export (see qgis_io.direct_file_source).
                data = qgis_io.read_points_qgis(source, z_field or None, feedback,
                                                progress=callbacks(feedback)["progress"])
        except core.CanceledError as exc:
            raise QgsProcessingException("Canceled: nothing was written") from exc
        except ValueError as exc:
            raise QgsProcessingException(f"{what}: {exc}") from exc
        check_canceled(feedback)
        if data.z is None and not z_required:
            feedback.pushInfo(f"{what} has no elevation: z = 0 on the TIN")
            data.z = np.zeros(len(data.xy))
        if data.z is None:
            raise QgsProcessingException(
                f"{what} has no elevation: set {z_name} to the field holding it or use PointZ")
        if getattr(data, "skipped", 0):
            first = getattr(data, "first_skipped", None)
            raise QgsProcessingException(
                f"{data.skipped} feature(s) of {what} have no geometry or NaN coordinates"
                + (f" (first: feature id {first})" if first is not None else "")
                + "; remove them or filter the layer (e.g. \"is_empty_or_null($geometry)\" "
                "selects them) and run again")
        duplicates = self.parameterAsEnum(parameters, duplicates_name, context)
        try:
            points = core.prepare_points(data.xy, data.z, data.fids, duplicates=duplicates)
        except core.InputError as exc:
            raise QgsProcessingException(f"{what}: {exc}") from exc
        if points.merged:
            feedback.pushInfo(f"{points.merged} duplicate point(s) merged "
                              f"({DUPLICATE_OPTIONS[duplicates]}): {len(points)} points remain")
        return points, crs


class PointTinAlgorithm(TinAlgorithmBase):
    """A TIN from elevation points: the shared parameters, one hook, the shared outputs.

    Subclasses set ALGORITHM_ID, DISPLAY_NAME and HELP, add their own parameters in
    :meth:`initExtraParameters` and implement :meth:`triangulate`.
    """

    #: Names of the layer outputs in the order they are declared.
    LAYER_OUTPUT_NAMES = (OUTPUT, OUTPUT_EDGES, OUTPUT_VERTICES)
    #: False for algorithms that do not use elevations: points without z get z = 0.
    Z_REQUIRED = True

    def initAlgorithm(self, config=None):  # noqa: N802
        self.addParameter(QgsProcessingParameterFeatureSource(
            INPUT, "Elevation points", [QgsProcessing.TypeVectorPoint]))
        self.addParameter(QgsProcessingParameterField(
            Z_FIELD, "Elevation field (empty: the geometry's Z)", parentLayerParameterName=INPUT,
            type=QgsProcessingParameterField.Numeric, optional=True))
        self.addParameter(QgsProcessingParameterEnum(
            DUPLICATES, "Duplicate x,y points", options=list(DUPLICATE_OPTIONS), defaultValue=0))
        self.initExtraParameters()
        self.addLayerOutputParameters(self.LAYER_OUTPUT_NAMES,
                                      optional=set(self.LAYER_OUTPUT_NAMES) - {OUTPUT})
        self.addParameter(QgsProcessingParameterFileDestination(
            OUTPUT_MESH, "Mesh", fileFilter="2DM (*.2dm);;UGRID (*.nc)", optional=True,
            createByDefault=False))
        self.addSummaryOutputs()
        self.initExtraOutputs()

    def initExtraParameters(self):  # noqa: N802
        """Hook: add the algorithm's own parameters (between DUPLICATES and the outputs)."""

    def initExtraOutputs(self):  # noqa: N802
        """Hook: declare the algorithm's own results (after the common ones)."""

    def extraResults(self, tin):  # noqa: N802
        """Hook: values of the outputs declared in :meth:`initExtraOutputs`."""
        return {}

    def extraLayers(self, tin, names):  # noqa: N802
        """Hook: gpkg_write.Layer objects of the algorithm's own layer outputs among ``names``
        (declared by adding them to LAYER_OUTPUT_NAMES)."""
        return {}

    def triangulate(self, points, parameters, context, feedback):
        """Hook: one façade call returning a ``core.Tin``; pass ``**callbacks(feedback)``."""
        raise NotImplementedError

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        self.requireNative()
        plans = self.planOutputs(parameters, context, self.LAYER_OUTPUT_NAMES)
        mesh_path = self.parameterAsFileOutput(parameters, OUTPUT_MESH, context)
        if mesh_path and os.path.splitext(mesh_path)[1].lower() not in qgis_io.MESH_EXTENSIONS:
            raise QgsProcessingException(
                f"OUTPUT_MESH must end in .2dm or .nc (UGRID), got {os.path.basename(mesh_path)!r}")
        steps = sub_feedback(4, feedback)

        steps.setCurrentStep(0)
        steps.pushInfo("Reading the points")
        points, crs = self.readPoints(parameters, context, steps, z_required=self.Z_REQUIRED)

        steps.setCurrentStep(1)
        steps.pushInfo(f"Triangulating {len(points)} points")
        try:
            tin = self.triangulate(points, parameters, context, steps)
            check_canceled(steps)
            steps.setCurrentStep(2)
            steps.pushInfo("Measuring the TIN")
            summary = measure(tin, steps)
            layers = self.tinLayers(tin, [p.name for p in plans], steps)
            layers.update(self.extraLayers(tin, [p.name for p in plans]))
        except core.CanceledError as exc:
            raise QgsProcessingException("Canceled: nothing was written") from exc
        except core.InputError as exc:
            raise QgsProcessingException(str(exc)) from exc
        check_canceled(steps)

        steps.setCurrentStep(3)
        steps.pushInfo("Writing the outputs")
        mesh = None
        if mesh_path:
            mesh = (mesh_path, np.column_stack([tin.xy, tin.z]), tin.triangles)
        results = self.writeOutputs(plans, layers, crs, parameters, context, steps, mesh=mesh)
        steps.setProgress(100)
        results.update(summary)
        results.update(self.extraResults(tin))
        return results
