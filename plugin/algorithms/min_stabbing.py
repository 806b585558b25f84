"""optimaltin:minstabbing — a TIN that axis-parallel lines cross as little as possible."""
import numpy as np
from qgis.core import (QgsProcessingOutputNumber, QgsProcessingParameterEnum,
                       QgsProcessingParameterNumber)

from ..io import gpkg_write
from .common import (HELP_DEFINITIONS, HELP_OUTPUTS, HELP_POINT_INPUT, LAYER_OUTPUTS, OUTPUT,
                     OUTPUT_EDGES, OUTPUT_STAB, OUTPUT_VERTICES, PointTinAlgorithm, callbacks,
                     core)

METHOD = "METHOD"
K = "K"
TIME_LIMIT = "TIME_LIMIT"

METHOD_OPTIONS = ("Exact (integer program)", "Heuristic (flipping, BER start, reduced edges)",
                  "Auto (exact for small inputs)")

EXTRA_OUTPUTS = (
    ("LOWER_BOUND", "Proven lower bound on the stabbing number", QgsProcessingOutputNumber),
    ("DELAUNAY_STABBING_NUMBER", "Stabbing number of the Delaunay TIN", QgsProcessingOutputNumber),
)

# The size limits quoted in the help (the provider must load even without the native module).
EXACT_MAX, REDUCED_MAX, AUTO_MAX = ((core.stabbing.EXACT_MAX_POINTS,
                                     core.stabbing.REDUCED_IP_MAX_POINTS,
                                     core.stabbing.AUTO_EXACT_MAX_POINTS) if core is not None
                                    else ("a few hundred",) * 3)

HELP = f"""
<p>Builds a TIN with a <b>low axis-parallel stabbing number</b>: the most edges that one
horizontal or vertical line crosses. A low number means a "shallow" TIN, good for ray shooting and
line-of-sight queries along rows and columns (Alvarez, Fekete &amp; Schmidt, "Computing
triangulations with minimum stabbing number"). The problem is NP-hard: the exact method is for
small inputs; the heuristic scales to millions of points.</p>
<p><b>Stabbing number</b> (the same definition everywhere in this plugin): only axis-parallel lines
that pass through no input point count, one per gap between consecutive distinct x coordinates,
likewise y; an edge is crossed when its two ends lie strictly on opposite sides of the line.</p>
<h3>Parameters</h3>
<p><b>METHOD</b>: 0 = exact: an integer program over all empty triangles (HiGHS) that proves the
minimum (up to {EXACT_MAX} points; above, the heuristic's TIN is kept and
OPTIMAL is false); 1 = heuristic: edge flipping from the Delaunay TIN and from a greedy
construction that inserts the edges raising the stabs' lower bounds least (BER), plus, up to
{REDUCED_MAX} points, the integer program on the reduced edge set, the
best result kept; 2 = auto (default): exact up to {AUTO_MAX} points,
heuristic above.<br>
<b>K</b> (default -1 = unrestricted): restrict to order-K triangles (at most K points inside each
triangle's circumcircle), e.g. to keep triangles well shaped; 0 keeps a Delaunay TIN (the best one
where points are cocircular). With K &ge; 0 the greedy start is not used.<br>
<b>TIME_LIMIT</b> (seconds, default 60): the budget of the integer programs. When it runs out the
best TIN found is kept, OPTIMAL is false and LOWER_BOUND says how far it may be from the
minimum.</p>
{HELP_POINT_INPUT}
{HELP_OUTPUTS}
<p><b>OUTPUT_STAB</b> (optional) lines (LineStringZ, z = 0) across the points' extent: every stab
that attains the stabbing number, with <code>axis</code> (vertical or horizontal),
<code>position</code> (the line's x or y, midway between the neighbouring point coordinates),
<code>crossings</code> and <code>lower_bound</code> (the bridge bound of that line).</p>
<p>Also: LOWER_BOUND (proven: the largest bridge bound of Theorem 3 over all lines, or the
integer program's bound; OPTIMAL is true when the stabbing number equals it) and
DELAUNAY_STABBING_NUMBER (for comparison).</p>
{HELP_DEFINITIONS}
"""


class MinStabbingAlgorithm(PointTinAlgorithm):
    """Low or minimum stabbing number TIN around ``core.minstabbing``."""

    ALGORITHM_ID = "minstabbing"
    DISPLAY_NAME = "Minimum stabbing number TIN"
    HELP = HELP
    LAYER_OUTPUT_NAMES = (OUTPUT, OUTPUT_EDGES, OUTPUT_VERTICES, OUTPUT_STAB)

    def initExtraParameters(self):  # noqa: N802
        self.addParameter(QgsProcessingParameterEnum(
            METHOD, "Method", options=list(METHOD_OPTIONS), defaultValue=core.METHOD_AUTO))
        self.addParameter(QgsProcessingParameterNumber(
            K, "Order K of the triangles (-1: unrestricted)",
            QgsProcessingParameterNumber.Integer, defaultValue=-1, minValue=-1))
        self.addParameter(QgsProcessingParameterNumber(
            TIME_LIMIT, "Time limit for the integer programs (seconds)",
            QgsProcessingParameterNumber.Double, defaultValue=60.0, minValue=0.001))

    def initExtraOutputs(self):  # noqa: N802
        for name, description, cls in EXTRA_OUTPUTS:
            self.addOutput(cls(name, description))

    def triangulate(self, points, parameters, context, feedback):
        method = self.parameterAsEnum(parameters, METHOD, context)
        k = self.parameterAsInt(parameters, K, context)
        limit = self.parameterAsDouble(parameters, TIME_LIMIT, context)
        feedback.pushInfo(f"Method: {METHOD_OPTIONS[method].lower()}"
                          + (f", order-{k} triangles" if k >= 0 else ""))
        tin = core.minstabbing(points, method=method, k=k, time_limit=limit,
                               log=feedback.pushInfo, **callbacks(feedback))
        r = tin.report
        tried = ", ".join(f"{name} {value}" for name, value in r.candidates.items())
        feedback.pushInfo(f"Stabbing numbers: {tried}")
        feedback.pushInfo(
            f"Stabbing number {r.stabbing_number} (from {r.start}; Delaunay TIN "
            f"{r.delaunay_stabbing_number}); lower bound {r.lower_bound} (bridge bound "
            f"{r.bridge_bound}); {'proven optimal' if r.optimal else 'not proven optimal'}; "
            f"{r.seconds:.1f} s")
        return tin

    def extraResults(self, tin):  # noqa: N802
        r = tin.report
        return {"LOWER_BOUND": r.lower_bound,
                "DELAUNAY_STABBING_NUMBER": r.delaunay_stabbing_number}

    def extraLayers(self, tin, names):  # noqa: N802
        if OUTPUT_STAB not in names:
            return {}
        stabs = tin.report.max_stabs
        lo, hi = tin.xy.min(axis=0), tin.xy.max(axis=0)
        xyz = np.zeros((2 * len(stabs), 3))
        for i, (axis, position, _, _) in enumerate(stabs):
            if axis == "vertical":
                xyz[2 * i, :2], xyz[2 * i + 1, :2] = (position, lo[1]), (position, hi[1])
            else:
                xyz[2 * i, :2], xyz[2 * i + 1, :2] = (lo[0], position), (hi[0], position)
        fields = {
            "axis": np.array([s[0] for s in stabs], dtype=object),
            "position": np.array([s[1] for s in stabs], dtype=np.float64),
            "crossings": np.array([s[2] for s in stabs], dtype=np.int32),
            "lower_bound": np.array([s[3] for s in stabs], dtype=np.int32),
        }
        connectivity = np.arange(2 * len(stabs), dtype=np.int64).reshape(-1, 2)
        return {OUTPUT_STAB: gpkg_write.Layer(LAYER_OUTPUTS[OUTPUT_STAB][2], "LINESTRING Z", xyz,
                                              connectivity, fields)}
