// Regulated Pure Pursuit (Macenski et al. 2023) for a differential-drive robot, with the
// fixes for the failure modes Nav2 users hit (FACTS.md):
// - the carrot is searched forward from the nearest path point by arc length and, near the
//   path end, extended along the last segment, so it never jumps behind the robot (#4266) and
//   the curvature does not blow up at the goal (#3081);
// - rotate-to-heading has hysteresis (start > 0.785 rad, stop < 0.35 rad) so it does not
//   alternate with driving (#5166);
// - the collision check runs along the commanded arc only up to the carrot (not 1 s into a
//   turn the path does not take), and the robot brakes to the first blocked path point with
//   v ≤ √(2·a·s) instead of creeping at a minimum speed into it (#2766, #3115, #5595);
// - on a path that asks for it (the route itself), a vertex turning more than corner_angle_rad
//   is a planned corner, not a surprise: the carrot never passes it and no curvature regulation
//   applies; the robot turns on an arc of corner_turn_radius_m tangent to both segments at the
//   nominal speed, entered at its tangent point (early by half the turning rate's build-up), so
//   the leg is driven straight to there; a sharper corner (or radius 0) is driven onto, braking
//   at the deceleration limit, and turned in place, sweeping the disk the plan assumes there.
// compute() is allocation-free and never throws. It composes the parts, each tested on its own:
// path handling (path_handling.hpp), speed regulation and the corner turn (regulation.hpp),
// rotate-to-heading (rotate_to_heading.hpp) and the collision checker (collision_checker.hpp).
#pragma once

#include <cstdint>
#include <span>

#include "executor/control/collision_checker.hpp"
#include "executor/control/path_handling.hpp"
#include "executor/control/regulation.hpp"
#include "executor/control/rotate_to_heading.hpp"
#include "executor/control/rpp_params.hpp"
#include "executor/costmap/costmap.hpp"
#include "formats/geo/geometry.hpp"

namespace swath::nav {

enum class ControlStatus : std::uint8_t {
  following,         // driving along the path
  rotating,          // turning in place towards the carrot, the goal heading or a corner's
                     // next segment
  obstacle_stop,     // stopped: the path ahead is blocked within the stop margin
  collision_ahead,   // the commanded arc or the robot's own cell is in collision: stopped
  invalid_path,      // fewer than 2 points
};
const char* to_string(ControlStatus s);

struct ControlCommand {
  double v_mps = 0.0;
  double w_radps = 0.0;
  ControlStatus status = ControlStatus::invalid_path;
  double lookahead_m = 0.0;
  double curvature_1pm = 0.0;
  Point2 carrot;  // world
  double free_distance_m = 0.0;  // arc length to the first blocked path point (or path end)
};

struct PathToFollow {
  std::span<const Point2> points;  // world, starting near the robot
  bool ends_at_final_goal = false;  // enables approach scaling
  // The path ends short of where the robot must go (a goal beyond it is unreachable): brake
  // to a stop at its end like at a blocked point, instead of running off it.
  bool stop_at_end = false;
  // Stop at each corner vertex and turn in place there (the route; a planned, smoothed path
  // has no corners to keep).
  bool stop_at_corners = false;
};

class RegulatedPurePursuit {
 public:
  RegulatedPurePursuit(const RppParams& params, const InflationParams& costmap_inflation);
  // The costmap is the one the path was planned on (combined local + global).
  ControlCommand compute(double t_s, const Pose2& pose, double v_now_mps, const PathToFollow& path,
                         const Costmap2D& costmap);
  // Turn in place towards yaw_target_rad (goal heading at the final goal).
  ControlCommand rotate_to(double t_s, const Pose2& pose, double yaw_target_rad);
  // Forget the last command (after a stop commanded by someone else, e.g. a recovery).
  void reset();
  const RppParams& params() const { return params_; }

 private:
  // What one cycle of compute() steers by.
  struct Cycle {
    double t_s;
    const Pose2& pose;
    const PathToFollow& path;
    const Costmap2D& costmap;
    PathProjection at;
    CornerAhead corner;
    PathClearance clearance;
  };
  // The command towards the carrot at one look-ahead distance, before the acceleration limits.
  struct Steering {
    ControlCommand cmd;             // status, look-ahead, carrot, curvature, free distance
    Twist twist;                    // following: the regulated speed on the arc to the carrot
    double carrot_angle_rad = 0.0;  // rotating: the carrot's bearing to turn by
    bool clear = true;              // the commanded arc is free of obstacles
  };

  double dt(double t_s) const;
  ControlCommand rotate(double t_s, double angle_error_rad, ControlStatus status);
  ControlCommand finish(double t_s, double v, double w, ControlCommand cmd);
  ControlCommand stop_for_collision(double t_s, ControlCommand cmd);
  CornerAhead corner_ahead(const PathToFollow& path, const PathProjection& at) const;
  void latch_corner_turn(const PathToFollow& path, const CornerAhead& corner);
  ControlCommand corner_turn_command(double t_s, double heading_error_rad, double remaining_m);
  double regulated_lookahead_m(const Cycle& cycle) const;
  Steering steer(const Cycle& cycle, double lookahead_m);
  double linear_speed(const Cycle& cycle, double curvature_1pm) const;
  double arc_check_distance_m(const Cycle& cycle, double v_mps, double carrot_distance_m) const;
  bool turns_onto_clear_path(const Cycle& cycle, const Steering& s) const;

  RppParams params_;
  InflationParams inflation_;
  double last_t_s_ = -1.0;
  double last_v_ = 0.0;
  double last_w_ = 0.0;
  RotateToHeading rotate_to_heading_;
  // The corner vertex turned at last: driven on from, not stopped at again.
  Point2 corner_done_{1e300, 1e300};
  bool turning_ = false;  // turning at corner_at_ towards corner_yaw_rad_
  Point2 corner_at_;
  double corner_yaw_rad_ = 0.0;
  CornerTurn corner_turn_;
};

}  // namespace swath::nav
