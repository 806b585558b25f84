// The exact minimum-weight triangulation pipeline (Haas, SoCG 2018), stage by stage:
//   Hilbert order -> diamond filter (mwt_diamond) -> half-edge array (mwt_halfedges)
//   -> LMT-skeleton and certain edges (mwt_lmt) -> faces by dynamic programming (mwt_faces).
// The faces the dynamic programs cannot close are returned as integer programs over their empty
// triangles (solved by the caller, plugin/core/mwt.py).
// Preconditions: finite coordinates; otherwise DuplicateError (two equal points) or
// CollinearError (fewer than 3 points, or all collinear).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/mwt_lmt.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

struct MwtOptions {
  // The improved LMT-skeleton after the plain one (see LmtPlus): the same result either way.
  LmtPlus lmt_plus = LmtPlus::kIfNonsimpleFaces;
  int threads = 0;  // threads for the diamond filter and the LMT loop; 0 = all cores
  // Dynamic program runs allowed per face with components inside (their branching is
  // exponential); a face over the cap is returned as an open face.
  std::size_t max_face_runs = 5000;
};

struct MwtOpenFace {
  std::vector<std::array<std::int32_t, 2>> sides;      // directed, the face on the left
  std::vector<std::array<std::int32_t, 3>> triangles;  // candidate empty triangles, CCW
};

struct MwtStats {
  std::size_t diamond_edges = 0;
  std::size_t lmt_possible = 0, lmt_certain = 0;          // after the plain LMT loop
  std::size_t possible_edges = 0, certain_edges = 0;      // final (after LMT+ when run)
  bool lmt_plus_ran = false;                              // see LmtPlus
  std::size_t faces = 0, simple_faces = 0, nonsimple_faces = 0, max_face_corners = 0;
  std::size_t simple_polygons = 0;  // simple faces of more than 3 corners
  std::size_t dp_runs = 0;          // dynamic program runs (polygons and enumeration branches)
  std::size_t exact_decisions = 0;  // DP comparisons settled by exact arithmetic
  double diamond_neighbours_mean = 0, diamond_neighbours_max = 0;
  std::size_t diamond_full_dead = 0;  // queries where dead sectors covered all of 2 pi
  double t_sort = 0, t_diamond = 0, t_halfedges = 0, t_lmt = 0, t_lmt_plus = 0, t_certain = 0,
         t_faces = 0;
};

struct MwtResult {
  std::vector<std::array<std::int32_t, 3>> triangles;  // caller's point ids, CCW
  std::vector<MwtOpenFace> open_faces;                 // caller's point ids
  MwtStats stats;
};

MwtResult minimum_weight_triangulation(const Point* points, std::size_t n,
                                       const MwtOptions& options, Progress& progress);

}  // namespace optimaltin
