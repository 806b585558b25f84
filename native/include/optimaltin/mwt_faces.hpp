// The last stage of the minimum-weight triangulation (Haas, SoCG 2018, §1-4): the faces that the
// certain edges (LMT-skeleton plus convex hull) cut out of the convex hull, triangulated
// optimally by dynamic programming over the possible edges.
//
// Faces. Face boundaries are walked over the certain half-edges, the face on the left: the
// successor of u->v is the certain half-edge out of v that comes next clockwise after v->u. The
// cycle outside the hull is skipped. A corner of a face is a vertex of its boundary walk together
// with its wedge, the open angle from the outgoing boundary half-edge counter-clockwise to the
// incoming one's twin; a vertex appears at several corners when certain edges dangle into the
// face. Each possible half-edge lies in exactly one wedge (found from the CCW order, exact), so
// every possible edge maps to one corner pair of one face. Empty triangles are never found with
// Advance (it can return triangles straddling two faces, the paper's Figure 5).
// When the certain graph is disconnected (or leaves points without certain edges), a face can
// hold inner components; which face holds which is found combinatorially and exactly: the
// boundary cycles and edgeless points joined by a possible edge belong to the same face, and the
// outer cycle of each component (the wedge facing -x at its lexicographically smallest vertex)
// is an inner boundary of the face around it.
//
// Simple faces (one cycle, nothing inside): the Gilbert/Klincsek dynamic program over corner
// pairs, W(i, j) = min over k of W(i, k) + W(k, j) + the diagonals' lengths, where k ranges only
// over the common neighbours of i and j (merge of sorted corner adjacency lists), so sparse faces
// cost about their number of empty triangles. Triangles (3 corners) are emitted directly.
// Faces with inner components: every triangulation joins some inner component to the rest of the
// face boundary by a possible edge (Lemma 4 style), so the face is cut along each such edge in
// turn (the walk goes along both sides of the cut; the possible edges crossing the cut, and the
// cuts of the earlier sibling branches, are left out, so the branches are disjoint), recursively
// until it is simple; the best branch wins. This is exponential in the number of inner
// components (k edgeless points: about d^k runs for d joining edges each), so the dynamic
// program runs per face are capped; a face over the cap is reported unsolved with what an
// integer program needs.
//
// Exactness: every DP value carries a rigorous absolute error bound; when two candidates are not
// separated by their bounds, compare_total_length (radical_sum.hpp) decides exactly on their edge
// sets (sub-solutions are exact optima, so these sets are well defined). Exact ties are normal
// (grids); any tied choice is optimal. The result is the exact minimum over the triangulations
// using the non-impossible edges.
//
// Preconditions (established by mwt_lmt): statuses are consistent on twins, hull edges are
// Certain, no Possible edge properly crosses a Certain edge, and the Possible plus Certain edges
// contain a triangulation. Violations detected on the way throw std::logic_error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// A face left to the caller (e.g. an integer program over its candidate triangles).
struct MwtUnsolvedFace {
  // Boundary half-edges, each with the face on its left, cycle by cycle: cycle c is
  // boundary[cycle_begin[c] .. cycle_begin[c + 1] - 1] (or to the end); cycle 0 is the outer one.
  std::vector<std::uint32_t> boundary;
  std::vector<std::uint32_t> cycle_begin;
  // Points inside the face that have no certain edge.
  std::vector<std::int32_t> inner_vertices;
  // Candidate triangles, flat counter-clockwise triples: three non-impossible edges, inside the
  // face, no point in the interior. The face's triangulations are the sets of these that tile it.
  std::vector<std::int32_t> triangles;
};

struct MwtFaceResult {
  // Triangles of all solved faces (including the faces that are triangles of certain edges):
  // flat counter-clockwise triples.
  std::vector<std::int32_t> triangles;
  std::size_t faces = 0;            // bounded faces of the certain edges
  std::size_t simple_faces = 0;     // one boundary cycle, no point inside (triangles included)
  std::size_t nonsimple_faces = 0;  // with inner components or inner edgeless points
  std::size_t largest_face = 0;     // most corners of one face (all its cycles and inner points)
  std::size_t exact_decisions = 0;  // comparisons decided by compare_total_length
  std::size_t simple_polygons = 0;  // simple faces of more than 3 corners (Haas's Table 2)
  std::size_t dp_runs = 0;          // dynamic program runs (faces of more than 3 corners, branches)
  std::vector<MwtUnsolvedFace> unsolved;
};

// True when the certain edges join all points (so every point has one): then every face is one
// boundary walk with nothing inside, which the dynamic program closes.
bool every_face_simple(const MwtGraph& graph);

// Triangulates every face of the certain edges of `graph` (statuses set by the LMT-skeleton)
// optimally. `max_dp_runs` caps the branching of one face with inner components. Progress ticks
// in the face loop; cancel throws Canceled. When the certain edges are connected (the usual
// case), the faces are solved on `threads` threads; the result does not depend on the count.
MwtFaceResult triangulate_faces(const MwtGraph& graph, const Point* points,
                                Progress* progress = nullptr, std::size_t max_dp_runs = 5000,
                                unsigned threads = 1);

}  // namespace optimaltin
