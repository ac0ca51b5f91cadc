#include "sim/camera/docking_trials.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "executor/dock_marker/aruco_detector.hpp"
#include "sim/camera/rear_camera_renderer.hpp"

namespace swath::sim {

DockingTrialResult run_docking_trial(const DockingTrialSetup& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto& g = s.params.geometry;
  const Pose2 dock_world{25.0, 40.0, 2.2};
  const Pose2 staging = exec::pose_compose(dock_world, {g.docked_offset_m + s.params.staging_distance_m, 0, 0});

  // A start anywhere in the disc around staging, heading within the bound.
  double ox = 0, oy = 0;
  do {
    ox = uni(rng);
    oy = uni(rng);
  } while (ox * ox + oy * oy > 1.0);
  Pose2 truth = exec::pose_compose(staging, {ox * s.max_start_offset_m, oy * s.max_start_offset_m,
                                             uni(rng) * s.max_start_yaw_rad});
  Pose2 odom = truth;  // the odometry frame starts on the world frame
  const Pose2 prior = exec::pose_compose(dock_world, {gauss(rng) * s.prior_error_m, gauss(rng) * s.prior_error_m,
                                                      gauss(rng) * s.prior_error_rad});
  const double scale = 1.0 + s.odom_scale_error * uni(rng);

  CameraNoise noise;
  noise.seed = seed;
  RearCameraRenderer camera(s.params.camera, g, dock_world, noise);
  dock::ArucoDockDetector detector(s.params.camera, g);
  exec::DockingController ctl(s.params);
  const double dt = 0.05;
  ctl.start(0.0, prior);

  double v = 0, w = 0, next_frame_s = 0;
  DockingTrialResult out;
  bool first_end_seen = false;
  bool bumped = false;
  for (double t = 0; t < s.timeout_s; t += dt) {
    const Pose2 in_dock = exec::pose_relative(dock_world, truth);
    const bool charging = std::abs(in_dock.x_m - g.docked_offset_m) <= s.contact_along_m &&
                          std::abs(in_dock.y_m) <= s.contact_lateral_m &&
                          std::abs(in_dock.yaw_rad) <= s.contact_yaw_rad;
    exec::MarkerObservation obs;
    const exec::MarkerObservation* seen = nullptr;
    if (t >= next_frame_s) {
      next_frame_s += s.camera_period_s;
      const auto& px = camera.render(truth);
      if (detector.detect(t, camera.width(), camera.height(), px, obs, ctl.yaw_prior_in_dock(odom))) seen = &obs;
    }
    exec::VelocityCommand cmd;
    const exec::DockPhase before = ctl.phase();
    const exec::StepResult r = ctl.update(t, odom, charging, seen, cmd);
    if (before == exec::DockPhase::approaching && ctl.phase() != before && !first_end_seen) {
      first_end_seen = true;
      out.first_approach_aborted = ctl.phase() == exec::DockPhase::repositioning;
      out.first_end_truth = in_dock;
      out.first_end_estimate = ctl.robot_in_dock(odom);
    }
    if (s.trace && (ctl.phase() != before || std::fmod(t + 1e-9, 1.0) < dt)) {
      const Pose2 est = ctl.robot_in_dock(odom);
      std::fprintf(stderr, "t=%5.2f %-18s true(%.3f %.3f %.3f) est(%.3f %.3f %.3f) seen=%d cmd(%.3f %.3f)\n", t,
                   exec::to_string(ctl.phase()), in_dock.x_m, in_dock.y_m, in_dock.yaw_rad, est.x_m, est.y_m,
                   est.yaw_rad, seen != nullptr, cmd.v_mps, cmd.w_radps);
    }
    if (r != exec::StepResult::running) {
      out.success = r == exec::StepResult::succeeded && charging;
      out.duration_s = t;
      out.final_lateral_m = in_dock.y_m;
      out.final_yaw_rad = in_dock.yaw_rad;
      break;
    }
    // Motor limits, then the move; the dock's back stop blocks travel past the plate.
    v += std::clamp(cmd.v_mps - v, -0.5 * dt, 0.5 * dt);
    w += std::clamp(cmd.w_radps - w, -2.0 * dt, 2.0 * dt);
    const Pose2 step{v * dt, 0.0, w * dt};
    const Pose2 next = exec::pose_compose(truth, step);
    if (exec::pose_relative(dock_world, next).x_m < g.docked_offset_m - 0.01 &&
        std::abs(exec::pose_relative(dock_world, next).y_m) < 0.3) {
      v = 0;  // against the stop: the wheels slip, odometry still counts a little
      odom = exec::pose_compose(odom, {0.002 * (cmd.v_mps < 0 ? -1 : 1), 0, 0});
      continue;
    }
    truth = next;
    odom = exec::pose_compose(odom, {step.x_m * scale, 0.0, step.yaw_rad * scale});
    if (!bumped && s.bump_yaw_rad != 0.0 &&
        exec::pose_relative(dock_world, truth).x_m - g.docked_offset_m < s.bump_at_remaining_m) {
      bumped = true;
      truth.yaw_rad = wrap_angle_rad(truth.yaw_rad + s.bump_yaw_rad);
      odom.yaw_rad = wrap_angle_rad(odom.yaw_rad + s.bump_yaw_rad);
    }
  }
  out.attempts = ctl.attempts();
  return out;
}

}  // namespace swath::sim
