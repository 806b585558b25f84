"""Test setup: import the staged plugin (``make build``) as ``optimal_tin``.

``<repo>/build/plugins`` goes first on ``sys.path`` so that ``from optimal_tin import core`` loads
the plugin exactly as staged, including the native module. ``tests/`` itself is put on the path
for the helper modules ``oracle`` and ``strategies``. Nothing here needs QGIS.
"""
import os
import sys

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(TESTS_DIR)
BUILD_PLUGINS = os.path.join(REPO, "build", "plugins")

for path in (TESTS_DIR, BUILD_PLUGINS):
    if path in sys.path:
        sys.path.remove(path)
    sys.path.insert(0, path)
