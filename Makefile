# Optimal TIN — build, install into QGIS, demo, tests, benchmarks.
# Every target names /usr/bin/python3: the Python QGIS embeds on Debian 12.

PYTHON      := /usr/bin/python3
QGIS_PROCESS := /usr/bin/qgis_process.bin
BUILD       := build
STAGE       := $(BUILD)/plugins/optimal_tin
PROFILE_DIR ?= $(HOME)/.local/share/QGIS/QGIS3/profiles/default
PLUGINS_DIR := $(PROFILE_DIR)/python/plugins
JOBS        ?= 2
export QT_QPA_PLATFORM ?= offscreen

APT_PACKAGES := qgis python3-qgis qgis-providers python3-gdal gdal-bin python3-shapely \
	python3-numpy python3-scipy pybind11-dev python3-pybind11 libcgal-dev python3-pytest \
	python3-hypothesis cmake g++ make xvfb sqlite3 libsqlite3-dev libgtest-dev libgmp-dev \
	libmpfr-dev

.PHONY: all deps build stage install demo test test-native test-python bench bench-delaunay bench-io bench-orderk bench-polygon bench-mwt bench-stabbing clean

all: build

# Install missing Debian packages (needs root; does nothing when all are present).
deps:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
	  | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing: $$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	    --no-install-recommends $$missing; \
	fi

$(BUILD)/native/Makefile: native/CMakeLists.txt
	cmake -S native -B $(BUILD)/native -DCMAKE_BUILD_TYPE=Release \
	  -DPython_EXECUTABLE=$(PYTHON) -DPYBIND11_PYTHON_VERSION=3

# Build the native library, its tests and the Python module, then stage the plugin folder.
build: $(BUILD)/native/Makefile
	cmake --build $(BUILD)/native -j $(JOBS)
	$(MAKE) --no-print-directory stage

# The plugin folder as QGIS loads it: plugin/ + metadata.txt + resources/ + the native module.
stage:
	rm -rf $(STAGE) && mkdir -p $(STAGE)
	cp -r plugin/. $(STAGE)/
	cp metadata.txt LICENSE $(STAGE)/
	cp -r resources $(STAGE)/resources
	cp $(BUILD)/native/_native*.so $(STAGE)/core/
	cp $(BUILD)/native/_gpkg*.so $(STAGE)/io/
	find $(STAGE) -name __pycache__ -prune -exec rm -rf {} +

install: deps build
	rm -rf $(PLUGINS_DIR)/optimal_tin && mkdir -p $(PLUGINS_DIR)
	cp -r $(STAGE) $(PLUGINS_DIR)/optimal_tin
	@# `plugins enable` exits 1 when the plugin is already enabled: enable only when needed, then
	@# check that qgis_process really loads it ("* optimal_tin" = loaded with its provider).
	@$(QGIS_PROCESS) plugins 2>/dev/null | grep -qx '\* optimal_tin' \
	  || $(QGIS_PROCESS) plugins enable optimal_tin >/dev/null 2>&1 || true
	@$(QGIS_PROCESS) plugins 2>/dev/null | grep -qx '\* optimal_tin' \
	  || { echo "error: qgis_process does not load the optimal_tin plugin" >&2; exit 1; }
	@echo "installed and enabled in $(PLUGINS_DIR)/optimal_tin"

demo: install
	mkdir -p out && rm -f out/demo.gpkg
	$(QGIS_PROCESS) run optimaltin:orderktin --json \
	  --INPUT=resources/sample/delft_ahn_flat_urban.gpkg --K=3 --OBJECTIVE=0 \
	  "--OUTPUT=ogr:dbname='out/demo.gpkg' table=\"triangles\" (geom)" \
	  "--OUTPUT_EDGES=ogr:dbname='out/demo.gpkg' table=\"edges\" (geom)" \
	  "--OUTPUT_VERTICES=ogr:dbname='out/demo.gpkg' table=\"vertices\" (geom)" \
	  > out/demo.json
	$(PYTHON) -c "import json; r = json.load(open('out/demo.json'))['results']; \
	  [print(f'{k:24} {v}') for k, v in sorted(r.items())]"
	@echo "wrote out/demo.gpkg (layers triangles, edges, vertices): the order-3 TIN with the fewest local minima"

test: deps build test-native test-python

test-native:
	cd $(BUILD)/native && ctest --output-on-failure

test-python:
	$(PYTHON) -m pytest -q tests

bench: bench-delaunay bench-io bench-orderk bench-polygon bench-mwt bench-stabbing

bench-delaunay: deps build
	$(PYTHON) tests/benchmarks/bench_delaunay.py

bench-io: deps build
	$(PYTHON) tests/benchmarks/bench_io.py

bench-orderk: deps build
	$(PYTHON) tests/benchmarks/bench_orderk.py

bench-polygon: deps build
	$(PYTHON) tests/benchmarks/bench_polygon.py

bench-mwt: deps build
	$(PYTHON) tests/benchmarks/bench_mwt.py

bench-stabbing: deps build
	$(PYTHON) tests/benchmarks/bench_stabbing.py

clean:
	rm -rf $(BUILD) out
