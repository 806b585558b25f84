// The LMT-skeleton stage of the minimum-weight triangulation pipeline (Haas, SoCG 2018, §3.2 and
// §4.3; Dickerson et al.; Beirouti & Snoeyink; the improvement "LMT+" of Aichholzer et al.).
//
// An edge is locally minimal in a triangulation if it is on the hull or its two triangles form a
// quadrilateral that is not strictly convex or in which it is the shorter diagonal; the MWT is a
// locally minimal triangulation (LMT). The heuristic marks Impossible every edge that has no
// certificate -- a triangle on each side, with non-Impossible edges, forming such a quadrilateral
// -- until a fixed point; the Possible edges crossed by no other non-Impossible edge are in
// every LMT, so in the MWT: they become Certain. LMT+ also demands that each side edge f of the
// certificate has a certificate of its own containing the triangle it shares with e's.
//
// Why it is safe: statuses only go Possible -> Impossible, and an edge of any LMT L always keeps
// a certificate (its two triangles in L, empty, whose edges are in L hence never removed) as long
// as the triangle enumeration below reports every empty triangle whose edges are in the graph.
// It may also report some non-empty ones (when the candidate set lacks edges, Haas §4.3); that
// only keeps edges Possible, never marks an MWT edge Impossible or a non-MWT edge Certain.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace optimaltin {

// Figures of Haas's Table 2 (edges counted once, not per half-edge). "possible" excludes the
// certain edges; "certain" includes the convex hull edges.
struct LmtStats {
  std::size_t edges = 0;           // candidate edges in the graph
  std::size_t hull_edges = 0;
  std::size_t possible_lmt = 0;    // after the plain LMT loop and the crossing test
  std::size_t certain_lmt = 0;
  std::size_t possible_plus = 0;   // after LMT+ (equal to the *_lmt figures when it is off)
  std::size_t certain_plus = 0;
  bool ran_plus = false;           // whether LMT+ ran
  double seconds_init = 0;         // scan pointers
  double seconds_loop = 0;         // plain LMT loop
  double seconds_certain = 0;      // crossing tests (both passes)
  double seconds_plus = 0;         // LMT+ loop
  double cpu_seconds_loop = 0;     // plain LMT loop, CPU time of the process (all threads)
  std::size_t loop_root_edges = 0; // parallel loop: edges postponed up to the root (else 0)
  std::size_t plus_root_edges = 0; // the same for LMT+
};

// When the improved LMT-skeleton runs after the plain one. It only ever turns Possible edges
// Impossible (and then some Possible edges Certain), so any choice gives the same MWT: what it
// buys is smaller faces, and faces with inner components made simple. When every face of the
// plain skeleton is already simple (every_face_simple), the dynamic programs close them all,
// and LMT+ is skipped: around an empty region with many points on its boundary it is the
// costliest stage by far (Haas §5.2 suggests limiting it to the faces that are not simple).
enum class LmtPlus : std::uint8_t { kNever, kIfNonsimpleFaces, kAlways };

// Sets every half-edge's status (twins equal): Impossible for edges in no locally minimal
// triangulation (proven), Certain for hull edges and for the surviving edges crossed by no other
// non-Impossible edge, Possible otherwise. Precondition: `graph` from build_halfedges() over
// `points`, all half-edges Possible except the hull ones (Certain), and the candidate edges a
// superset of the MWT edges (e.g. the diamond-test edges). The Aichholzer et al. improvement runs
// on the edges surviving the plain loop as `lmt_plus` says. Progress ticks; cancel throws Canceled.
// `threads` > 1 runs the plain loop and LMT+ on that many std::threads (Haas §4.4: vertex
// ranges in Hilbert order, cut edges postponed to the parent; sequential below 64 points per
// thread), and the crossing tests; the statuses do not depend on it.
// `remembered_list_length`: LMT+ remembers where each side-edge search stopped when the two
// edge lists it merges hold at least this many edges (exact either way; a memory/time trade).
LmtStats lmt_skeleton(MwtGraph& graph, const Point* points, LmtPlus lmt_plus,
                      Progress* progress = nullptr, unsigned threads = 1,
                      std::uint32_t remembered_list_length = 128);

// For tests: per half-edge h, the apexes of the triangles left of h that the certificate search
// enumerates, in its order. Contains every u such that the triangle (source, target, u) is empty
// and both its other edges are in the graph (whatever their status).
std::vector<std::vector<std::int32_t>> lmt_left_apexes(const MwtGraph& graph, const Point* points);

}  // namespace optimaltin
