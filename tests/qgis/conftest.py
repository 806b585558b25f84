"""QGIS test setup: one offscreen QgsApplication per test run, Processing, our provider.

The plugin is imported exactly as staged by ``make build`` (``<repo>/build/plugins/optimal_tin``);
``/usr/share/qgis/python/plugins`` provides ``processing``. See PLATFORM.md, "Tests with QGIS".
"""
import os
import sys

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

QGIS_DIR = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(QGIS_DIR))
BUILD_PLUGINS = os.environ.get("OPTIMAL_TIN_PLUGINS", os.path.join(REPO, "build", "plugins"))

for path in (QGIS_DIR, "/usr/share/qgis/python/plugins", BUILD_PLUGINS):
    if path in sys.path:
        sys.path.remove(path)
    sys.path.insert(0, path)

import pytest  # noqa: E402
from qgis.core import QgsApplication  # noqa: E402

_STATE = {}


def _start_qgis():
    if "app" not in _STATE:
        QgsApplication.setPrefixPath("/usr", True)
        app = QgsApplication([], False)
        app.initQgis()
        from processing.core.Processing import Processing
        Processing.initialize()
        from optimal_tin.provider import OptimalTinProvider
        provider = OptimalTinProvider()
        assert QgsApplication.processingRegistry().addProvider(provider)
        _STATE.update(app=app, provider=provider)
    return _STATE


@pytest.fixture(scope="session", autouse=True)
def qgis_app():
    """The running QgsApplication (started once; QGIS cannot be restarted in one process)."""
    return _start_qgis()["app"]


@pytest.fixture(scope="session")
def provider(qgis_app):
    return _STATE["provider"]
