"""Moving data between files and arrays: fast GeoPackage writing, OGR point reading (no QGIS),
and the PyQGIS side (destinations, sinks, mesh files)."""
