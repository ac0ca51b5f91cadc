// Recovery motions (Spin, BackUp) and undocking drive without the planner and the controller's
// collision check, so, as Nav2's behaviours do, each checks the stretch of its own motion ahead
// on the combined (global + local) costmap and fails instead of driving into an obstacle.
//
// The footprint is the route's circle (costmaps inflated by its radius), so the robot centre's
// cell decides: 253 inscribed means the body touches an obstacle, 254 lethal / 255 unknown that
// it overlaps one or leaves the map. A robot already touching an obstacle (the usual reason for
// a recovery, or the dock wall when undocking) may still move away from it, but never onto a
// lethal cell; one in free space may not move onto an inscribed one.
#pragma once

#include <cstdint>
#include <limits>

#include "executor/costmap/costmap.hpp"
#include "executor/mission/docking/docking_controller.hpp"
#include "formats/geo/geometry.hpp"

namespace swath::nav {

// True when moving the robot centre from a cell of cost `from` onto one of cost `to` drives the
// body into an obstacle (the rule above).
inline bool drives_into_obstacle(std::uint8_t from, std::uint8_t to) {
  return to >= kCostLethal || (impassable(to) && !impassable(from));
}

class MotionGuard {
 public:
  // Nav2's behaviours simulate 2 s ahead.
  MotionGuard(const Costmap2D& global, const Costmap2D& local, double simulate_ahead_s = 2.0)
      : global_(global), local_(local), simulate_ahead_s_(simulate_ahead_s) {}
  std::uint8_t cost_at(Point2 p) const { return combined_cost_at(global_, local_, p); }
  // Whether holding (v, w) from map_pose for the simulate-ahead time, or until max_distance_m
  // is travelled, keeps the footprint off obstacles. Turning in place needs a body clear of
  // obstacles (the real body is not the circle).
  bool safe(const Pose2& map_pose, double v_mps, double w_radps,
            double max_distance_m = std::numeric_limits<double>::infinity()) const;

 private:
  const Costmap2D& global_;
  const Costmap2D& local_;
  double simulate_ahead_s_;
};

struct SpinParams {
  double speed_radps = 0.5;
};

// Turns in place by |angle| (sign = direction), measured from odometry.
class SpinRecovery {
 public:
  explicit SpinRecovery(const SpinParams& p = {}) : p_(p) {}
  void start(double t_s, const Pose2& odom, double angle_rad);
  exec::StepResult update(double t_s, const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                          exec::VelocityCommand& cmd);

 private:
  SpinParams p_;
  double angle_rad_ = 0.0, turned_rad_ = 0.0, last_yaw_rad_ = 0.0, t0_s_ = 0.0;
};

// Reverses straight by distance_m at speed_mps, measured from odometry.
class BackUpRecovery {
 public:
  void start(double t_s, const Pose2& odom, double distance_m, double speed_mps);
  exec::StepResult update(double t_s, const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                          exec::VelocityCommand& cmd);

 private:
  Pose2 from_;
  double distance_m_ = 0.0, speed_mps_ = 0.0, t0_s_ = 0.0;
};

// Undocking with its exit checked: the UndockController's command, refused (failed, wheels
// stopped) when it would drive into an obstacle.
class GuardedUndock {
 public:
  explicit GuardedUndock(const exec::DockingParams& p) : undock_(p) {}
  void start(const Pose2& dock_in_odom) { undock_.start(dock_in_odom); }
  exec::StepResult update(const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                          exec::VelocityCommand& cmd) const;

 private:
  exec::UndockController undock_;
};

}  // namespace swath::nav
