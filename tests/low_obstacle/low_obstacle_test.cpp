// A 0.2 m box (a bag, a sprinkler head) on the robot's path: the Mid-360-like simulated LiDAR
// sees it only from 2.0-2.85 m (its -7 deg ring), nearer every beam passes over it. The local
// costmap keeps it and the stop zone counts the remembered cells, so the robot stops before it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "executor/costmap/costmap.hpp"
#include "executor/mission/safety/safety_monitor.hpp"
#include "sim/sensors/lidar_model.hpp"

namespace swath {
namespace {

struct Drive {
  bool stopped = false;
  double min_clearance_m = 1e9;  // footprint edge to the box's face
};

// Straight east at 0.4 m/s from x = 0 towards a box whose face is at x = 6; the stop zone's
// fault brakes at the zone's 0.8 m/s^2 after one cycle. `remember`: hand the costmap's
// blind-zone cells to the stop zone as the executor does.
Drive drive_at_low_box(bool remember) {
  Route r;
  r.boundary = {{-20, -20}, {40, -20}, {40, 20}, {-20, 20}};
  sim::Scenario sc;
  sim::Box box;
  box.at.p = Point2{6.15, 0.0};
  box.length_m = box.width_m = 0.3;
  box.height_m = 0.2;
  sc.boxes.push_back(box);
  const sim::World world(r, sc);
  sim::LidarParams lp;
  lp.sensor_x_m = 0.30;
  lp.sensor_z_m = 0.45;
  sim::LidarModel lidar(world, lp, 5);
  nav::LocalCostmapParams cp;
  cp.sensor_offset_m = {0.30, 0.0};
  cp.sensor_z_m = 0.45;
  nav::LocalCostmap local(cp);
  exec::SafetyMonitor safety({}, r.boundary);
  const double reach_m = safety.stop_zone_reach_m(0.4);
  std::vector<Point2> near, remembered(4096);
  Pose2 pose{0.0, 0.0, 0.0};
  double v = 0.4;
  Drive d;
  const double dt = 0.05;
  for (double t = 0.0; t < 30.0; t += dt) {
    const bool scan_due = std::fmod(t + 1e-9, sim::LidarModel::kPeriod_s) < dt * 0.5;
    if (scan_due) {
      const auto pts = lidar.scan(t, pose);
      local.update(t, pose, pts);
      near.clear();
      for (const auto& q : pts) {
        if (!q.hit || q.z_m < cp.min_obstacle_z_m || q.z_m > cp.max_obstacle_z_m) continue;
        if (std::hypot(q.x_m, q.y_m) < reach_m) near.push_back({q.x_m, q.y_m});
      }
    }
    exec::SafetyInputs in;
    in.t_s = t;
    in.pose = pose;
    in.position_within_allowance = in.heading_within_allowance = true;
    in.last_gnss_s = in.last_lidar_s = in.last_base_s = t;
    in.obstacle_points = near;
    const std::size_t n = remember ? local.blind_zone_obstacles(pose, reach_m, remembered) : 0;
    in.remembered_points = std::span<const Point2>(remembered.data(), n);
    in.v_mps = v;
    if (safety.update(in) & exec::kFaultStopZone) d.stopped = true;
    if (d.stopped) v = std::max(0.0, v - 0.8 * dt);
    pose.x_m += v * dt;
    d.min_clearance_m = std::min(d.min_clearance_m, 6.0 - pose.x_m - 0.60);
    if (d.stopped && v == 0.0) break;
  }
  return d;
}

TEST(LowObstacle, RememberedBelowTheFieldOfViewTheRobotStopsBeforeIt) {
  const Drive d = drive_at_low_box(true);
  EXPECT_TRUE(d.stopped);
  EXPECT_GT(d.min_clearance_m, 0.0);
  // The current scan alone never shows it inside the zone: the robot would drive into it.
  const Drive blind = drive_at_low_box(false);
  EXPECT_LT(blind.min_clearance_m, 0.0);
}

}  // namespace
}  // namespace swath
