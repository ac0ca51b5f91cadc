// Offline re-estimation of the executed trajectory from a mission log that has no ground
// truth (a real robot's): a batch least-squares smoother over the whole log. Unknowns are
// one pose per odometry record plus two calibration factors (odometry distance scale and
// rotation scale, i.e. the wheel radius and track width errors the on-line filter cannot
// see). Factors: wheel odometry between consecutive poses, GNSS master-antenna fixes through
// the lever arm, dual-antenna yaw, and weak priors on the calibration. Gauss-Newton with a
// Cauchy robust weight, then a gate (multipath jumps that claim "fixed" are dropped), each step a
// sparse Cholesky solve (SuiteSparse CHOLMOD). Unlike the causal filter, every pose sees the
// future as well as the past.
#pragma once

#include <vector>

#include "planner/eval/mission_log.hpp"

namespace swath::eval {

struct SmootherOptions {
  double track_m = 0.60;          // the configured track width the odometry used (robot.toml)
  double master_x_m = -0.30;      // master antenna in the body frame
  int iterations = 10;
  double robust_c = 3.0;          // Cauchy scale in sigmas
  double outlier_gate = 5.0;      // from the 4th iteration on, GNSS rows beyond this many sigmas are dropped
  double fixed_sigma_floor_m = 0.02;
  double float_sigma_m = 0.25;
  double single_sigma_m = 2.0;
  // A float or single solution's error wanders slowly (the simulator's Gauss-Markov noise has a
  // 30 s time constant; a receiver's float offset lasts the episode), so its fixes are not
  // independent: as independent rows, 600 of them weighed like one fix of 1 cm and pulled the
  // trajectory to their offset. Each is inflated by sqrt(correlation / fix interval), so an
  // episode counts as one fix per correlation time.
  double untrusted_correlation_s = 30.0;
  double match_window_s = 0.06;   // a fix applies to the pose closest in time within this
};

struct SmootherResult {
  std::vector<TrajPoint> trajectory;
  double distance_scale = 1.0;
  double rotation_scale = 1.0;
  int iterations = 0;
  double final_cost = 0.0;
};

// Throws std::invalid_argument when the log has no odometry or no GNSS.
SmootherResult smooth_trajectory(const MissionLog& log, const SmootherOptions& options = {});

}  // namespace swath::eval
