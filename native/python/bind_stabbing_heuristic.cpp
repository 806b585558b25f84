// Stabbing number heuristics: the flip heuristic (optimaltin/stabbing_flip.hpp) and the BER-style
// greedy construction (optimaltin/stabbing_greedy.hpp).
#include <cmath>

#include "callbacks.hpp"
#include "optimaltin/stabbing_flip.hpp"
#include "optimaltin/stabbing_greedy.hpp"
#include "optimaltin/stabs.hpp"

namespace {

std::size_t finite_points(const PointArray& xy, const optimaltin::Point*& points) {
  points = as_points(xy, "xy");
  std::size_t n = static_cast<std::size_t>(xy.shape(0));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
      throw py::value_error("xy row " + std::to_string(i) + " is not finite");
  return n;
}

// Shapes only; the core checks indices and twins (ValueError through std::invalid_argument).
optimaltin::Triangulation mesh(const IndexArray& triangles, const IndexArray& halfedges,
                               const std::string& name) {
  if (triangles.ndim() != 2 || triangles.shape(1) != 3)
    throw py::value_error(name + "triangles must have shape (m, 3)");
  if (halfedges.ndim() != 1 || halfedges.shape(0) != 3 * triangles.shape(0))
    throw py::value_error(name + "halfedges must have shape (3m,)");
  optimaltin::Triangulation t;
  t.triangles.assign(triangles.data(), triangles.data() + triangles.size());
  t.halfedges.assign(halfedges.data(), halfedges.data() + halfedges.size());
  return t;
}

py::tuple to_python(optimaltin::Triangulation&& out) {
  auto m3 = static_cast<py::ssize_t>(out.size());
  return py::make_tuple(to_numpy(std::move(out.triangles), {m3, 3}),
                        to_numpy(std::move(out.halfedges), {3 * m3}));
}

}  // namespace

void bind_stabbing_heuristic(py::module_& m) {
  m.def(
      "stabbing_flip",
      [](PointArray xy, IndexArray triangles, IndexArray halfedges, int k, py::object dt_triangles,
         py::object dt_halfedges, py::object progress, py::object is_canceled) {
        const optimaltin::Point* points;
        std::size_t n = finite_points(xy, points);
        optimaltin::Triangulation start = mesh(triangles, halfedges, "");
        optimaltin::Triangulation dt;
        bool have_dt = !dt_triangles.is_none() || !dt_halfedges.is_none();
        if (have_dt) {
          if (dt_triangles.is_none() || dt_halfedges.is_none())
            throw py::value_error("dt_triangles and dt_halfedges go together");
          dt = mesh(dt_triangles.cast<IndexArray>(), dt_halfedges.cast<IndexArray>(), "dt_");
        }
        if (k >= 0 && !have_dt) throw py::value_error("k >= 0 needs dt_triangles, dt_halfedges");
        auto monitor = make_progress(progress, is_canceled);
        optimaltin::Triangulation out;
        {
          py::gil_scoped_release release;
          out = optimaltin::stabbing_flip(points, n, start, k, have_dt ? &dt : nullptr, monitor);
        }
        return to_python(std::move(out));
      },
      py::arg("xy"), py::arg("triangles"), py::arg("halfedges"), py::arg("k") = -1,
      py::arg("dt_triangles") = py::none(), py::arg("dt_halfedges") = py::none(),
      py::arg("progress") = py::none(), py::arg("is_canceled") = py::none(),
      "Flip heuristic (Alvarez, Fekete & Schmidt §4.2) lowering the stabbing number of a\n"
      "triangulation of all points (triangles int32 (m, 3) ccw, halfedges int32 (3m,)). k >= 0\n"
      "keeps every new triangle of order <= k and needs the Delaunay triangulation\n"
      "(dt_triangles, dt_halfedges); k = -1: unrestricted. Returns (triangles, halfedges).");

  m.def(
      "stabbing_greedy",
      [](PointArray xy, IndexArray candidate_edges, IndexArray base_vertical,
         IndexArray base_horizontal, py::object progress, py::object is_canceled) {
        const optimaltin::Point* points;
        std::size_t n = finite_points(xy, points);
        if (candidate_edges.ndim() != 2 || candidate_edges.shape(1) != 2)
          throw py::value_error("candidate_edges must have shape (m, 2)");
        auto m = static_cast<std::size_t>(candidate_edges.shape(0));
        // The stab counts fix the lengths of the bound arrays.
        std::size_t stabs[2];
        for (int a = 0; a < 2; ++a) stabs[a] = optimaltin::stab_axis(points, n, a).stabs();
        if (base_vertical.ndim() != 1 || static_cast<std::size_t>(base_vertical.shape(0)) != stabs[0])
          throw py::value_error("base_vertical must have shape (" + std::to_string(stabs[0]) +
                                ",): one bound per vertical stab");
        if (base_horizontal.ndim() != 1 ||
            static_cast<std::size_t>(base_horizontal.shape(0)) != stabs[1])
          throw py::value_error("base_horizontal must have shape (" + std::to_string(stabs[1]) +
                                ",): one bound per horizontal stab");
        auto monitor = make_progress(progress, is_canceled);
        optimaltin::Triangulation out;
        {
          py::gil_scoped_release release;
          out = optimaltin::stabbing_greedy(points, n, candidate_edges.data(), m,
                                            base_vertical.data(), base_horizontal.data(), monitor);
        }
        return to_python(std::move(out));
      },
      py::arg("xy"), py::arg("candidate_edges"), py::arg("base_vertical"),
      py::arg("base_horizontal"), py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(),
      "BER-style greedy (Alvarez, Fekete & Schmidt §4.1): inserts non-crossing candidate edges\n"
      "(int32 (m, 2)) by lowest resulting stab lower bound, where base_vertical /\n"
      "base_horizontal (int32, one per stab of the x / y axis) are caller bounds in 0..3n, then\n"
      "completes them by a constrained Delaunay triangulation. Returns (triangles, halfedges).");
}
