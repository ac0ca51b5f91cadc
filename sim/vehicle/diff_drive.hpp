// The true motion of the differential-drive base: the wheel surface speeds the base
// firmware's motor model produces (what its encoders measure, at the configured wheel radius)
// become ground motion through the TRUE wheel radius and track width and a fluctuating
// longitudinal slip, so the executor's odometry is mis-calibrated exactly as on a real robot.
#pragma once

#include <cstdint>
#include <random>

#include "formats/geo/geometry.hpp"
#include "sim/scenario/scenario.hpp"

namespace swath::sim {

class DiffDrive {
 public:
  // configured_track_m: the executor's value; the true one differs by errors.track_error.
  DiffDrive(Pose2 start, double configured_track_m, const VehicleErrors& errors,
            std::uint64_t seed);

  // Integrates `dt_s` with the encoder-measured wheel surface speeds (exact arc per step).
  void step(double dt_s, double left_mps, double right_mps);
  // Places the robot (tests, docking contact).
  void set_pose(const Pose2& p) { pose_ = p; }

  const Pose2& pose() const { return pose_; }
  double speed_mps() const { return v_mps_; }
  double yaw_rate_radps() const { return w_radps_; }
  double distance_m() const { return distance_m_; }
  double true_track_m() const { return track_m_; }
  double radius_scale() const { return radius_scale_; }

 private:
  Pose2 pose_;
  double track_m_;
  double radius_scale_;
  double slip_;
  double slip_noise_ = 0.0;  // first-order Gauss-Markov, so slip varies over metres, not steps
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double v_mps_ = 0.0, w_radps_ = 0.0, distance_m_ = 0.0;
};

}  // namespace swath::sim
