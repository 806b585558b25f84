"""Optimal TIN: a QGIS plugin (Processing provider ``optimaltin``) over a native triangulation core.

The package imports without QGIS, so that ``from optimal_tin import core`` works in plain Python;
QGIS is imported only when QGIS loads the plugin through :func:`classFactory`.
"""


def classFactory(iface):  # noqa: N802 (QGIS's name)
    """Entry point QGIS calls (``iface`` is None under qgis_process)."""
    from .plugin import OptimalTinPlugin
    return OptimalTinPlugin(iface)
