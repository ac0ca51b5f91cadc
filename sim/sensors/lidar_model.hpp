// A 360° LiDAR in the style of a Livox Mid-360, thinned to ~2000 points per scan: a few
// elevation rings (one looking down far enough to see the ground), ray cast against the world
// at the true pose, with Gaussian range noise and random per-point dropouts. Points come out
// in the executor's format: body frame of the reference point, z above the ground, beams
// without a return at the maximum range with hit = false.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "executor/app/executor.hpp"
#include "sim/world/world.hpp"

namespace swath::sim {

struct LidarParams {
  int n_azimuth = 500;
  // The rings lie inside the vertical field of view: the Mid-360's is −7° to +52° (datasheet).
  // Below the lowest beam is a blind zone: an obstacle of height h nearer than
  // (sensor_z_m − h) / tan(7°) returns nothing (0.2 m at 2.0 m from a sensor 0.45 m up).
  double fov_min_deg = -7.0;
  double fov_max_deg = 52.0;
  std::vector<double> elevations_deg{-7.0, -2.0, 3.0, 10.0};
  double sensor_x_m = 0.0;   // mounting in the body frame
  double sensor_z_m = 0.50;  // above the ground
  double max_range_m = 10.0;
  double range_sigma_m = 0.02;
  double dropout = 0.02;     // probability a point is missing
};

class LidarModel {
 public:
  static constexpr double kPeriod_s = 0.1;
  // Throws std::invalid_argument for a ring outside the field of view (naming it).
  LidarModel(const World& world, LidarParams params, std::uint64_t seed);
  // The points of one scan; the span stays valid until the next call.
  std::span<const exec::LidarPoint> scan(double t_s, const Pose2& truth);
  std::size_t hits_last_scan() const { return hits_; }

 private:
  const World& world_;
  LidarParams params_;
  std::vector<double> elevations_rad_;
  // Per azimuth bin cos/sin of its angle and per ring tan of its elevation, computed once.
  std::vector<double> cos_az_, sin_az_, tan_el_;
  std::vector<double> ranges_;
  std::vector<exec::LidarPoint> points_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::size_t hits_ = 0;
};

}  // namespace swath::sim
