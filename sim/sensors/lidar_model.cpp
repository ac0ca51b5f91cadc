#include "sim/sensors/lidar_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace swath::sim {

LidarModel::LidarModel(const World& world, LidarParams params, std::uint64_t seed)
    : world_(world), params_(std::move(params)), rng_(seed) {
  for (double e : params_.elevations_deg) {
    if (!(e >= params_.fov_min_deg && e <= params_.fov_max_deg)) {
      throw std::invalid_argument("lidar ring at " + std::to_string(e) + " deg is outside the vertical field of view [" +
                                  std::to_string(params_.fov_min_deg) + ", " + std::to_string(params_.fov_max_deg) + "] deg");
    }
    elevations_rad_.push_back(e * M_PI / 180.0);
    tan_el_.push_back(std::tan(elevations_rad_.back()));
  }
  const double step = 2.0 * M_PI / params_.n_azimuth;
  for (int a = 0; a < params_.n_azimuth; ++a) {
    const double az = a * step;  // relative to the heading: the scan starts straight ahead
    cos_az_.push_back(std::cos(az));
    sin_az_.push_back(std::sin(az));
  }
  ranges_.resize(elevations_rad_.size() * static_cast<std::size_t>(params_.n_azimuth));
  points_.reserve(ranges_.size());
}

std::span<const exec::LidarPoint> LidarModel::scan(double t_s, const Pose2& truth) {
  const double c = std::cos(truth.yaw_rad), s = std::sin(truth.yaw_rad);
  const Point2 origin{truth.x_m + params_.sensor_x_m * c, truth.y_m + params_.sensor_x_m * s};
  world_.cast_scan(origin, params_.sensor_z_m, truth.yaw_rad, params_.n_azimuth, elevations_rad_,
                   params_.max_range_m, t_s, ranges_);
  points_.clear();
  hits_ = 0;
  for (std::size_t e = 0; e < elevations_rad_.size(); ++e) {
    const double tan_el = tan_el_[e];
    // A downward ring meets the ground where nothing is in the way.
    const double ground_m = tan_el < 0.0 ? params_.sensor_z_m / -tan_el : INFINITY;
    for (int a = 0; a < params_.n_azimuth; ++a) {
      if (uniform_(rng_) < params_.dropout) continue;
      double r = ranges_[e * static_cast<std::size_t>(params_.n_azimuth) + static_cast<std::size_t>(a)];
      bool hit = true;
      if (ground_m < r) r = ground_m;
      if (!(r <= params_.max_range_m)) {
        r = params_.max_range_m;
        hit = false;
      } else {
        r = std::max(0.05, r + params_.range_sigma_m * normal_(rng_));
        ++hits_;
      }
      const auto ai = static_cast<std::size_t>(a);
      exec::LidarPoint p;
      p.x_m = static_cast<float>(params_.sensor_x_m + r * cos_az_[ai]);
      p.y_m = static_cast<float>(r * sin_az_[ai]);
      p.z_m = static_cast<float>(std::max(0.0, params_.sensor_z_m + r * tan_el));
      p.hit = hit;
      points_.push_back(p);
    }
  }
  return points_;
}

}  // namespace swath::sim
