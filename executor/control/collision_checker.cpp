#include "executor/control/collision_checker.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

PathClearance clearance_along_path(std::span<const Point2> points, const PathProjection& at,
                                   Point2 position, const Costmap2D& costmap) {
  PathClearance clear{at.remaining_m, false};
  const double step_m = costmap.resolution_m();
  bool leading_out = impassable(costmap.cost_at(position));
  double along_m = 0.0;
  Point2 prev = at.point;
  for (std::size_t i = at.segment + 1; i < points.size(); ++i) {
    const double len_m = distance(prev, points[i]);
    for (double u_m = step_m; u_m <= len_m + 1e-9; u_m += step_m) {
      const Point2 q = prev + (std::min(u_m, len_m) / len_m) * (points[i] - prev);
      const bool blocked = impassable(costmap.cost_at(q));
      if (leading_out && !blocked) leading_out = false;
      if (!leading_out && blocked) return {along_m + u_m, true};
    }
    along_m += len_m;
    prev = points[i];
  }
  return clear;
}

bool arc_collides(const Costmap2D& costmap, const Pose2& pose, double v_mps, double w_radps,
                  double max_distance_m) {
  if (std::abs(v_mps) < 1e-6) return false;
  const bool escaping = impassable(costmap.cost_at(pose.position()));
  const double step_m = costmap.resolution_m();
  const double dt_s = step_m / std::abs(v_mps);
  Pose2 p = pose;
  for (double s_m = step_m; s_m <= max_distance_m + 1e-9; s_m += step_m) {
    p.x_m += v_mps * dt_s * std::cos(p.yaw_rad);
    p.y_m += v_mps * dt_s * std::sin(p.yaw_rad);
    p.yaw_rad += w_radps * dt_s;
    const std::uint8_t c = costmap.cost_at(p.position());
    if (escaping ? c >= kCostLethal : impassable(c)) return true;
  }
  return false;
}

}  // namespace swath::nav
