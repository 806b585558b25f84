"""The Processing provider ``optimaltin``: an explicit list of algorithms."""
import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtGui import QIcon

from .algorithms import ALGORITHMS

ICON = os.path.join(os.path.dirname(__file__), "resources", "icon.svg")


class OptimalTinProvider(QgsProcessingProvider):
    """Provider of the Optimal TIN algorithms.

    The algorithms load even when the native module does not import (not built, or built for
    another Python): their ``canExecute()`` then explains how to rebuild instead of the provider
    failing to load.
    """

    def id(self):
        return "optimaltin"

    def name(self):
        return "Optimal TIN"

    def longName(self):  # noqa: N802 (QGIS's name)
        from .algorithms.common import plugin_version
        return f"Optimal TIN {plugin_version()}"

    def versionInfo(self):  # noqa: N802
        from .algorithms.common import plugin_version
        return plugin_version()

    def icon(self):
        return QIcon(ICON)

    def svgIconPath(self):  # noqa: N802
        return ICON

    def loadAlgorithms(self):  # noqa: N802
        for algorithm_class in ALGORITHMS:
            self.addAlgorithm(algorithm_class())
