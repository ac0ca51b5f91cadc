// Test and benchmark kit for the navigation stack: a unicycle robot, a 2D world of boxes and
// (possibly moving) circles, a ray-cast LiDAR, and a boustrophedon route builder. Small on
// purpose; the full simulator lives in sim/.
#pragma once

#include <functional>
#include <vector>

#include "executor/costmap/lidar.hpp"
#include "formats/geo/geometry.hpp"
#include "formats/route/route.hpp"

namespace swath::nav::testkit {

struct Box {
  Point2 min;
  Point2 max;
};

struct Disc {
  // Centre as a function of time (a pedestrian), radius.
  std::function<Point2(double t_s)> centre;
  double radius_m = 0.3;
};

struct World {
  std::vector<Box> boxes;
  std::vector<Disc> discs;
  std::vector<Ring> polygons;  // e.g. a route's known obstacles as mapped
  // Boxes present only while active(t) (e.g. removed after a while).
  std::vector<std::function<bool(double)>> box_active;

  bool box_on(std::size_t i, double t_s) const { return i >= box_active.size() || !box_active[i] || box_active[i](t_s); }
  // Distance from p to the nearest obstacle surface (negative inside).
  double clearance(Point2 p, double t_s) const;
  // Range along a ray from `from` in direction yaw, or max_range if nothing is hit.
  double cast(Point2 from, double yaw_rad, double max_range_m, double t_s) const;
};

struct LidarModel {
  int beams = 720;
  double max_range_m = 30.0;
  float z_m = 0.5f;
};

// A scan in the body frame of `pose` (no-return beams at max range, hit = false).
void scan(const World& world, const Pose2& pose, double t_s, const LidarModel& lidar,
          std::vector<exec::LidarPoint>& out);

// Unicycle: exact integration of (v, w) over dt.
Pose2 integrate(const Pose2& p, double v_mps, double w_radps, double dt_s);

// Boustrophedon over [x0, x0 + length] × [y0, y0 + n·spacing): swaths along x, waypoints every
// `step_m`, a link waypoint at the start of each next swath; boundary `margin_m` outside.
Route boustrophedon(Point2 corner, double length_m, int swaths, double spacing_m, double step_m,
                    double margin_m);

}  // namespace swath::nav::testkit
