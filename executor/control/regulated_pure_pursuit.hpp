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
// compute() is allocation-free and never throws.
#pragma once

#include <cstdint>
#include <span>

#include "executor/costmap/costmap.hpp"
#include "formats/geo/geometry.hpp"

namespace swath::nav {

// Defaults: Nav2's where our robot does not differ; speeds for the nominal 0.4 m/s.
// Mapped 1:1 to robot.toml [controller] keys of the same names.
struct RppParams {
  double desired_linear_vel_mps = 0.4;
  double lookahead_time_s = 1.5;       // velocity-scaled lookahead = |v|·t, clamped:
  double min_lookahead_m = 0.3;
  double max_lookahead_m = 0.9;
  // Shorten the lookahead on tight path curves so the robot cuts them by at most this much.
  double max_corner_cut_m = 0.05;
  double rotate_to_heading_min_angle_rad = 0.785;
  double rotate_to_heading_stop_angle_rad = 0.35;  // hysteresis: stop turning in place below
  // Turning and acceleration limits inside what the base allows (wheels 1.5 m/s and 1.5 m/s²,
  // track 0.6 m: 5 rad/s, 5 rad/s² in place): corners cost little time over the polyline.
  double rotate_to_heading_angular_vel_radps = 3.0;
  double max_angular_accel_radps2 = 4.5;
  double max_angular_vel_radps = 3.0;
  double max_linear_accel_mps2 = 1.0;
  double max_linear_decel_mps2 = 1.0;
  double regulated_linear_scaling_min_radius_m = 0.9;
  double regulated_linear_scaling_min_speed_mps = 0.15;  // Nav2 0.25 with 0.5 m/s desired
  // Proximity regulation: below this distance to an obstacle (from the robot cell's cost)
  // v ← v · gain · d / dist. Nav2's 0.6 m is our footprint radius, so it starts a bit wider.
  double cost_scaling_dist_m = 0.75;
  double cost_scaling_gain = 1.0;
  double approach_velocity_scaling_dist_m = 0.6;
  double min_approach_linear_velocity_mps = 0.05;
  double max_allowed_time_to_collision_s = 1.0;
  // Braking to the first blocked point along the path: stop this far (arc length) before it.
  double obstacle_stop_margin_m = 0.25;
  double obstacle_decel_mps2 = 0.5;
  // Corners of a path with stop_at_corners: a vertex whose heading change exceeds this angle.
  double corner_angle_rad = 0.785;
  double corner_reach_m = 0.04;            // the vertex counts as reached this close (arc length)
  double corner_heading_tol_rad = 0.05;    // turn until the next segment's heading is this close
  // 0: stop on the vertex and turn in place; > 0: turn on an arc of this radius tangent to both
  // segments, at the nominal speed (at most radius × max_angular_vel) and the turning rate that
  // speed needs on that radius (it cuts the vertex by r·(1/cos(θ/2) − 1)).
  double corner_turn_radius_m = 0.3;
  // Sharper than this (110°) the radius shrinks so the arc cuts the vertex no more than at
  // this angle; sharper than corner_in_place_angle_rad (a near-reversal, whose legs run a few
  // cm apart) the corner is driven onto and turned in place.
  double corner_arc_max_angle_rad = 1.92;
  double corner_in_place_angle_rad = 2.62;  // 150°
};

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
  double dt(double t_s) const;
  ControlCommand rotate(double t_s, double angle_error_rad, ControlStatus status);
  ControlCommand finish(double t_s, double v, double w, ControlCommand cmd);
  bool arc_collides(const Pose2& pose, double v, double w, double max_dist_m,
                    const Costmap2D& costmap) const;

  RppParams params_;
  InflationParams inflation_;
  double last_t_s_ = -1.0;
  double last_v_ = 0.0;
  double last_w_ = 0.0;
  bool rotating_ = false;
  // The corner vertex turned at last: driven on from, not stopped at again.
  Point2 corner_done_{1e300, 1e300};
  bool turning_ = false;  // turning at corner_at_ towards corner_yaw_rad_
  Point2 corner_at_;
  double corner_yaw_rad_ = 0.0;
  double corner_turn_v_mps_ = 0.0;
  double corner_turn_w_radps_ = 0.0;
};

}  // namespace swath::nav
