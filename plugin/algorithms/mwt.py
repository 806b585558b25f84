"""optimaltin:mwt — the exact minimum-weight triangulation (least total edge length)."""
from qgis.core import (QgsProcessingOutputNumber, QgsProcessingParameterBoolean,
                       QgsProcessingParameterNumber)

from .common import HELP_DEFINITIONS, HELP_OUTPUTS, HELP_POINT_INPUT, PointTinAlgorithm, callbacks, core

LMT_PLUS = "LMT_PLUS"
THREADS = "THREADS"
TIME_LIMIT = "TIME_LIMIT"

EXTRA_OUTPUTS = (
    ("DIAMOND_EDGES", "Candidate edges passing the diamond test", QgsProcessingOutputNumber),
    ("LMT_POSSIBLE", "Edges left possible by the LMT-skeleton", QgsProcessingOutputNumber),
    ("LMT_CERTAIN", "Certain edges (in every minimum-weight triangulation)",
     QgsProcessingOutputNumber),
    ("FACES", "Faces bounded by certain edges", QgsProcessingOutputNumber),
    ("NONSIMPLE_FACES", "Faces with components inside", QgsProcessingOutputNumber),
    ("LOWER_BOUND", "Proven lower bound on the minimum total length", QgsProcessingOutputNumber),
)

HELP = f"""
<p>Builds the <b>minimum-weight triangulation</b> (MWT): of all triangulations of the points, the
one with the least total edge length, proven optimal (Haas, "Solving large-scale minimum-weight
triangulation instances to provable optimality", SoCG 2018). The problem is NP-hard in general,
yet on real and random point sets the filters below leave small faces that dynamic programming
closes, so millions of points are solved exactly.</p>
<p>How: the <i>diamond test</i> keeps only edges that can be in an MWT (about 11.6 per point on
random data); the <i>LMT-skeleton</i> removes edges that are in no locally minimal triangulation and
finds <i>certain</i> edges, crossed by no remaining one; the faces they bound are triangulated by
dynamic programming over their remaining edges, with sums of lengths compared exactly where
floating point cannot decide; a face with points or pieces inside is closed by enumerating the
edge that connects them, and, beyond that, by an exact integer program (HiGHS).</p>
<h3>Parameters</h3>
<p><b>LMT_PLUS</b> (default true): where the plain LMT-skeleton leaves a face with points or pieces
inside, also run the improved LMT-skeleton of Aichholzer et al. on the edges left (it can make
such faces simple). When every face is already simple, the dynamic programs close them all and
LMT+ is skipped: around empty regions with many points on their border (water in LiDAR data,
scan-line gaps) it would be the slowest stage. The optimum is the same either way.<br>
<b>THREADS</b> (default 0 = all cores): threads for the diamond filter, the half-edge sort, the
LMT and LMT+ loops, the crossing tests and the faces (the result does not depend on the
count).<br>
<b>TIME_LIMIT</b> (seconds, default 600): the budget of the integer programs together. A face not
solved to proven optimality in time keeps the best solution found; OPTIMAL is then false and
LOWER_BOUND says how far the result may be from the minimum.</p>
{HELP_POINT_INPUT}
<p>Elevations are carried onto the TIN but do not change it; a layer without any gets z = 0.</p>
{HELP_OUTPUTS}
<p>Also: DIAMOND_EDGES, LMT_POSSIBLE, LMT_CERTAIN, FACES, NONSIMPLE_FACES (the pipeline's
figures) and LOWER_BOUND (equal to TOTAL_LENGTH when OPTIMAL is true).</p>
{HELP_DEFINITIONS}
"""


class MwtAlgorithm(PointTinAlgorithm):
    """Minimum-weight triangulation: the common point parameters and outputs around ``core.mwt``."""

    ALGORITHM_ID = "mwt"
    DISPLAY_NAME = "Minimum-weight triangulation"
    HELP = HELP
    Z_REQUIRED = False

    def initExtraParameters(self):  # noqa: N802
        self.addParameter(QgsProcessingParameterBoolean(
            LMT_PLUS, "Improved LMT-skeleton (LMT+)", defaultValue=True))
        self.addParameter(QgsProcessingParameterNumber(
            THREADS, "Threads (0 = all cores)", QgsProcessingParameterNumber.Integer,
            defaultValue=0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber(
            TIME_LIMIT, "Time limit for the integer programs (seconds)",
            QgsProcessingParameterNumber.Double, defaultValue=600.0, minValue=0.001))

    def initExtraOutputs(self):  # noqa: N802
        for name, description, cls in EXTRA_OUTPUTS:
            self.addOutput(cls(name, description))

    def triangulate(self, points, parameters, context, feedback):
        tin = core.mwt(points, lmt_plus=self.parameterAsBoolean(parameters, LMT_PLUS, context),
                       threads=self.parameterAsInt(parameters, THREADS, context),
                       time_limit=self.parameterAsDouble(parameters, TIME_LIMIT, context),
                       log=feedback.pushInfo, **callbacks(feedback))
        r = tin.report
        feedback.pushInfo(
            f"{r.diamond_edges} diamond edges, {r.lmt_certain} certain and {r.lmt_possible} "
            f"possible after the LMT-skeleton; {r.faces} faces ({r.nonsimple_faces} with "
            f"components inside, {len(r.integer_program_faces)} by the integer program); "
            f"total length {r.total_length:.6f}; {r.seconds:.1f} s")
        if not r.optimal:
            feedback.reportError(f"Not proven optimal: the optimum is at least {r.lower_bound:.9g}",
                                 fatalError=False)
        return tin

    def extraResults(self, tin):  # noqa: N802
        r = tin.report
        return {"DIAMOND_EDGES": r.diamond_edges, "LMT_POSSIBLE": r.lmt_possible,
                "LMT_CERTAIN": r.lmt_certain, "FACES": r.faces,
                "NONSIMPLE_FACES": r.nonsimple_faces, "LOWER_BOUND": r.lower_bound}
