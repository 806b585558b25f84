// Which segments of a set cross another segment of the set: the last test of the LMT-skeleton
// stage (a possible edge crossed by no other non-impossible edge is certain).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "optimaltin/mwt_graph.hpp"
#include "optimaltin/predicates.hpp"

namespace optimaltin {

// crossed[k] = 1 iff segment k (endpoints segments[k].s, .t in either order, indices into
// `points`) properly crosses another segment of the list: each has the other's endpoints strictly
// on opposite sides (exact). Segments sharing an endpoint never cross. Precondition: no segment
// passes through an input point, so touching and collinear overlaps cannot occur.
//
// Candidates come from a self-join of a bounding-box hierarchy over the segments in list order
// (leaves of 8 consecutive ones): pairs of nodes whose boxes meet are refined together, so every
// pair of meeting segment boxes is reached once and upper levels are shared by all. Fast when
// consecutive segments are near each other (the caller lists them by source in Hilbert order);
// correct for any order. `threads` > 1 splits the join into tasks run on that many threads (the
// calling one included; only it calls `tick`, with the fraction of tasks done, and an exception
// from it, e.g. Canceled, stops the others). The result does not depend on `threads`.
std::vector<std::uint8_t> crossed_segments(const Point* points,
                                           const std::vector<MwtEdge>& segments,
                                           unsigned threads = 1,
                                           const std::function<void(double)>& tick = {});

}  // namespace optimaltin
