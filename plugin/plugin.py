"""The plugin object QGIS holds: it only registers and removes the Processing provider."""
from qgis.core import QgsApplication


class OptimalTinPlugin:
    """Adds the Optimal TIN provider to the Processing registry.

    qgis_process calls only :meth:`initProcessing`; the desktop calls only :meth:`initGui`, which
    therefore calls it too. The provider is kept as an attribute: the registry does not keep the
    Python object alive, and without a reference its algorithms vanish.
    """

    def __init__(self, iface):
        self.iface = iface
        self.provider = None

    def initProcessing(self):  # noqa: N802 (QGIS's name)
        if self.provider is not None:
            return
        from .provider import OptimalTinProvider
        self.provider = OptimalTinProvider()
        QgsApplication.processingRegistry().addProvider(self.provider)

    def initGui(self):  # noqa: N802
        self.initProcessing()

    def unload(self):
        if self.provider is not None:
            QgsApplication.processingRegistry().removeProvider(self.provider)
            self.provider = None
