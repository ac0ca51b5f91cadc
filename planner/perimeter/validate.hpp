// Validation of a boundary ring as the paper requires it: a simple, closed polygon (here also
// counter-clockwise, ARCHITECTURE.md's convention), with errors that name the offending vertices.
#pragma once

#include <string>
#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath::perimeter {

// Drops repeated vertices (closer than 1 mm) and exact back-tracks, reorients clockwise input
// (adding a warning), then checks: at least 3 vertices, non-zero area, no two edges crossing
// or touching, extent below `max_extent_m`. `ids` names vertices in messages (same length as
// `ring`, or empty for 1-based numbers); `what` names the source, e.g. the file.
// Throws std::runtime_error on failure.
Ring validate_boundary(const Ring& ring, const std::vector<std::string>& ids, const std::string& what,
                       std::vector<std::string>& warnings, double max_extent_m = 20000.0);

// Douglas-Peucker on a closed ring, keeping vertex 0 and the vertex farthest from it; returns
// the indices kept, in order.
std::vector<std::size_t> simplify_ring_indices(const Ring& ring, double tolerance_m);

// First pair of non-adjacent edges (i, i+1) and (j, j+1) that intersect, or {-1, -1}.
std::pair<long, long> first_self_intersection(const Ring& ring);

}  // namespace swath::perimeter
