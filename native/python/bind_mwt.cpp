// Binding of the minimum-weight triangulation pipeline (mwt.hpp): the triangles of every face the
// native stages closed, the faces left for the integer program, and the stage figures.
#include <cmath>

#include "callbacks.hpp"
#include "optimaltin/mwt.hpp"

namespace {

template <std::size_t K>
py::array_t<std::int32_t> rows(const std::vector<std::array<std::int32_t, K>>& v) {
  std::vector<std::int32_t> flat;
  flat.reserve(K * v.size());
  for (const auto& r : v) flat.insert(flat.end(), r.begin(), r.end());
  return to_numpy(std::move(flat), {static_cast<py::ssize_t>(v.size()), K});
}

py::dict stats_dict(const optimaltin::MwtStats& s) {
  py::dict d;
  d["diamond_edges"] = s.diamond_edges;
  d["lmt_possible"] = s.lmt_possible;
  d["lmt_certain"] = s.lmt_certain;
  d["possible_edges"] = s.possible_edges;
  d["certain_edges"] = s.certain_edges;
  d["faces"] = s.faces;
  d["simple_faces"] = s.simple_faces;
  d["nonsimple_faces"] = s.nonsimple_faces;
  d["max_face_corners"] = s.max_face_corners;
  d["simple_polygons"] = s.simple_polygons;
  d["dp_runs"] = s.dp_runs;
  d["exact_decisions"] = s.exact_decisions;
  d["all_decided"] = true;  // every DP comparison is settled exactly (radical_sum.hpp)
  d["diamond_neighbours_mean"] = s.diamond_neighbours_mean;
  d["diamond_neighbours_max"] = s.diamond_neighbours_max;
  d["diamond_full_dead"] = s.diamond_full_dead;
  d["t_sort"] = s.t_sort;
  d["t_diamond"] = s.t_diamond;
  d["t_halfedges"] = s.t_halfedges;
  d["t_lmt"] = s.t_lmt;
  d["t_lmt_plus"] = s.t_lmt_plus;
  d["lmt_plus_ran"] = s.lmt_plus_ran;
  d["t_certain"] = s.t_certain;
  d["t_faces"] = s.t_faces;
  return d;
}

}  // namespace

void bind_mwt(py::module_& m) {
  m.def(
      "mwt",
      [](PointArray xy, bool lmt_plus, bool lmt_plus_always, int threads,
         std::size_t max_face_runs, py::object progress, py::object is_canceled) {
        const auto* points = as_points(xy, "xy");
        auto n = static_cast<std::size_t>(xy.shape(0));
        for (std::size_t i = 0; i < n; ++i)
          if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
            throw py::value_error("xy row " + std::to_string(i) + " is not finite");
        if (threads < 0) throw py::value_error("threads must be >= 0");
        auto monitor = make_progress(progress, is_canceled);
        using optimaltin::LmtPlus;
        const LmtPlus plus = !lmt_plus          ? LmtPlus::kNever
                             : lmt_plus_always ? LmtPlus::kAlways
                                               : LmtPlus::kIfNonsimpleFaces;
        optimaltin::MwtResult result;
        {
          py::gil_scoped_release release;
          result = optimaltin::minimum_weight_triangulation(
              points, n, {plus, threads, max_face_runs}, monitor);
        }
        py::dict out;
        out["triangles"] = rows(result.triangles);
        py::list faces;
        for (const auto& f : result.open_faces) {
          py::dict face;
          face["fixed_sides"] = rows(f.sides);
          face["triangles"] = rows(f.triangles);
          faces.append(face);
        }
        out["open_faces"] = faces;
        out["stats"] = stats_dict(result.stats);
        return out;
      },
      py::arg("xy"), py::arg("lmt_plus") = true, py::arg("lmt_plus_always") = false,
      py::arg("threads") = 0,
      py::arg("max_face_runs") = 5000,
      py::arg("progress") = py::none(), py::arg("is_canceled") = py::none(),
      "Minimum-weight triangulation: triangles of the faces closed natively (CCW, input ids), "
      "the faces left for an integer program (directed sides, candidate triangles) and the "
      "stage figures.");
}
