#include <cmath>

#include "callbacks.hpp"
#include "optimaltin/delaunay.hpp"
#include "optimaltin/measures.hpp"
#include "optimaltin/radical_sum.hpp"

namespace {

void require_finite(const optimaltin::Point* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y))
      throw py::value_error("xy row " + std::to_string(i) + " is not finite: remove NaN/inf points");
}

// The array's data, once every index is a point of 0 .. n - 1 and it has `columns` columns.
const std::int32_t* checked_indices(const IndexArray& a, py::ssize_t columns, std::size_t n,
                                    const char* what) {
  if (a.ndim() != 2 || a.shape(1) != columns)
    throw py::value_error(std::string(what) + "s must have shape (m, " +
                          std::to_string(columns) + ")");
  const std::int32_t* v = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (v[i] < 0 || static_cast<std::size_t>(v[i]) >= n)
      throw py::value_error(std::string(what) + " vertex index out of range");
  return v;
}

const std::int32_t* checked_triangles(const IndexArray& triangles, std::size_t n) {
  return checked_indices(triangles, 3, n, "triangle");
}

}  // namespace

void bind_delaunay(py::module_& m) {
  static py::exception<optimaltin::Canceled> canceled(m, "Canceled");
  static py::exception<optimaltin::CollinearError> collinear(m, "CollinearError",
                                                             PyExc_ValueError);
  static py::exception<optimaltin::DuplicateError> duplicate(m, "DuplicateError",
                                                             PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const optimaltin::Canceled& e) {
      canceled(e.what());
    } catch (const optimaltin::CollinearError& e) {
      collinear(e.what());
    } catch (const optimaltin::DuplicateError& e) {
      duplicate(e.what());
    }
  });

  m.def(
      "delaunay",
      [](PointArray xy, py::object progress, py::object is_canceled) {
        const auto* points = as_points(xy, "xy");
        std::size_t n = static_cast<std::size_t>(xy.shape(0));
        require_finite(points, n);
        auto monitor = make_progress(progress, is_canceled);
        optimaltin::Triangulation tri;
        {
          py::gil_scoped_release release;
          tri = optimaltin::delaunay(points, n, monitor);
        }
        auto m3 = static_cast<py::ssize_t>(tri.size());
        return py::make_tuple(to_numpy(std::move(tri.triangles), {m3, 3}),
                              to_numpy(std::move(tri.halfedges), {3 * m3}));
      },
      py::arg("xy"), py::arg("progress") = py::none(), py::arg("is_canceled") = py::none(),
      "Delaunay triangulation: (triangles int32 (m, 3) ccw, halfedges int32 (3m,), -1 on the hull).");

  m.def(
      "triangle_orders",
      [](PointArray xy, IndexArray triangles, py::object progress, py::object is_canceled) {
        const auto* points = as_points(xy, "xy");
        std::size_t n = static_cast<std::size_t>(xy.shape(0));
        const std::int32_t* t = checked_triangles(triangles, n);
        std::size_t m3 = static_cast<std::size_t>(triangles.shape(0));
        auto monitor = make_progress(progress, is_canceled);
        std::vector<std::int32_t> order;
        {
          py::gil_scoped_release release;
          order = optimaltin::triangle_orders(points, n, t, m3, monitor);
        }
        return to_numpy(std::move(order), {static_cast<py::ssize_t>(m3)});
      },
      py::arg("xy"), py::arg("triangles"), py::arg("progress") = py::none(),
      py::arg("is_canceled") = py::none(),
      "Number of points strictly inside each triangle's circumcircle (-1: degenerate triangle).");

  m.def(
      "locally_delaunay",
      [](PointArray xy, IndexArray triangles, IndexArray halfedges) {
        const auto* points = as_points(xy, "xy");
        checked_triangles(triangles, static_cast<std::size_t>(xy.shape(0)));
        std::size_t m3 = static_cast<std::size_t>(triangles.shape(0));
        if (halfedges.size() != static_cast<py::ssize_t>(3 * m3))
          throw py::value_error("halfedges must have 3 entries per triangle");
        py::gil_scoped_release release;
        return optimaltin::locally_delaunay(points, triangles.data(), halfedges.data(), m3);
      },
      py::arg("xy"), py::arg("triangles"), py::arg("halfedges"),
      "True when no interior edge has its opposite apex strictly inside a circumcircle.");

  m.def(
      "triangle_shapes",
      [](PointArray xy, py::array_t<double, py::array::c_style | py::array::forcecast> z,
         IndexArray triangles) {
        const auto* points = as_points(xy, "xy");
        std::size_t n = static_cast<std::size_t>(xy.shape(0));
        if (z.ndim() != 1 || static_cast<std::size_t>(z.shape(0)) != n)
          throw py::value_error("z must have one value per point");
        const std::int32_t* t = checked_triangles(triangles, n);
        std::size_t m3 = static_cast<std::size_t>(triangles.shape(0));
        optimaltin::TriangleShapes s;
        {
          py::gil_scoped_release release;
          s = optimaltin::triangle_shapes(points, z.data(), t, m3);
        }
        auto len = static_cast<py::ssize_t>(m3);
        py::dict out;
        out["area"] = to_numpy(std::move(s.area), {len});
        out["slope_deg"] = to_numpy(std::move(s.slope_deg), {len});
        out["aspect_deg"] = to_numpy(std::move(s.aspect_deg), {len});
        out["min_angle_deg"] = to_numpy(std::move(s.min_angle_deg), {len});
        return out;
      },
      py::arg("xy"), py::arg("z"), py::arg("triangles"),
      "Per-triangle area, slope_deg, aspect_deg (-1: flat) and min_angle_deg.");

  m.def(
      "triangle_orientations",
      [](PointArray xy, IndexArray triangles) {
        const auto* points = as_points(xy, "xy");
        const std::int32_t* t = checked_triangles(triangles, static_cast<std::size_t>(xy.shape(0)));
        py::array_t<std::int8_t> out(triangles.shape(0));
        std::int8_t* o = out.mutable_data();
        {
          py::gil_scoped_release release;
          for (py::ssize_t i = 0; i < triangles.shape(0); ++i)
            o[i] = static_cast<std::int8_t>(
                optimaltin::orient(points[t[3 * i]], points[t[3 * i + 1]], points[t[3 * i + 2]]));
        }
        return out;
      },
      py::arg("xy"), py::arg("triangles"),
      "Exact orientation of each triangle: +1 counter-clockwise, -1 clockwise, 0 zero area.");

  m.def(
      "unique_edges",
      [](IndexArray triangles, IndexArray halfedges) {
        if (triangles.ndim() != 2 || triangles.shape(1) != 3 ||
            halfedges.size() != 3 * triangles.shape(0))
          throw py::value_error("triangles must be (m, 3) and halfedges (3m,)");
        std::vector<std::int32_t> edges;
        {
          py::gil_scoped_release release;
          edges = optimaltin::unique_edges(triangles.data(), halfedges.data(),
                                           static_cast<std::size_t>(triangles.shape(0)));
        }
        auto count = static_cast<py::ssize_t>(edges.size() / 2);
        return to_numpy(std::move(edges), {count, 2});
      },
      py::arg("triangles"), py::arg("halfedges"),
      "Undirected edges (E, 2) int32, a < b, one per edge, from a triangulation with half-edges.");

  m.def(
      "local_minima",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> z, IndexArray edges) {
        if (z.ndim() != 1) throw py::value_error("z must have shape (n,)");
        const auto n = static_cast<std::size_t>(z.shape(0));
        const std::int32_t* e = checked_indices(edges, 2, n, "edge");
        std::vector<std::uint8_t> minima;
        {
          py::gil_scoped_release release;
          minima = optimaltin::local_minima(z.data(), n, e,
                                            static_cast<std::size_t>(edges.shape(0)));
        }
        return to_numpy(std::move(minima), {static_cast<py::ssize_t>(n)});
      },
      py::arg("z"), py::arg("edges"),
      "1 for each vertex with an edge whose neighbours along the edges (E, 2) int32 are all\n"
      "higher in the (z, index) order, else 0 (uint8, one per value of z).");

  m.def(
      "edge_lengths",
      [](PointArray xy, IndexArray edges) {
        const auto* points = as_points(xy, "xy");
        const std::int32_t* e =
            checked_indices(edges, 2, static_cast<std::size_t>(xy.shape(0)), "edge");
        std::vector<double> lengths;
        {
          py::gil_scoped_release release;
          lengths = optimaltin::edge_lengths(points, e, static_cast<std::size_t>(edges.shape(0)));
        }
        auto count = static_cast<py::ssize_t>(lengths.size());
        return to_numpy(std::move(lengths), {count});
      },
      py::arg("xy"), py::arg("edges"),
      "Planimetric length (hypot) of each edge (E, 2) int32 of the points xy (n, 2).");

  m.def(
      "exact_sum",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> values) {
        const double* v = values.data();
        const auto count = static_cast<std::size_t>(values.size());
        py::gil_scoped_release release;
        return optimaltin::exact_sum(v, count);
      },
      py::arg("values"),
      "Sum of the values rounded once, as math.fsum; not finite when a value is not or a\n"
      "partial sum overflows (math.fsum raises there).");

  m.def(
      "compare_total_length",
      [](PointArray xy, IndexArray a, IndexArray b) {
        const auto* points = as_points(xy, "xy");
        const auto n = static_cast<std::size_t>(xy.shape(0));
        auto edges = [n](const IndexArray& array) {
          const std::int32_t* e = checked_indices(array, 2, n, "edge");
          std::vector<optimaltin::MwtEdge> out(static_cast<std::size_t>(array.shape(0)));
          for (std::size_t i = 0; i < out.size(); ++i) out[i] = {e[2 * i], e[2 * i + 1]};
          return out;
        };
        const std::vector<optimaltin::MwtEdge> ea = edges(a), eb = edges(b);
        py::gil_scoped_release release;
        return optimaltin::compare_total_length(points, ea, eb);
      },
      py::arg("xy"), py::arg("a"), py::arg("b"),
      "The exact sign (-1, 0, 1) of total length of edges a (E, 2) minus that of edges b, the\n"
      "lengths Euclidean over the double coordinates xy (exact arithmetic where needed).");

  m.def(
      "unique_edges_of_triangles",
      [](IndexArray triangles) {
        if (triangles.ndim() != 2 || triangles.shape(1) != 3)
          throw py::value_error("triangles must be (m, 3)");
        for (py::ssize_t i = 0; i < triangles.size(); ++i)
          if (triangles.data()[i] < 0) throw py::value_error("negative vertex id");
        std::vector<std::int32_t> edges;
        {
          py::gil_scoped_release release;
          edges = optimaltin::unique_edges_of_triangles(triangles.data(),
                                                        static_cast<std::size_t>(triangles.shape(0)));
        }
        auto count = static_cast<py::ssize_t>(edges.size() / 2);
        return to_numpy(std::move(edges), {count, 2});
      },
      py::arg("triangles"),
      "Undirected edges (E, 2) int32, a < b, one per distinct edge of any list of triangles, in "
      "the order of each edge's first side.");

  m.def(
      "convex_hull_mask",
      [](PointArray xy) {
        const auto* points = as_points(xy, "xy");
        std::size_t n = static_cast<std::size_t>(xy.shape(0));
        std::vector<std::uint8_t> mask;
        {
          py::gil_scoped_release release;
          mask = optimaltin::convex_hull_mask(points, n);
        }
        py::array_t<bool> out(static_cast<py::ssize_t>(n));
        std::copy(mask.begin(), mask.end(), out.mutable_data());
        return out;
      },
      py::arg("xy"), "Points on the convex hull boundary, including points inside hull edges.");
}
