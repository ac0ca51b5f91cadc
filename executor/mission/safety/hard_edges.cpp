#include "executor/mission/safety/hard_edges.hpp"

#include <cmath>
#include <limits>

namespace swath::exec {

HardEdgeFence::HardEdgeFence(const Route& route, double footprint_radius_m)
    : boundary_(route.boundary),
      hard_(route.boundary.size(), false),
      dock_(route.dock.position()),
      staging_(route.staging.position()),
      footprint_radius_m_(footprint_radius_m) {
  if (boundary_.size() < 3) return;
  for (std::size_t i = 0; i < boundary_.size(); ++i) {
    hard_[i] = boundary_edge_kind(route, i) == EdgeKind::hard;
    any_hard_ = any_hard_ || hard_[i];
  }
}

double HardEdgeFence::overlap_m(Point2 p) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (!any_hard_ || point_segment_distance(p, dock_, staging_) <= footprint_radius_m_) return kNone;
  const std::size_t n = boundary_.size();
  double nearest_hard_m = std::numeric_limits<double>::infinity();
  double nearest_m = nearest_hard_m;
  bool nearest_is_hard = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = point_segment_distance(p, boundary_[i], boundary_[(i + 1) % n]);
    if (hard_[i]) nearest_hard_m = std::min(nearest_hard_m, d);
    if (d < nearest_m) {
      nearest_m = d;
      nearest_is_hard = hard_[i];
    }
  }
  // Outside across a hard edge the whole footprint is past it; outside across a soft one (the
  // reference point's geofence judges that) the hard edges are only as near as they are.
  const bool beyond_hard = nearest_is_hard && !point_in_ring(boundary_, p);
  return beyond_hard ? footprint_radius_m_ + nearest_m : footprint_radius_m_ - nearest_hard_m;
}

}  // namespace swath::exec
