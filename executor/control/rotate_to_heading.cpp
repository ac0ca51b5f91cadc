#include "executor/control/rotate_to_heading.hpp"

#include <algorithm>
#include <cmath>

#include "executor/control/regulation.hpp"

namespace swath::nav {

bool RotateToHeading::update(double carrot_angle_rad) {
  if (active_ && std::abs(carrot_angle_rad) < stop_angle_rad_) active_ = false;
  if (!active_ && std::abs(carrot_angle_rad) > start_angle_rad_) active_ = true;
  return active_;
}

double turn_rate_to(double angle_error_rad, double max_rate_radps, double accel_radps2, double dt_s) {
  const double rate_radps = std::min(max_rate_radps, stopping_speed(std::abs(angle_error_rad), accel_radps2, dt_s));
  return std::copysign(rate_radps, angle_error_rad);
}

}  // namespace swath::nav
