// The Python module optimal_tin.core._native: one bind_<family>() per family of functions.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_delaunay(py::module_& m);
void bind_flip(py::module_& m);
void bind_mwt(py::module_& m);
void bind_orderk(py::module_& m);
void bind_pair_measures(py::module_& m);
void bind_polygon(py::module_& m);
void bind_stabbing_bounds(py::module_& m);
void bind_stabbing_heuristic(py::module_& m);

PYBIND11_MODULE(_native, m) {
  m.doc() = "Native core of Optimal TIN (exact predicates, triangulations). "
            "Use the optimal_tin.core façade rather than this module directly.";
  bind_delaunay(m);
  bind_flip(m);
  bind_mwt(m);
  bind_orderk(m);
  bind_pair_measures(m);
  bind_polygon(m);
  bind_stabbing_bounds(m);
  bind_stabbing_heuristic(m);
}
