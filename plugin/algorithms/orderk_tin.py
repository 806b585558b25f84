"""optimaltin:orderktin — the provably optimal order-k Delaunay TIN (fewest pits or shortest)."""
from qgis.core import (QgsProcessingOutputBoolean, QgsProcessingOutputNumber,
                       QgsProcessingParameterBoolean, QgsProcessingParameterEnum,
                       QgsProcessingParameterNumber)

from .common import HELP_DEFINITIONS, HELP_OUTPUTS, HELP_POINT_INPUT, PointTinAlgorithm, callbacks, core

K = "K"
OBJECTIVE = "OBJECTIVE"
HULL_MINIMA = "HULL_MINIMA"
TIME_LIMIT = "TIME_LIMIT"

OBJECTIVE_OPTIONS = ("Fewest local minima", "Least total edge length", "Largest smallest angle",
                     "Smallest largest triangle area", "Shortest longest edge",
                     "Most convex edges", "Smallest largest area ratio of adjacent triangles",
                     "Smallest largest vertex degree")

#: What the value of each objective measures (for the log).
OBJECTIVE_VALUE_NAMES = ("Local minima", "Total edge length", "Smallest angle (degrees)",
                         "Largest triangle area", "Longest edge", "Convex edges",
                         "Largest area ratio of adjacent triangles", "Largest vertex degree")

EXTRA_OUTPUTS = (
    ("DELAUNAY_LOCAL_MINIMA", "Local minima of the Delaunay TIN (same hull rule as the objective)",
     QgsProcessingOutputNumber),
    ("NUM_POLYGONS", "Polygons bounded by fixed edges", QgsProcessingOutputNumber),
    ("MAX_POLYGON_TRIANGLES", "Largest polygon, in Delaunay triangles", QgsProcessingOutputNumber),
    ("EXACT_FALLBACK_FACES", "Faces beyond the dynamic programs (integer program stage)",
     QgsProcessingOutputNumber),
)

HELP = f"""
<p>Builds the <b>optimal order-k Delaunay TIN</b>: among all triangulations whose triangles have at
most K points inside their circumcircles (well-shaped, close to Delaunay), the one with the
<b>fewest local minima</b> (spurious pits that break flow routing; no height is changed) or the
<b>least total edge length</b>, and proves it optimal (Silveira &amp; van Kreveld, "Optimal higher
order Delaunay triangulations of polygons").</p>
<p>How: the order-k triangles are enumerated exactly; edges that every order-k TIN must contain
(fixed edges) cut the area into small polygons; each is solved by dynamic programming, and the few
that hold loose points inside (or whose pits interact) by an exact integer program (HiGHS). On
random points with K &le; 3 the polygons have a few triangles each; with larger K they grow and
the run slows down.</p>
<h3>Parameters</h3>
<p><b>K</b> (default 2): the largest order allowed. 0 gives a Delaunay TIN (where points are
cocircular, the Delaunay TIN best for the objective); 1-5 is the useful range for terrain.<br>
<b>OBJECTIVE</b>: 0 = fewest local minima (default), 1 = least total edge length; the
bottleneck measures 2 = largest smallest angle (best-shaped triangles), 3 = smallest largest
triangle area, 4 = shortest longest edge (each decided on exact comparisons of the measures);
and three measures that couple the polygons, solved by one exact integer program over all the
order-k triangles (practical up to a few thousand points; for K = 1 the first and last are
already NP-hard): 5 = most convex edges (interior edges where the surface bends up: the far
vertex of one triangle strictly above the other's plane), 6 = smallest largest ratio of the
areas of two triangles sharing an edge, 7 = smallest largest vertex degree.<br>
<b>HULL_MINIMA</b> (default false): also count convex-hull vertices as local minima in the
objective (LOCAL_MINIMA never counts them; LOCAL_MINIMA_WITH_HULL does).<br>
<b>TIME_LIMIT</b> (seconds, default 600): the budget for the integer programs together. A face not
solved to proven optimality in time keeps the best solution found (or, for fewest minima, the
triangles of a flip heuristic; for length, its Delaunay triangles), OPTIMAL is then false and the log
names the face.</p>
<p><b>Exact grids</b> (every cell cocircular) are the hard case: from K = 4 or 5 nearly every
Delaunay edge can be crossed and the whole grid becomes one face, too large for the integer program
(Meuse 5 m grid: 3.4 million order-k triangles) or too hard for it within TIME_LIMIT (Maungawhau:
61 336); it keeps the flip heuristic's triangles and OPTIMAL is false. On grids most of the gain
comes at K = 0 to 3 anyway (choosing each cell's diagonal is free).</p>
{HELP_POINT_INPUT}
{HELP_OUTPUTS}
<p>Also: DELAUNAY_LOCAL_MINIMA (the Delaunay TIN's count under the objective's hull rule, for
comparison), NUM_POLYGONS, MAX_POLYGON_TRIANGLES and EXACT_FALLBACK_FACES. OPTIMAL is true only
when every polygon was solved to proven optimality.</p>
{HELP_DEFINITIONS}
"""


def add_order_k_parameters(algorithm, hull_label, time_label):
    """K, OBJECTIVE, HULL_MINIMA and TIME_LIMIT (shared with polygontin)."""
    algorithm.addParameter(QgsProcessingParameterNumber(
        K, "Order K (points allowed inside a triangle's circumcircle)",
        QgsProcessingParameterNumber.Integer, defaultValue=2, minValue=0))
    algorithm.addParameter(QgsProcessingParameterEnum(
        OBJECTIVE, "Objective", options=list(OBJECTIVE_OPTIONS), defaultValue=0))
    algorithm.addParameter(QgsProcessingParameterBoolean(HULL_MINIMA, hull_label,
                                                         defaultValue=False))
    algorithm.addParameter(QgsProcessingParameterNumber(
        TIME_LIMIT, time_label, QgsProcessingParameterNumber.Double, defaultValue=600.0,
        minValue=0.001))


class OrderKTinAlgorithm(PointTinAlgorithm):
    """Optimal order-k TIN: the common point parameters and outputs around ``core.orderk``."""

    ALGORITHM_ID = "orderktin"
    DISPLAY_NAME = "Optimal order-k TIN"
    HELP = HELP

    def initExtraParameters(self):  # noqa: N802
        add_order_k_parameters(self, "Count convex hull vertices as local minima",
                               "Time limit for the exact fallback (seconds)")

    def initExtraOutputs(self):  # noqa: N802
        for name, description, cls in EXTRA_OUTPUTS:
            self.addOutput(cls(name, description))

    def triangulate(self, points, parameters, context, feedback):
        k = self.parameterAsInt(parameters, K, context)
        objective = self.parameterAsEnum(parameters, OBJECTIVE, context)
        hull = self.parameterAsBoolean(parameters, HULL_MINIMA, context)
        limit = self.parameterAsDouble(parameters, TIME_LIMIT, context)
        feedback.pushInfo(f"K = {k}, objective: {OBJECTIVE_OPTIONS[objective].lower()}"
                          f"{', hull vertices counted' if hull else ''}")
        tin = core.orderk(points, k=k, objective=objective, hull_minima=hull, time_limit=limit,
                          log=feedback.pushInfo, **callbacks(feedback))
        r = tin.report
        feedback.pushInfo(
            f"{r.num_polygons} polygons (largest {r.max_polygon_triangles} Delaunay triangles), "
            f"{r.exact_fallback_faces} solved by the integer program; {r.seconds:.1f} s")
        if objective in (core.OBJECTIVE_MINIMA, core.OBJECTIVE_CONVEX_EDGES,
                         core.OBJECTIVE_MAX_DEGREE):
            feedback.pushInfo(f"{OBJECTIVE_VALUE_NAMES[objective]}: {int(r.value)} (Delaunay TIN: "
                              f"{int(r.delaunay_value)})")
        else:
            feedback.pushInfo(f"{OBJECTIVE_VALUE_NAMES[objective]}: {r.value:.6f} (Delaunay TIN: "
                              f"{r.delaunay_value:.6f})")
        for face in r.faces:
            if not face["optimal"]:
                feedback.reportError(f"Not proven optimal: face of regions {face['regions'][:5]} "
                                     f"({face['delaunay_triangles']} Delaunay triangles): "
                                     f"{face['message']}", fatalError=False)
        return tin

    def extraResults(self, tin):  # noqa: N802
        r = tin.report
        return {"DELAUNAY_LOCAL_MINIMA": r.delaunay_local_minima,
                "NUM_POLYGONS": r.num_polygons,
                "MAX_POLYGON_TRIANGLES": r.max_polygon_triangles,
                "EXACT_FALLBACK_FACES": r.exact_fallback_faces}
