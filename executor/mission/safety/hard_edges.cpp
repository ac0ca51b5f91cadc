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

std::size_t HardEdgeFence::point_capacity(double spacing_m) const {
  if (!any_hard_ || !(spacing_m > 0.0)) return 0;
  const std::size_t n = boundary_.size();
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!hard_[i]) continue;
    const Point2 d = boundary_[(i + 1) % n] - boundary_[i];
    count += static_cast<std::size_t>(std::ceil(std::sqrt(dot(d, d)) / spacing_m)) + 2;
  }
  return count;
}

std::size_t HardEdgeFence::points_near(Point2 centre, double reach_m, double spacing_m, std::span<Point2> out) const {
  if (!any_hard_ || !(spacing_m > 0.0) || !(reach_m > 0.0)) return 0;
  const std::size_t n = boundary_.size();
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!hard_[i]) continue;
    const Point2 a = boundary_[i];
    const Point2 d = boundary_[(i + 1) % n] - a;
    const double len2 = dot(d, d);
    if (len2 <= 0.0 || point_segment_distance(centre, a, a + d) >= reach_m) continue;
    // The part of the edge inside the disc: |a + t d - centre| <= reach_m, t in [0, 1].
    const Point2 f = a - centre;
    const double b = dot(f, d), c = dot(f, f) - reach_m * reach_m;
    const double root = std::sqrt(std::max(0.0, b * b - len2 * c));
    const double t0 = std::max(0.0, (-b - root) / len2), t1 = std::min(1.0, (-b + root) / len2);
    const double len = std::sqrt(len2);
    // Samples on a fixed grid along the edge (multiples of spacing_m from its start), so a
    // point does not slide along the edge from one cycle to the next.
    for (double s = std::ceil(t0 * len / spacing_m) * spacing_m; s <= t1 * len; s += spacing_m) {
      if (count == out.size()) return count;
      const Point2 q = a + (s / len) * d;
      if (point_segment_distance(q, dock_, staging_) <= reach_m) continue;
      out[count++] = q;
    }
  }
  return count;
}

}  // namespace swath::exec
