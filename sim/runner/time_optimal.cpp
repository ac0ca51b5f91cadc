#include "sim/runner/time_optimal.hpp"

#include <algorithm>
#include <cmath>

namespace swath::sim {

double trapezoid_time_s(double distance, double v_max, double a_max) {
  distance = std::abs(distance);
  if (distance <= 0.0) return 0.0;
  const double ramp = v_max * v_max / a_max;  // accelerate + decelerate
  if (distance <= ramp) return 2.0 * std::sqrt(distance / a_max);
  return 2.0 * v_max / a_max + (distance - ramp) / v_max;
}

double route_length_m(std::span<const Waypoint> route) {
  double s = 0.0;
  for (std::size_t i = 1; i < route.size(); ++i) s += distance(route[i - 1].p, route[i].p);
  return s;
}

double time_optimal_s(std::span<const Waypoint> route, const MotionLimits& l) {
  double turn_rad = 0.0, prev_heading = NAN;
  for (std::size_t i = 1; i < route.size(); ++i) {
    const Point2 d = route[i].p - route[i - 1].p;
    if (norm(d) < 1e-9) continue;
    const double heading = std::atan2(d.y, d.x);
    if (!std::isnan(prev_heading)) turn_rad += std::abs(wrap_angle_rad(heading - prev_heading));
    prev_heading = heading;
  }
  return std::max(trapezoid_time_s(route_length_m(route), l.v_max_mps, l.a_max_mps2),
                  trapezoid_time_s(turn_rad, l.w_max_radps, l.alpha_max_radps2));
}

}  // namespace swath::sim
