// Closed-loop docking trials: a kinematic differential-drive vehicle, the rear camera rendered
// from its true pose, the real ArUco detector and the real docking controller.
#pragma once

#include <cstdint>

#include "executor/mission/docking/docking_controller.hpp"

namespace swath::sim {

struct DockingTrialSetup {
  exec::DockingParams params;
  double max_start_offset_m = 0.30;   // the start is within this distance of the staging pose
  double max_start_yaw_rad = 15.0 * M_PI / 180.0;
  double prior_error_m = 0.05;        // localization's error about the dock pose
  double prior_error_rad = 2.0 * M_PI / 180.0;
  double odom_scale_error = 0.01;     // wheel-odometry scale error
  double camera_period_s = 0.1;
  double timeout_s = 120.0;
  // Contacts mate within these (the base reports charging).
  double contact_along_m = 0.02, contact_lateral_m = 0.03, contact_yaw_rad = 5.0 * M_PI / 180.0;
  // A truly misaligned approach: when the robot first comes within this distance of the docked
  // pose, a bump turns it by `bump_yaw_rad` (odometry registers the turn).
  double bump_at_remaining_m = 0.0;
  double bump_yaw_rad = 0.0;
  bool trace = false;  // print the trial, one line per second and per phase change (stderr)
};

struct DockingTrialResult {
  bool success = false;  // controller succeeded and the contacts truly mate
  int attempts = 0;
  double duration_s = 0.0;
  double final_lateral_m = 0.0;
  double final_yaw_rad = 0.0;
  // Where the first approach ended (aborted, or stopped to wait for charging), in the dock
  // frame: the truth and the controller's estimate, to tell control error from estimate error.
  bool first_approach_aborted = false;
  Pose2 first_end_truth, first_end_estimate;
};

DockingTrialResult run_docking_trial(const DockingTrialSetup& setup, std::uint64_t seed);

}  // namespace swath::sim
