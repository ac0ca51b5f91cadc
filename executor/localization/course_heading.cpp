#include "executor/localization/course_heading.hpp"

#include <algorithm>
#include <cmath>

namespace swath::loc {

CourseHeading::CourseHeading(const CourseHeadingConfig& config) : config_(config) {
  config_.window = std::clamp(config_.window, 2, kMaxWindow);
}

CourseHeading::Result CourseHeading::add(Point2 ref, double odom_yaw_rad, double speed_mps,
                                         double sigma_pos_m, Estimate& out) {
  const int direction = speed_mps > config_.min_speed_mps    ? 1
                        : speed_mps < -config_.min_speed_mps ? -1
                                                             : 0;
  if (direction == 0 || direction != direction_) {
    clear();
    direction_ = direction;
    if (direction == 0) return Result::none;
  }
  if (count_ > 0) {
    const Sample& last = ring_[(head_ + count_ - 1) % kMaxWindow];
    if (distance(ref, last.p) < config_.min_step_m) return Result::none;
  }
  if (count_ == config_.window) {
    head_ = (head_ + 1) % kMaxWindow;
    --count_;
  }
  ring_[(head_ + count_) % kMaxWindow] = {ref, odom_yaw_rad};
  ++count_;
  if (count_ < config_.window) return Result::none;

  double sum_sin = 0.0, sum_cos = 0.0, length_m = 0.0;
  const int steps = count_ - 1;
  for (int j = 0; j < steps; ++j) {
    const Sample& a = ring_[(head_ + j) % kMaxWindow];
    const Sample& b = ring_[(head_ + j + 1) % kMaxWindow];
    const Point2 d = b.p - a.p;
    length_m += norm(d);
    double beta = std::atan2(d.y, d.x);
    if (direction_ < 0) beta += M_PI;
    const double odom_mid =
        a.odom_yaw_rad + 0.5 * wrap_angle_rad(b.odom_yaw_rad - a.odom_yaw_rad);
    const double rel = beta - odom_mid;
    sum_sin += std::sin(rel);
    sum_cos += std::cos(rel);
  }
  const double r_bar = std::hypot(sum_sin, sum_cos) / steps;
  out.dispersion = 1.0 - r_bar;
  if (!(out.dispersion < config_.max_dispersion)) return Result::inconsistent;
  const double newest_odom = ring_[(head_ + count_ - 1) % kMaxWindow].odom_yaw_rad;
  out.yaw_rad = wrap_angle_rad(std::atan2(sum_sin, sum_cos) + newest_odom);
  // Two error sources: the end points' noise over the window length, and the spread the
  // directions actually show (for small spread 1 - R_bar ~ var/2, so var of the mean ~ 2D/n).
  const double geometric = 2.0 * sigma_pos_m * sigma_pos_m / (length_m * length_m);
  const double empirical = 2.0 * out.dispersion / steps;
  out.var_rad2 = std::max({geometric, empirical, config_.min_sigma_rad * config_.min_sigma_rad});
  return Result::estimate;
}

}  // namespace swath::loc
