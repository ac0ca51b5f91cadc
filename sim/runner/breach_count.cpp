#include "sim/runner/breach_count.hpp"

#include <algorithm>

namespace swath::sim {

BreachCounter::BreachCounter(const Route& route, exec::Corridor lane, double geofence_margin_m)
    : fence_(route, route.robot.footprint_radius_m, lane.path, lane.half_width_m), lane_(std::move(lane)), geofence_margin_m_(geofence_margin_m) {}

void BreachCounter::observe(Point2 truth, double boundary_margin_m) {
  const double lane_margin_m = -lane_.signed_distance_m(truth);
  const bool in_lane = lane_margin_m >= 0.0;
  const bool over_hard = !in_lane && fence_.overlap_m(truth) > 0.0;
  const bool outside = std::max(boundary_margin_m, lane_margin_m) < -geofence_margin_m_;
  if (over_hard && !over_hard_) ++hard_;
  if (outside && !outside_ && !over_hard && !over_hard_) ++soft_;
  over_hard_ = over_hard;
  outside_ = outside;
}

}  // namespace swath::sim
