#include "executor/control/regulated_pure_pursuit.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

const char* to_string(ControlStatus s) {
  switch (s) {
    case ControlStatus::following: return "following";
    case ControlStatus::rotating: return "rotating";
    case ControlStatus::obstacle_stop: return "obstacle_stop";
    case ControlStatus::collision_ahead: return "collision_ahead";
    case ControlStatus::invalid_path: return "invalid_path";
  }
  return "?";
}

RegulatedPurePursuit::RegulatedPurePursuit(const RppParams& params, const InflationParams& inflation)
    : params_(params),
      inflation_(inflation),
      rotate_to_heading_(params.rotate_to_heading_min_angle_rad, params.rotate_to_heading_stop_angle_rad) {}

void RegulatedPurePursuit::reset() {
  last_t_s_ = -1.0;
  last_v_ = 0.0;
  last_w_ = 0.0;
  rotate_to_heading_.reset();
  corner_done_ = {1e300, 1e300};
  turning_ = false;
}

double RegulatedPurePursuit::dt(double t_s) const {
  const double d = t_s - last_t_s_;
  return (last_t_s_ < 0.0 || !(d > 0.0) || d > 0.5) ? 0.05 : d;
}

ControlCommand RegulatedPurePursuit::finish(double t_s, double v, double w, ControlCommand cmd) {
  const double d = dt(t_s);
  v = std::clamp(v, last_v_ - params_.max_linear_decel_mps2 * d, last_v_ + params_.max_linear_accel_mps2 * d);
  w = std::clamp(w, last_w_ - params_.max_angular_accel_radps2 * d, last_w_ + params_.max_angular_accel_radps2 * d);
  cmd.v_mps = v;
  cmd.w_radps = w;
  last_v_ = v;
  last_w_ = w;
  last_t_s_ = t_s;
  return cmd;
}

// A collision ahead stops the robot at once, past the deceleration limits.
ControlCommand RegulatedPurePursuit::stop_for_collision(double t_s, ControlCommand cmd) {
  cmd.status = ControlStatus::collision_ahead;
  cmd.v_mps = 0.0;
  cmd.w_radps = 0.0;
  last_v_ = 0.0;
  last_w_ = 0.0;
  last_t_s_ = t_s;
  return cmd;
}

ControlCommand RegulatedPurePursuit::rotate(double t_s, double angle_error_rad, ControlStatus status) {
  ControlCommand cmd;
  cmd.status = status;
  return finish(t_s, 0.0,
                turn_rate_to(angle_error_rad, params_.rotate_to_heading_angular_vel_radps,
                             params_.max_angular_accel_radps2, dt(t_s)),
                cmd);
}

ControlCommand RegulatedPurePursuit::rotate_to(double t_s, const Pose2& pose, double yaw_target_rad) {
  return rotate(t_s, wrap_angle_rad(yaw_target_rad - pose.yaw_rad), ControlStatus::rotating);
}

CornerAhead RegulatedPurePursuit::corner_ahead(const PathToFollow& path, const PathProjection& at) const {
  if (!path.stop_at_corners) return CornerAhead{};
  return find_corner_ahead(path.points, at, corner_done_, params_.corner_angle_rad, params_.corner_reach_m);
}

// The turn at a planned corner starts where its arc does (corner_turn's start_m) and runs,
// latched, until the robot faces along the next segment, unless a re-plan removed the corner.
void RegulatedPurePursuit::latch_corner_turn(const PathToFollow& path, const CornerAhead& corner) {
  if (!path.stop_at_corners) turning_ = false;
  if (turning_ && !path_has_vertex(path.points, corner_at_)) turning_ = false;
  if (turning_ || corner.vertex == 0) return;
  const CornerTurn turn = corner_turn(params_, corner.turn_rad);
  if (!(corner.distance_m <= turn.start_m + params_.corner_reach_m)) return;
  const Point2 dout = path.points[corner.vertex + 1] - path.points[corner.vertex];
  turning_ = true;
  corner_at_ = path.points[corner.vertex];
  corner_yaw_rad_ = std::atan2(dout.y, dout.x);
  corner_turn_ = turn;
}

// On the corner's arc at its speed and turning rate (in place, the braking profile left the
// robot the speed that stops it on the vertex), the rate limited to stop on the next heading.
ControlCommand RegulatedPurePursuit::corner_turn_command(double t_s, double heading_error_rad, double remaining_m) {
  ControlCommand cmd;
  cmd.status = ControlStatus::rotating;
  cmd.carrot = corner_at_;
  cmd.free_distance_m = remaining_m;
  const double w_radps =
      turn_rate_to(heading_error_rad, corner_turn_.w_radps, params_.max_angular_accel_radps2, dt(t_s));
  return finish(t_s, corner_turn_.v_mps, w_radps, cmd);
}

double RegulatedPurePursuit::regulated_lookahead_m(const Cycle& cycle) const {
  const double velocity_scaled_m = std::clamp(std::abs(last_v_) * params_.lookahead_time_s,
                                              params_.min_lookahead_m, params_.max_lookahead_m);
  return curve_limited_lookahead(cycle.path.points, cycle.at, velocity_scaled_m, cycle.corner.vertex,
                                 params_.max_corner_cut_m, params_.min_lookahead_m);
}

namespace {

// Braking to the first blocked point, or to the path's end when the robot must stop there.
bool brakes_to_a_stop(const PathClearance& clearance, const PathToFollow& path) {
  return clearance.blocked || path.stop_at_end;
}

}  // namespace

// Regulated for curvature, proximity and the final approach, braked for a corner ahead and
// for a blocked point or the path's end (no minimum speed applies to braking, so the robot
// cannot creep into an obstacle).
double RegulatedPurePursuit::linear_speed(const Cycle& cycle, double curvature_1pm) const {
  const double obstacle_m = distance_from_cost(cycle.costmap.cost_at(cycle.pose.position()), inflation_);
  double v_mps = regulated_linear_speed(params_, curvature_1pm, obstacle_m);
  if (cycle.path.ends_at_final_goal) v_mps = approach_scaled_speed(params_, v_mps, cycle.at.remaining_m);
  if (cycle.corner.vertex != 0) {
    const CornerTurn turn = corner_turn(params_, cycle.corner.turn_rad);
    v_mps = std::min(v_mps, corner_braking_speed(params_, turn, cycle.corner.distance_m, dt(cycle.t_s)));
  }
  if (brakes_to_a_stop(cycle.clearance, cycle.path)) {
    v_mps = std::min(v_mps, obstacle_braking_speed(params_, cycle.clearance.free_m));
  }
  return v_mps;
}

// How far to check the commanded arc: what it covers in max_allowed_time_to_collision_s, but
// not past the carrot (beyond it the path, not this arc, is what the robot will drive: false
// "collision ahead" stalls otherwise, Nav2 #2766), nor past the point being braked for (the
// braking handles it), nor past a corner (the carrot's extension beyond it is not driven).
double RegulatedPurePursuit::arc_check_distance_m(const Cycle& cycle, double v_mps, double carrot_distance_m) const {
  double check_m = std::min(std::max(v_mps, last_v_) * params_.max_allowed_time_to_collision_s, carrot_distance_m);
  if (brakes_to_a_stop(cycle.clearance, cycle.path)) {
    check_m = std::min(check_m, cycle.clearance.free_m - 0.5 * params_.obstacle_stop_margin_m);
  }
  if (cycle.corner.vertex != 0) check_m = std::min(check_m, cycle.corner.distance_m);
  return check_m;
}

RegulatedPurePursuit::Steering RegulatedPurePursuit::steer(const Cycle& cycle, double lookahead_m) {
  Steering s;
  s.cmd.lookahead_m = lookahead_m;
  s.cmd.carrot = carrot_at(cycle.path.points, cycle.at, cycle.corner, lookahead_m);
  s.cmd.free_distance_m = cycle.clearance.free_m;
  const Point2 carrot = to_robot_frame(cycle.pose, s.cmd.carrot);
  s.carrot_angle_rad = std::atan2(carrot.y, carrot.x);
  if (rotate_to_heading_.update(s.carrot_angle_rad)) {
    s.cmd.status = ControlStatus::rotating;
    return s;
  }
  s.cmd.curvature_1pm = pursuit_curvature_1pm(carrot);
  const double v_mps = linear_speed(cycle, s.cmd.curvature_1pm);
  if (brakes_to_a_stop(cycle.clearance, cycle.path) && v_mps < kStandstill_mps) {
    s.cmd.status = ControlStatus::obstacle_stop;
    return s;
  }
  s.twist = follow_arc(v_mps, s.cmd.curvature_1pm, params_.max_angular_vel_radps);
  s.cmd.status = ControlStatus::following;
  const double check_m = arc_check_distance_m(cycle, s.twist.v_mps, std::sqrt(dot(carrot, carrot)));
  // Checked at 5 cm/s at least (only the last millimetres of braking are slower).
  s.clear = !arc_collides(cycle.costmap, cycle.pose, std::max(s.twist.v_mps, 0.05), s.twist.w_radps, check_m);
  return s;
}

ControlCommand RegulatedPurePursuit::compute(double t_s, const Pose2& pose, double v_now_mps,
                                             const PathToFollow& path, const Costmap2D& costmap) {
  if (last_t_s_ < 0.0) last_v_ = v_now_mps;
  if (path.points.size() < 2) {
    ControlCommand cmd;
    cmd.status = ControlStatus::invalid_path;
    return finish(t_s, 0.0, 0.0, cmd);
  }
  const PathProjection at = project_onto_path(path.points, pose.position());
  CornerAhead corner = corner_ahead(path, at);
  latch_corner_turn(path, corner);
  if (turning_) {
    rotate_to_heading_.reset();  // the corner's turn, not the carrot's bearing, turns the robot
    const double err_rad = wrap_angle_rad(corner_yaw_rad_ - pose.yaw_rad);
    if (std::abs(err_rad) > params_.corner_heading_tol_rad) return corner_turn_command(t_s, err_rad, at.remaining_m);
    turning_ = false;
    corner_done_ = corner_at_;
    corner = corner_ahead(path, at);
  }

  const Cycle cycle{t_s, pose, path, costmap, at, corner,
                    clearance_along_path(path.points, at, pose.position(), costmap)};
  // The first try uses the regulated look-ahead; a blocked arc is retried once with the
  // shortest one (it cuts the corner least).
  const double lookahead_m = regulated_lookahead_m(cycle);
  Steering s = steer(cycle, lookahead_m);
  if (!s.clear && lookahead_m > params_.min_lookahead_m) s = steer(cycle, params_.min_lookahead_m);
  if (s.cmd.status == ControlStatus::rotating) {
    ControlCommand r = rotate(t_s, s.carrot_angle_rad, ControlStatus::rotating);
    r.lookahead_m = s.cmd.lookahead_m;
    r.carrot = s.cmd.carrot;
    r.free_distance_m = s.cmd.free_distance_m;
    return r;
  }
  if (!s.clear && turns_onto_clear_path(cycle, s)) {
    // The path is clear but the arc towards the carrot cuts into the inflated zone beside it
    // (the robot lies off the path in a narrow gap). Turning in place sweeps nothing new for a
    // round footprint; facing the carrot, the arc straightens onto the path. The robot brakes
    // at once, as for a collision, and turns from standstill.
    last_v_ = 0.0;
    ControlCommand r = rotate(t_s, s.carrot_angle_rad, ControlStatus::rotating);
    r.lookahead_m = s.cmd.lookahead_m;
    r.carrot = s.cmd.carrot;
    r.free_distance_m = s.cmd.free_distance_m;
    return r;
  }
  if (!s.clear) return stop_for_collision(t_s, s.cmd);
  return finish(t_s, s.twist.v_mps, s.twist.w_radps, s.cmd);
}

bool RegulatedPurePursuit::turns_onto_clear_path(const Cycle& cycle, const Steering& s) const {
  const bool path_clear = !cycle.clearance.blocked || cycle.clearance.free_m > params_.min_lookahead_m;
  return path_clear && std::abs(s.carrot_angle_rad) > params_.aligned_for_arc_rad;
}

}  // namespace swath::nav
