// Stabbing number: bridge lower bound (optimaltin/stabbing_bounds.hpp) and the empty triangles
// (optimaltin/empty_triangles.hpp).
#include <cmath>

#include "callbacks.hpp"
#include "optimaltin/empty_triangles.hpp"
#include "optimaltin/stabbing_bounds.hpp"

namespace {

// The points of an (n, 2) array, finite; ValueError otherwise.
const optimaltin::Point* finite_points(const PointArray& xy, std::size_t& n) {
  const auto* points = as_points(xy, "xy");
  n = static_cast<std::size_t>(xy.shape(0));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
      throw py::value_error("xy row " + std::to_string(i) +
                            " is not finite: remove NaN/inf points");
  return points;
}

}  // namespace

void bind_stabbing_bounds(py::module_& m) {
  // CollinearError and DuplicateError are ValueErrors (translated in bind_delaunay).
  m.def(
      "bridge_bounds",
      [](PointArray xy) {
        std::size_t n;
        const auto* points = finite_points(xy, n);
        optimaltin::StabBounds b;
        {
          py::gil_scoped_release release;
          b = optimaltin::bridge_bounds(points, n);
        }
        auto nv = static_cast<py::ssize_t>(b.vertical.size());
        auto nh = static_cast<py::ssize_t>(b.horizontal.size());
        return py::make_tuple(to_numpy(std::move(b.vertical), {nv}),
                              to_numpy(std::move(b.horizontal), {nh}));
      },
      py::arg("xy"),
      "Bridge lower bound (Alvarez, Fekete & Schmidt) on the number of edges any triangulation\n"
      "of xy has crossing each stab. Returns (vertical int32 (gaps in x,), horizontal int32\n"
      "(gaps in y,)), entry g for the stab between the g-th and (g+1)-th distinct coordinate.\n"
      "CollinearError (ValueError) for fewer than 3 or collinear points, DuplicateError for\n"
      "equal points.");

  m.def(
      "empty_triangles",
      [](PointArray xy, py::object progress, py::object is_canceled) {
        std::size_t n;
        const auto* points = finite_points(xy, n);
        auto monitor = make_progress(progress, is_canceled);
        std::vector<std::int32_t> t;
        {
          py::gil_scoped_release release;
          t = optimaltin::empty_triangles(points, n, monitor);
        }
        auto m3 = static_cast<py::ssize_t>(t.size() / 3);
        return to_numpy(std::move(t), {m3, 3});
      },
      py::arg("xy"), py::arg("progress") = py::none(), py::arg("is_canceled") = py::none(),
      "Every empty triangle of xy (three points, non-degenerate, no other point in the closed\n"
      "triangle): int32 (m, 3), counter-clockwise. O(n^3) worst case. DuplicateError\n"
      "(ValueError) for equal points.");
}
