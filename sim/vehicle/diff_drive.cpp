#include "sim/vehicle/diff_drive.hpp"

#include <algorithm>
#include <cmath>

namespace swath::sim {

DiffDrive::DiffDrive(Pose2 start, double configured_track_m, const VehicleErrors& errors,
                     std::uint64_t seed)
    : pose_(start),
      track_m_(configured_track_m * (1.0 + errors.track_error)),
      radius_scale_(1.0 + errors.wheel_radius_error),
      slip_(errors.slip),
      rng_(seed) {}

void DiffDrive::step(double dt_s, double left_mps, double right_mps) {
  if (dt_s <= 0.0) return;
  constexpr double kSlipTimeConstant_s = 5.0;
  const double a = std::exp(-dt_s / kSlipTimeConstant_s);
  slip_noise_ = a * slip_noise_ + std::sqrt(1.0 - a * a) * normal_(rng_);
  const double slip = std::clamp(slip_ * (1.0 + 0.5 * slip_noise_), 0.0, 0.9);
  const double scale = radius_scale_ * (1.0 - slip);
  const double vl = left_mps * scale, vr = right_mps * scale;
  v_mps_ = 0.5 * (vl + vr);
  w_radps_ = (vr - vl) / track_m_;
  const double dth = w_radps_ * dt_s;
  // Exact arc for constant speeds over the step.
  double dx, dy;
  if (std::abs(dth) < 1e-9) {
    dx = v_mps_ * dt_s * std::cos(pose_.yaw_rad + 0.5 * dth);
    dy = v_mps_ * dt_s * std::sin(pose_.yaw_rad + 0.5 * dth);
  } else {
    const double r = v_mps_ / w_radps_;
    dx = r * (std::sin(pose_.yaw_rad + dth) - std::sin(pose_.yaw_rad));
    dy = -r * (std::cos(pose_.yaw_rad + dth) - std::cos(pose_.yaw_rad));
  }
  pose_.x_m += dx;
  pose_.y_m += dy;
  pose_.yaw_rad = wrap_angle_rad(pose_.yaw_rad + dth);
  distance_m_ += std::abs(v_mps_) * dt_s;
}

}  // namespace swath::sim
