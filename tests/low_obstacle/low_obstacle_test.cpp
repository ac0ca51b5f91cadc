// A 0.2 m box (a bag, a sprinkler head) on the robot's path: the Mid-360-like simulated LiDAR
// sees it only from 2.0-2.85 m (its -7 deg ring), nearer every beam passes over it. The local
// costmap keeps it and the stop zone counts the remembered cells, so the robot stops before it.
// And a person beside the path: standing (the costmap's cells held static) they do not hold the
// robot; stepping towards the path they stop it within ISO 13855's K·T.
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
  bool reached = false;          // got to the end of the drive
  double stop_x_m = 1e9;         // where the first stop came
};

// Straight east at 0.4 m/s from x = 0 along y = 0 through `sc`'s world until x = `until_x_m`;
// the stop zone's fault brakes at the zone's 0.8 m/s^2 after one cycle. `remember`: hand the
// costmap's blind-zone cells to the stop zone as the executor does; `ages`: and each point's
// occupancy age (occupied_near_since_s), so points held static_after_s get only the robot's zone.
// `face_x_m`: the clearance reported is the footprint edge's to x = face_x_m. `resume`: drive
// on at 0.8 m/s^2 once the stop has cleared (the executor's restart), else stay stopped.
Drive drive_east(const sim::Scenario& sc, double until_x_m, bool remember, bool ages, double face_x_m, bool resume) {
  Route r;
  r.boundary = {{-20, -20}, {40, -20}, {40, 20}, {-20, 20}};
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
  std::vector<double> near_since, remembered_since(remembered.size());
  Pose2 pose{0.0, 0.0, 0.0};
  double v = 0.4;
  Drive d;
  const double dt = 0.05;
  for (double t = 0.0; t < 40.0 && pose.x_m < until_x_m; t += dt) {
    const bool scan_due = std::fmod(t + 1e-9, sim::LidarModel::kPeriod_s) < dt * 0.5;
    if (scan_due) {
      const auto pts = lidar.scan(t, pose);
      local.update(t, pose, pts);
      near.clear();
      for (const auto& q : pts) {
        if (!q.hit || q.z_m < cp.min_obstacle_z_m || q.z_m > cp.max_obstacle_z_m) continue;
        if (std::hypot(q.x_m, q.y_m) < reach_m) near.push_back({q.x_m, q.y_m});
      }
      near_since.assign(near.size(), nav::LocalCostmap::kNotOccupied);
      if (ages) local.occupied_near_since_s(pose, near, near_since);
    }
    exec::SafetyInputs in;
    in.t_s = t;
    in.pose = pose;
    in.position_within_allowance = in.heading_within_allowance = true;
    in.last_gnss_s = in.last_lidar_s = in.last_base_s = t;
    in.obstacle_points = near;
    in.obstacle_occupied_since_s = near_since;
    const std::size_t n = remember ? local.blind_zone_obstacles(pose, reach_m, remembered, remembered_since) : 0;
    in.remembered_points = std::span<const Point2>(remembered.data(), n);
    if (ages) in.remembered_occupied_since_s = std::span<const double>(remembered_since.data(), n);
    in.v_mps = v;
    const bool stop = (safety.update(in) & exec::kFaultStopZone) != 0;
    if (stop && !d.stopped) d.stop_x_m = pose.x_m;
    d.stopped = d.stopped || stop;
    if (stop || (d.stopped && !resume)) {
      v = std::max(0.0, v - 0.8 * dt);
    } else {
      v = std::min(0.4, v + 0.8 * dt);
    }
    pose.x_m += v * dt;
    d.min_clearance_m = std::min(d.min_clearance_m, face_x_m - pose.x_m - 0.60);
    if (d.stopped && !resume && v == 0.0) break;
  }
  d.reached = pose.x_m >= until_x_m;
  return d;
}

// Towards a 0.2 m box whose face is at x = 6.
Drive drive_at_low_box(bool remember) {
  sim::Scenario sc;
  sim::Box box;
  box.at.p = Point2{6.15, 0.0};
  box.length_m = box.width_m = 0.3;
  box.height_m = 0.2;
  sc.boxes.push_back(box);
  return drive_east(sc, 1e9, remember, true, 6.0, false);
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

namespace swath {
namespace {

// A person 1.05 m left of the path (their near side 0.75 m from it: outside the robot's own
// 0.62 m zone, inside ISO 13855's K·T of 1.07 m at 0.4 m/s), standing or walking towards it.
sim::Scenario person_beside_the_path(double start_walking_s) {
  sim::Scenario sc;
  sim::Pedestrian p;
  p.path = {sim::Place{Point2{4.0, 1.05}, {}, {}}, sim::Place{Point2{4.0, -3.0}, {}, {}}};
  p.speed_mps = 1.6;
  p.radius_m = 0.3;
  p.start_s = start_walking_s;
  p.loop = false;
  sc.pedestrians.push_back(p);
  return sc;
}

// A person standing beside the path (seen, and static, long before the robot is near) does
// not hold the robot: a stop for the parts of them coming into view as it passes clears and it
// drives on. Without the occupancy age every hit may walk and the standing person holds it for
// good. A person stepping towards the path as the robot comes by stops it.
TEST(WalkingPerson, StandingBesideThePathDoesNotHoldTheRobotWalkingTowardsItStopsIt) {
  const Drive standing = drive_east(person_beside_the_path(1e9), 8.0, true, true, 1e9, true);
  EXPECT_TRUE(standing.reached);
  EXPECT_FALSE(drive_east(person_beside_the_path(1e9), 8.0, true, false, 1e9, true).reached);
  // Steps off towards the path when the robot is 1.5 m short of them (x = 2.5): new cells
  // within K·T, the robot stops at once, before they reach its own zone (from x = 2.9 on).
  const Drive walking = drive_east(person_beside_the_path(2.5 / 0.4), 8.0, true, true, 1e9, false);
  EXPECT_TRUE(walking.stopped);
  EXPECT_LT(walking.stop_x_m, 2.65);
}

}  // namespace
}  // namespace swath
