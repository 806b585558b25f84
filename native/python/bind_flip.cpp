// Flip heuristic for fewer local minima (optimaltin/flip_heuristic.hpp).
#include <cmath>
#include <vector>

#include "callbacks.hpp"
#include "optimaltin/flip_heuristic.hpp"

void bind_flip(py::module_& m) {
  m.def(
      "flip_minima_heuristic",
      [](PointArray xy, IndexArray rank, IndexArray triangles, IndexArray halfedges, int k,
         bool hull_minima, py::object progress, py::object is_canceled, bool two_flips,
         py::object seeds, bool check_dt) {
        const auto* points = as_points(xy, "xy");
        std::size_t n = static_cast<std::size_t>(xy.shape(0));
        for (std::size_t i = 0; i < n; ++i)
          if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
            throw py::value_error("xy row " + std::to_string(i) + " is not finite");
        if (rank.ndim() != 1 || static_cast<std::size_t>(rank.shape(0)) != n)
          throw py::value_error("rank must have shape (n,)");
        if (triangles.ndim() != 2 || triangles.shape(1) != 3)
          throw py::value_error("triangles must have shape (m, 3)");
        if (halfedges.ndim() != 1 || halfedges.shape(0) != 3 * triangles.shape(0))
          throw py::value_error("halfedges must have shape (3m,)");
        // The core checks the rest (indices, twins, Delaunay, rank permutation): ValueError.
        // check_dt=False: triangles/halfedges are this module's own Delaunay output, unchanged.
        optimaltin::Triangulation dt;
        dt.triangles.assign(triangles.data(), triangles.data() + triangles.size());
        dt.halfedges.assign(halfedges.data(), halfedges.data() + halfedges.size());
        std::vector<std::int32_t> seed_list;
        if (!seeds.is_none()) {
          auto array = seeds.cast<IndexArray>();
          if (array.ndim() != 1) throw py::value_error("seeds must have shape (s,)");
          seed_list.assign(array.data(), array.data() + array.size());
        }
        auto monitor = make_progress(progress, is_canceled);
        optimaltin::Triangulation out;
        {
          py::gil_scoped_release release;
          out = optimaltin::flip_minima_heuristic(points, rank.data(), n, dt, k, hull_minima,
                                                  monitor, two_flips,
                                                  seeds.is_none() ? nullptr : &seed_list,
                                                  check_dt);
        }
        auto m3 = static_cast<py::ssize_t>(out.size());
        return py::make_tuple(to_numpy(std::move(out.triangles), {m3, 3}),
                              to_numpy(std::move(out.halfedges), {3 * m3}));
      },
      py::arg("xy"), py::arg("rank"), py::arg("triangles"), py::arg("halfedges"), py::arg("k"),
      py::arg("hull_minima"), py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(), py::arg("two_flips") = true,
      py::arg("seeds") = py::none(), py::arg("check_dt") = true,
      "Flip heuristic (de Kok et al.): fewer local minima, keeping an order-k triangulation.\n"
      "rank: int32 (n,) position of each point in (z, index) order; triangles/halfedges: the\n"
      "Delaunay triangulation; seeds: int32 (s,) the minima to work on (all when None);\n"
      "check_dt=False skips checking that triangles/halfedges are a Delaunay triangulation\n"
      "(only for this module's own output, unchanged).\nReturns (triangles int32 (m, 3) ccw, halfedges int32 (3m,)).");
}
