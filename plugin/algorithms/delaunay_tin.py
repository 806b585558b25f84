"""optimaltin:delaunaytin — the Delaunay TIN of elevation points (the baseline, fast)."""
from .common import HELP_DEFINITIONS, HELP_OUTPUTS, HELP_POINT_INPUT, PointTinAlgorithm, callbacks, core

HELP = f"""
<p>Builds the <b>Delaunay TIN</b> of elevation points: every triangle's circumcircle is empty of
input points (order 0). It is the baseline the optimizing algorithms start from, and fast: the
native core triangulates a million points in one to two seconds, with progress and cancel.</p>
<p><b>Exactness and degeneracies</b>: orientation and in-circle decisions are exact on the coordinates
as read (no epsilon), so gridded LiDAR, cocircular and collinear points and large projected
coordinates (UTM, 1e6-1e7 m) are handled: the result is the same as for the points shifted to the
origin. Where four or more points are cocircular several Delaunay triangulations exist; the tie is
resolved deterministically (a symbolic perturbation), so the result does not depend on the order
of the points. Every point on the convex hull is a vertex; no triangle is degenerate. All points
on one line, fewer than 3 points, NaN/infinite coordinates or z, and (with DUPLICATES = 0)
duplicate x,y are refused with a message saying what to do.</p>
{HELP_POINT_INPUT}
{HELP_OUTPUTS}
<p>OPTIMAL is always true here: the Delaunay TIN is exactly what was asked for.</p>
{HELP_DEFINITIONS}
"""


class DelaunayTinAlgorithm(PointTinAlgorithm):
    """Delaunay TIN: the common point parameters and outputs around ``core.delaunay``."""

    ALGORITHM_ID = "delaunaytin"
    DISPLAY_NAME = "Delaunay TIN"
    HELP = HELP

    def triangulate(self, points, parameters, context, feedback):
        return core.delaunay(points, **callbacks(feedback))
