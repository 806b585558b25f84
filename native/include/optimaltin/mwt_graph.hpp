// The candidate-edge graph of the minimum-weight triangulation pipeline (Haas, SoCG 2018, §4.3).
//
// Stages and who fills what:
//   mwt_diamond   -> the candidate edges (s < t) that pass the diamond test;
//   mwt_halfedges -> this graph: half-edges in one array sorted by source (CSR), each source's
//                    half-edges in counter-clockwise order, twins, convex hull flags;
//   mwt_lmt       -> the status of every edge (impossible / possible / certain);
//   mwt_faces     -> faces bounded by certain edges, triangulated by dynamic programming.
// Point indices are positions in the array the pipeline works on (points in Hilbert order).
#pragma once

#include <cstdint>
#include <vector>

namespace optimaltin {

struct MwtEdge {
  std::int32_t s, t;  // s < t
};

enum class EdgeStatus : std::uint8_t { Impossible = 0, Possible = 1, Certain = 2 };

struct MwtGraph {
  std::size_t num_points = 0;
  // Half-edges out of v are first[v] .. first[v + 1] - 1, sorted counter-clockwise by direction,
  // starting at the direction of the positive x axis (included) -- exact comparisons.
  std::vector<std::uint32_t> first;   // num_points + 1 offsets
  std::vector<std::int32_t> target;   // per half-edge
  std::vector<std::uint32_t> twin;    // per half-edge: the reverse half-edge
  std::vector<EdgeStatus> status;     // per half-edge; a half-edge and its twin always agree
  // Per half-edge: true when it lies on the convex hull with the outer face on its right, i.e.
  // the hull boundary traversed counter-clockwise (exactly one of a hull edge's halves is set).
  std::vector<std::uint8_t> hull;

  std::size_t num_halfedges() const { return target.size(); }
  std::uint32_t begin(std::int32_t v) const { return first[v]; }
  std::uint32_t end(std::int32_t v) const { return first[v + 1]; }
  // Source of half-edge h (binary search over first).
  std::int32_t source(std::uint32_t h) const;
};

}  // namespace optimaltin
