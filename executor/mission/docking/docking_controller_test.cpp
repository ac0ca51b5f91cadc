// The docking controller without a camera: marker observations computed from the true pose.
#include "executor/mission/docking/docking_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace swath::exec {
namespace {

// What the detector reports for a robot at `r` in the dock frame (odometry = dock frame).
MarkerObservation observe(const DockingParams& p, const Pose2& r, double t_s) {
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const double cam_x = r.x_m + c * p.camera.x_m - s * p.camera.y_m;
  const double cam_y = r.y_m + s * p.camera.x_m + c * p.camera.y_m;
  // The inverse of DockingController::fuse's camera-in-D relation.
  const double a = -p.geometry.marker_behind_plate_m - cam_x, b = -cam_y;
  MarkerObservation m;
  m.t_s = t_s;
  m.robot_in_dock = r;
  m.marker_x_m = -s * a + c * b;
  m.marker_z_m = -c * a - s * b;
  m.marker_y_m = p.camera.z_m - p.geometry.marker_height_m;
  m.range_m = std::hypot(a, b, m.marker_y_m);
  return m;
}

struct DockingRun {
  double max_reverse_mps = 0.0;
  bool docked = false;
};

// From staging, slightly off the axis, reversing onto the plate; charging once on it.
DockingRun dock_from_staging(const DockingParams& p) {
  DockingController d(p);
  Pose2 r{p.geometry.docked_offset_m + p.staging_distance_m, 0.02, 0.03};
  d.start(0.0, {0.0, 0.0, 0.0});
  DockingRun run;
  for (double t = 0.0; t < 60.0; t += 0.05) {
    const MarkerObservation m = observe(p, r, t);
    const bool charging = r.x_m < p.geometry.docked_offset_m + 0.01;
    VelocityCommand cmd;
    const StepResult res = d.update(t, r, charging, &m, cmd);
    if (res == StepResult::succeeded) {
      run.docked = true;
      break;
    }
    if (res == StepResult::failed) break;
    if (cmd.v_mps < 0.0) run.max_reverse_mps = std::max(run.max_reverse_mps, -cmd.v_mps);
    r = {r.x_m + cmd.v_mps * 0.05 * std::cos(r.yaw_rad), r.y_m + cmd.v_mps * 0.05 * std::sin(r.yaw_rad),
         wrap_angle_rad(r.yaw_rad + cmd.w_radps * 0.05)};
  }
  return run;
}

// However fast the approach is allowed to be, the reverse speed stays where the robot stops
// within the gap between its docked rear and the dock's wall: v·T + v²/(2a) <= 0.05 m.
TEST(Docking, ReverseApproachStopsWithinTheWallGap) {
  DockingParams p;
  p.max_speed_mps = 0.5;
  const double cap = docking_speed_cap_mps(p);
  EXPECT_LT(cap, p.max_speed_mps);
  EXPECT_NEAR(stopping_distance_m(cap, p.stop_latency_s, p.stop_decel_mps2), p.reverse_stop_distance_m, 1e-12);
  const DockingRun run = dock_from_staging(p);
  EXPECT_TRUE(run.docked);
  EXPECT_GT(run.max_reverse_mps, 0.5 * cap);  // it did reverse
  EXPECT_LE(run.max_reverse_mps, cap + 1e-12);
  // The defaults are within the cap already.
  EXPECT_EQ(docking_speed_cap_mps(DockingParams{}), DockingParams{}.max_speed_mps);
}

TEST(Docking, DockBodyIsTheWallBehindThePlate) {
  DockGeometry g;
  const DockBody b = dock_body(g);
  EXPECT_EQ(b.front_x_m, -g.marker_behind_plate_m);
  EXPECT_EQ(b.back_x_m, -g.marker_behind_plate_m - g.wall_depth_m);
  EXPECT_EQ(b.half_width_m, 0.5 * g.wall_width_m);
  EXPECT_FALSE(b.empty());
}

}  // namespace
}  // namespace swath::exec
