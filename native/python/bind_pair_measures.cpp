// Binding of the exact measures of edge-adjacent triangle pairs (pair_objectives.hpp), for the
// integer program of the pair objectives where the dynamic program does not apply.
#include "callbacks.hpp"
#include "optimaltin/pair_objectives.hpp"

void bind_pair_measures(py::module_& m) {
  m.def(
      "convex_edges",
      [](PointArray xy, py::array_t<double, py::array::c_style | py::array::forcecast> z,
         IndexArray quads) {
        const auto* p = as_points(xy, "xy");
        auto n = xy.shape(0);
        if (z.ndim() != 1 || z.shape(0) != n) throw py::value_error("z must have one entry per point");
        if (quads.ndim() != 2 || quads.shape(1) != 4) throw py::value_error("quads must have shape (q, 4)");
        const std::int32_t* q = quads.data();
        for (py::ssize_t i = 0; i < 4 * quads.shape(0); ++i)
          if (q[i] < 0 || q[i] >= n) throw py::value_error("vertex id out of range");
        std::vector<std::uint8_t> out(static_cast<std::size_t>(quads.shape(0)));
        {
          py::gil_scoped_release release;
          for (std::size_t i = 0; i < out.size(); ++i)
            out[i] = optimaltin::convex_edge(p, z.data(), q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
        }
        return to_numpy(std::move(out), {quads.shape(0)});
      },
      py::arg("xy"), py::arg("z"), py::arg("quads"),
      "For each row (x, y, w, a): is the edge x-y between the counter-clockwise triangle (x, y, w) "
      "and (y, x, a) convex, i.e. a strictly above the plane through x, y, w? Exact.");
  m.def(
      "area_ratio_ranks",
      [](PointArray xy, IndexArray triangles, IndexArray pairs) {
        const auto* p = as_points(xy, "xy");
        if (triangles.ndim() != 2 || triangles.shape(1) != 3)
          throw py::value_error("triangles must have shape (m, 3)");
        if (pairs.ndim() != 2 || pairs.shape(1) != 2) throw py::value_error("pairs must have shape (q, 2)");
        for (py::ssize_t i = 0; i < 3 * triangles.shape(0); ++i)
          if (triangles.data()[i] < 0 || triangles.data()[i] >= xy.shape(0))
            throw py::value_error("vertex id out of range");
        std::vector<std::pair<std::int32_t, std::int32_t>> list(static_cast<std::size_t>(pairs.shape(0)));
        for (std::size_t i = 0; i < list.size(); ++i) {
          list[i] = {pairs.data()[2 * i], pairs.data()[2 * i + 1]};
          for (std::int32_t t : {list[i].first, list[i].second})
            if (t < 0 || t >= triangles.shape(0)) throw py::value_error("triangle id out of range");
        }
        std::vector<double> ratios;
        std::vector<std::int32_t> ranks;
        {
          py::gil_scoped_release release;
          ranks = optimaltin::area_ratio_ranks(p, triangles.data(),
                                               static_cast<std::size_t>(triangles.shape(0)), list, &ratios);
        }
        py::ssize_t q = pairs.shape(0);
        return py::make_tuple(to_numpy(std::move(ranks), {q}), to_numpy(std::move(ratios), {q}));
      },
      py::arg("xy"), py::arg("triangles"), py::arg("pairs"),
      "Dense exact ranks of max(A, A') / min(A, A') over pairs of the triangles (equal ratio, "
      "equal rank), and the ratios in floating point. Returns (ranks, ratios).");
}
