// Parameters of the Regulated Pure Pursuit controller (executor/control), shared by the
// controller and its parts (path handling, regulation, rotate-to-heading, collision checker).
#pragma once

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
  // A colliding arc on a clear path turns the robot in place towards the carrot until the
  // carrot's bearing is below this: at the shortest lookahead (0.3 m) the remaining arc then
  // departs from the straight line by about one 5 cm costmap cell over the 0.4 m checked.
  double aligned_for_arc_rad = 0.1;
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

}  // namespace swath::nav
