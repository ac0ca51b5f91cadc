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
    : params_(params), inflation_(inflation) {}

void RegulatedPurePursuit::reset() {
  last_t_s_ = -1.0;
  last_v_ = 0.0;
  last_w_ = 0.0;
  rotating_ = false;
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

ControlCommand RegulatedPurePursuit::rotate(double t_s, double angle_error_rad, ControlStatus status) {
  // Fastest turn that can still stop at the target: ω ≤ √(2·a·|Δθ|).
  const double w_mag = std::min(params_.rotate_to_heading_angular_vel_radps,
                                std::sqrt(2.0 * params_.max_angular_accel_radps2 * std::abs(angle_error_rad)));
  ControlCommand cmd;
  cmd.status = status;
  return finish(t_s, 0.0, std::copysign(w_mag, angle_error_rad), cmd);
}

ControlCommand RegulatedPurePursuit::rotate_to(double t_s, const Pose2& pose, double yaw_target_rad) {
  return rotate(t_s, wrap_angle_rad(yaw_target_rad - pose.yaw_rad), ControlStatus::rotating);
}

bool RegulatedPurePursuit::arc_collides(const Pose2& pose, double v, double w, double max_dist_m,
                                        const Costmap2D& costmap) const {
  if (std::abs(v) < 1e-6) return false;  // turning in place: a circular robot sweeps nothing new
  const bool escaping = impassable(costmap.cost_at(pose.position()));
  const double step = costmap.resolution_m();
  const double dt = step / std::abs(v);
  Pose2 p = pose;
  for (double s = step; s <= max_dist_m + 1e-9; s += step) {
    p.x_m += v * dt * std::cos(p.yaw_rad);
    p.y_m += v * dt * std::sin(p.yaw_rad);
    p.yaw_rad += w * dt;
    const std::uint8_t c = costmap.cost_at(p.position());
    // Already overlapping an obstacle (it came to us): only moving the centre into one is refused.
    if (escaping ? c >= kCostLethal : impassable(c)) return true;
  }
  return false;
}

ControlCommand RegulatedPurePursuit::compute(double t_s, const Pose2& pose, double v_now_mps,
                                             const PathToFollow& path, const Costmap2D& costmap) {
  if (last_t_s_ < 0.0) last_v_ = v_now_mps;
  const auto pts = path.points;
  if (pts.size() < 2) {
    ControlCommand cmd;
    cmd.status = ControlStatus::invalid_path;
    return finish(t_s, 0.0, 0.0, cmd);
  }
  const Point2 me = pose.position();
  // Nearest point on the path (segment-wise), searched from the start: the path is rebuilt
  // from the robot's position every cycle.
  std::size_t seg = 0;
  Point2 near = pts[0];
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Point2 d = pts[i + 1] - pts[i];
    const double l2 = dot(d, d);
    const double t = l2 > 0.0 ? std::clamp(dot(me - pts[i], d) / l2, 0.0, 1.0) : 0.0;
    const Point2 q = pts[i] + t * d;
    const double dist = distance(q, me);
    if (dist < best) {
      best = dist;
      seg = i;
      near = q;
    }
  }

  ControlCommand cmd;
  cmd.lookahead_m = std::clamp(std::abs(last_v_) * params_.lookahead_time_s, params_.min_lookahead_m,
                               params_.max_lookahead_m);
  // Carrot by arc length ahead of the nearest point; past the end, extended along the last
  // segment so it stays ahead of the robot (#4266) and the curvature stays bounded (#3081).
  double remaining = cmd.lookahead_m;
  Point2 prev = near;
  Point2 carrot = pts.back();
  bool found = false;
  double path_left_m = 0.0;
  for (std::size_t i = seg + 1; i < pts.size(); ++i) {
    const double len = distance(prev, pts[i]);
    if (!found && len >= remaining) {
      carrot = prev + (remaining / len) * (pts[i] - prev);
      found = true;
    }
    if (!found) remaining -= len;
    path_left_m += len;
    prev = pts[i];
  }
  if (!found) {
    const Point2 d = pts.back() - pts[pts.size() - 2];
    const double l = norm(d);
    carrot = l > 0.0 ? pts.back() + (remaining / l) * d : pts.back();
  }
  cmd.carrot = carrot;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const Point2 rel = carrot - me;
  const double cx = c * rel.x + s * rel.y, cy = -s * rel.x + c * rel.y;
  const double angle = std::atan2(cy, cx);

  if (rotating_ && std::abs(angle) < params_.rotate_to_heading_stop_angle_rad) rotating_ = false;
  if (!rotating_ && std::abs(angle) > params_.rotate_to_heading_min_angle_rad) rotating_ = true;
  if (rotating_) {
    ControlCommand r = rotate(t_s, angle, ControlStatus::rotating);
    r.lookahead_m = cmd.lookahead_m;
    r.carrot = carrot;
    return r;
  }

  const double d2 = cx * cx + cy * cy;
  const double kappa = d2 > 1e-9 ? 2.0 * cy / d2 : 0.0;
  cmd.curvature_1pm = kappa;
  const double vd = params_.desired_linear_vel_mps;

  // Curvature and proximity regulation (the smaller wins), floored at a minimum speed.
  double v_curv = vd;
  const double radius = std::abs(kappa) > 1e-9 ? 1.0 / std::abs(kappa) : 1e9;
  if (radius < params_.regulated_linear_scaling_min_radius_m) {
    v_curv = vd * radius / params_.regulated_linear_scaling_min_radius_m;
  }
  double v_cost = vd;
  const double d_obst = distance_from_cost(costmap.cost_at(me), inflation_);
  if (d_obst < params_.cost_scaling_dist_m) {
    v_cost = vd * params_.cost_scaling_gain * d_obst / params_.cost_scaling_dist_m;
  }
  double v = std::min(v_curv, v_cost);
  if (v < vd) v = std::max(v, params_.regulated_linear_scaling_min_speed_mps);

  if (path.ends_at_final_goal && path_left_m < params_.approach_velocity_scaling_dist_m) {
    v = std::max(v * path_left_m / params_.approach_velocity_scaling_dist_m,
                 params_.min_approach_linear_velocity_mps);
  }

  // Brake to the first blocked point along the path (no minimum speed applies here, so the
  // robot cannot creep into an obstacle). Points inside the blocked region the robot is already
  // in are skipped: the path leads out of it.
  const double step = costmap.resolution_m();
  bool leading = impassable(costmap.cost_at(me));
  double along = 0.0;
  cmd.free_distance_m = path_left_m;
  prev = near;
  bool hit = false;
  for (std::size_t i = seg + 1; i < pts.size() && !hit; ++i) {
    const double len = distance(prev, pts[i]);
    for (double u = step; u <= len + 1e-9; u += step) {
      const Point2 q = prev + (std::min(u, len) / len) * (pts[i] - prev);
      const bool b = impassable(costmap.cost_at(q));
      if (leading && !b) leading = false;
      if (!leading && b) {
        cmd.free_distance_m = along + u;
        hit = true;
        break;
      }
    }
    along += len;
    prev = pts[i];
  }
  if (hit) {
    const double room = cmd.free_distance_m - params_.obstacle_stop_margin_m;
    const double v_brake = room > 0.0 ? std::sqrt(2.0 * params_.obstacle_decel_mps2 * room) : 0.0;
    v = std::min(v, v_brake);
    if (v < 0.02) {
      cmd.status = ControlStatus::obstacle_stop;
      return finish(t_s, 0.0, 0.0, cmd);
    }
  }

  double w = v * kappa;
  if (std::abs(w) > params_.max_angular_vel_radps) {
    w = std::copysign(params_.max_angular_vel_radps, w);
    v = params_.max_angular_vel_radps / std::abs(kappa);
  }
  // Check the commanded arc, but not past the carrot: beyond it the path, not this arc, is
  // what the robot will drive (false "collision ahead" stalls otherwise, #2766).
  // Nor past the blocked path point being braked for: that one is handled by braking, the
  // arc check catches what the arc meets before it.
  double check_m = std::min(std::max(v, last_v_) * params_.max_allowed_time_to_collision_s, std::sqrt(d2));
  if (hit) check_m = std::min(check_m, cmd.free_distance_m - 0.5 * params_.obstacle_stop_margin_m);
  if (arc_collides(pose, std::max(v, 0.05), w, check_m, costmap)) {
    cmd.status = ControlStatus::collision_ahead;
    cmd.v_mps = 0.0;
    cmd.w_radps = 0.0;
    last_v_ = 0.0;
    last_w_ = 0.0;
    last_t_s_ = t_s;
    return cmd;
  }
  cmd.status = ControlStatus::following;
  return finish(t_s, v, w, cmd);
}

}  // namespace swath::nav
