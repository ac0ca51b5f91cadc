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

namespace {

double stopping_speed(double distance, double decel, double dt_s) {
  // Held for one cycle, then braking at `decel`: s = v·dt + v²/2a. (The continuous √(2·a·s)
  // overshoots by the distance the last command still covers.)
  if (!(distance > 0.0)) return 0.0;
  const double a_dt = decel * dt_s;
  return std::sqrt(a_dt * a_dt + 2.0 * decel * distance) - a_dt;
}

}  // namespace

ControlCommand RegulatedPurePursuit::rotate(double t_s, double angle_error_rad, ControlStatus status) {
  // Fastest turn that can still stop at the target.
  const double w_mag = std::min(params_.rotate_to_heading_angular_vel_radps,
                                stopping_speed(std::abs(angle_error_rad), params_.max_angular_accel_radps2, dt(t_s)));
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
  // Nearest point on the path (segment-wise): the path is rebuilt from the robot's position
  // every cycle, so a global search over its few dozen points is cheap and never jumps back.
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
  double path_left_m = distance(near, pts[seg + 1]);
  for (std::size_t i = seg + 1; i + 1 < pts.size(); ++i) path_left_m += distance(pts[i], pts[i + 1]);

  // The first corner ahead that was not turned at yet (index into pts, 0 = none), its arc
  // length from the nearest point and its signed heading change.
  std::size_t corner = 0;
  double corner_s_m = 0.0, corner_turn_rad = 0.0;
  auto find_corner = [&]() {
    corner = 0;
    if (!path.stop_at_corners) return;
    // Nothing up to the corner turned at last counts again, however the robot's nearest point
    // moves while it turns (a hairpin's next segment runs back beside the one before it).
    std::size_t first = 1;
    for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
      if (distance(pts[i], corner_done_) <= 1e-3) first = i + 1;
    }
    auto is_corner = [&](std::size_t i) {
      const Point2 din = pts[i] - pts[i - 1], dout = pts[i + 1] - pts[i];
      if (i < first || norm(din) <= 1e-9 || norm(dout) <= 1e-9) return false;
      corner_turn_rad = std::atan2(cross(din, dout), dot(din, dout));
      return std::abs(corner_turn_rad) > params_.corner_angle_rad;
    };
    // A robot that ran a little past the vertex is nearer to the next segment's start: the
    // corner is still to be turned at.
    if (seg >= 1 && distance(near, pts[seg]) <= params_.corner_reach_m && is_corner(seg)) {
      corner = seg;
      corner_s_m = 0.0;
      return;
    }
    double along = distance(near, pts[seg + 1]);
    for (std::size_t i = seg + 1; i + 1 < pts.size(); ++i) {
      if (is_corner(i)) {
        corner = i;
        corner_s_m = along;
        return;
      }
      along += distance(pts[i], pts[i + 1]);
    }
  };
  // The turn: in place on the vertex, or (corner_turn_radius_m > 0, turns up to
  // corner_in_place_angle_rad) on an arc tangent to both segments. It starts where that arc
  // does (plus half the distance the turning rate takes to build up) and runs, latched, until
  // the robot faces along the next segment. (A full-radius arc on a near-reversal would start
  // metres before the vertex, hence the smaller radius beyond corner_arc_max_angle_rad.)
  auto turn_radius_m = [&]() {
    const double r = params_.corner_turn_radius_m;
    const double half = 0.5 * std::abs(corner_turn_rad), half_max = 0.5 * params_.corner_arc_max_angle_rad;
    if (half <= half_max) return r;
    if (half > 0.5 * params_.corner_in_place_angle_rad) return 0.0;
    // Sharper: the radius that cuts the vertex no more than the sharpest full-radius arc does.
    const double cut_m = r * (1.0 / std::cos(half_max) - 1.0);
    const double sharp_r = cut_m / (1.0 / std::cos(half) - 1.0);
    return sharp_r;
  };
  // On an arc the robot keeps the nominal speed unless the turning-rate limit forbids it, and
  // turns at the rate that makes that speed follow the arc's radius.
  auto turn_v_mps = [&]() {
    return std::min(turn_radius_m() * params_.max_angular_vel_radps, params_.desired_linear_vel_mps);
  };
  auto turn_w_radps = [&]() {
    const double r = turn_radius_m();
    return r > 0.0 ? turn_v_mps() / r : params_.rotate_to_heading_angular_vel_radps;
  };
  auto arc_start_m = [&]() {
    return turn_radius_m() * std::tan(0.5 * std::abs(corner_turn_rad)) +
           0.5 * turn_v_mps() * turn_w_radps() / params_.max_angular_accel_radps2;
  };
  if (!path.stop_at_corners) turning_ = false;
  if (turning_) {
    bool still = false;  // the corner is still on the path (a re-plan may have replaced it)
    for (const Point2& q : pts) still |= distance(q, corner_at_) <= 1e-3;
    turning_ = still;
  }
  find_corner();
  if (!turning_ && corner != 0 && corner_s_m <= arc_start_m() + params_.corner_reach_m) {
    const Point2 dout = pts[corner + 1] - pts[corner];
    turning_ = true;
    corner_at_ = pts[corner];
    corner_yaw_rad_ = std::atan2(dout.y, dout.x);
    corner_turn_v_mps_ = turn_v_mps();
    corner_turn_w_radps_ = turn_w_radps();
  }
  if (turning_) {
    const double err = wrap_angle_rad(corner_yaw_rad_ - pose.yaw_rad);
    rotating_ = false;
    if (std::abs(err) > params_.corner_heading_tol_rad) {
      const double w = std::copysign(std::min(corner_turn_w_radps_, stopping_speed(std::abs(err), params_.max_angular_accel_radps2, dt(t_s))), err);
      ControlCommand r;
      r.status = ControlStatus::rotating;
      r.carrot = corner_at_;
      r.free_distance_m = path_left_m;
      // In place, the braking profile left the robot the speed that stops it on the vertex.
      return finish(t_s, corner_turn_v_mps_, w, r);
    }
    turning_ = false;
    corner_done_ = corner_at_;
    find_corner();
  }

  // Velocity-scaled lookahead, shortened on tight curves: pure pursuit on an arc of radius R
  // with lookahead L runs R − √(R² − L²) ≈ L²/2R inside it, so L ≤ √(2·R·max_corner_cut).
  // A corner is not rounded, so the curves that count end at it.
  double lookahead = std::clamp(std::abs(last_v_) * params_.lookahead_time_s, params_.min_lookahead_m,
                                params_.max_lookahead_m);
  {
    double along = 0.0;
    for (std::size_t i = seg + 1; i + 1 < pts.size() && along < lookahead && (corner == 0 || i < corner); ++i) {
      const Point2 a = pts[i - 1], b = pts[i], c = pts[i + 1];
      const double den = distance(a, b) * distance(b, c) * distance(a, c);
      if (den > 1e-12) {
        const double kappa = 2.0 * std::abs(cross(b - a, c - a)) / den;
        if (kappa > 1e-9) {
          lookahead = std::min(lookahead, std::sqrt(2.0 * params_.max_corner_cut_m / kappa));
        }
      }
      along += distance(b, c);
    }
    lookahead = std::max(lookahead, params_.min_lookahead_m);
  }

  // Carrot by arc length ahead of the nearest point; past the end, extended along the last
  // segment so it stays ahead of the robot (#4266) and the curvature stays bounded (#3081).
  // Never past a corner: extended along the segment into it instead, so the robot drives
  // straight onto the vertex.
  auto carrot_at = [&](double L) {
    if (corner != 0 && L >= corner_s_m) {
      const Point2 d = pts[corner] - pts[corner - 1];
      return pts[corner] + ((L - corner_s_m) / norm(d)) * d;
    }
    double remaining = L;
    Point2 prev = near;
    for (std::size_t i = seg + 1; i < pts.size(); ++i) {
      const double len = distance(prev, pts[i]);
      if (len >= remaining && len > 0.0) return prev + (remaining / len) * (pts[i] - prev);
      remaining -= len;
      prev = pts[i];
    }
    const Point2 d = pts.back() - pts[pts.size() - 2];
    const double l = norm(d);
    return l > 0.0 ? pts.back() + (remaining / l) * d : pts.back();
  };

  // Brake to the first blocked point along the path, or to its end when it must stop there
  // (no minimum speed applies here, so the robot cannot creep into an obstacle). Points inside
  // the blocked region the robot is already in are skipped: the path leads out of it.
  double free_m = path_left_m;
  bool hit = false;
  {
    const double step = costmap.resolution_m();
    bool leading = impassable(costmap.cost_at(me));
    double along = 0.0;
    Point2 prev = near;
    for (std::size_t i = seg + 1; i < pts.size() && !hit; ++i) {
      const double len = distance(prev, pts[i]);
      for (double u = step; u <= len + 1e-9; u += step) {
        const Point2 q = prev + (std::min(u, len) / len) * (pts[i] - prev);
        const bool b = impassable(costmap.cost_at(q));
        if (leading && !b) leading = false;
        if (!leading && b) {
          free_m = along + u;
          hit = true;
          break;
        }
      }
      along += len;
      prev = pts[i];
    }
  }

  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  // Command towards the carrot at lookahead L; the first try uses the regulated lookahead,
  // a blocked arc is retried once with the shortest one (it cuts the corner least).
  auto command_for = [&](double L, ControlCommand& cmd, double& v, double& w) -> bool {
    cmd.lookahead_m = L;
    cmd.carrot = carrot_at(L);
    cmd.free_distance_m = free_m;
    const Point2 rel = cmd.carrot - me;
    const double cx = c * rel.x + s * rel.y, cy = -s * rel.x + c * rel.y;
    const double angle = std::atan2(cy, cx);
    if (rotating_ && std::abs(angle) < params_.rotate_to_heading_stop_angle_rad) rotating_ = false;
    if (!rotating_ && std::abs(angle) > params_.rotate_to_heading_min_angle_rad) rotating_ = true;
    if (rotating_) {
      cmd.status = ControlStatus::rotating;
      v = 0.0;
      w = angle;  // caller turns this into a rotation command
      return true;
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
    v = std::min(v_curv, v_cost);
    if (v < vd) v = std::max(v, params_.regulated_linear_scaling_min_speed_mps);
    if (path.ends_at_final_goal && path_left_m < params_.approach_velocity_scaling_dist_m) {
      v = std::max(v * path_left_m / params_.approach_velocity_scaling_dist_m,
                   params_.min_approach_linear_velocity_mps);
    }
    if (corner != 0) {
      // Brake at the deceleration limit, as late as that still stops on the vertex.
      // (to the turn's speed where the turn starts).
      const double a = params_.max_linear_decel_mps2;
      const double vt = turn_v_mps();
      v = std::min(v, stopping_speed(std::max(0.0, corner_s_m - arc_start_m()) + vt * vt / (2.0 * a), a, dt(t_s)));
    }
    if (hit || path.stop_at_end) {
      const double room = free_m - params_.obstacle_stop_margin_m;
      v = std::min(v, room > 0.0 ? std::sqrt(2.0 * params_.obstacle_decel_mps2 * room) : 0.0);
      if (v < 0.02) {
        cmd.status = ControlStatus::obstacle_stop;
        v = w = 0.0;
        return true;
      }
    }
    w = v * kappa;
    if (std::abs(w) > params_.max_angular_vel_radps) {
      w = std::copysign(params_.max_angular_vel_radps, w);
      v = params_.max_angular_vel_radps / std::abs(kappa);
    }
    // Check the commanded arc, but not past the carrot: beyond it the path, not this arc, is
    // what the robot will drive (false "collision ahead" stalls otherwise, #2766); nor past
    // the point being braked for, which braking handles.
    double check_m = std::min(std::max(v, last_v_) * params_.max_allowed_time_to_collision_s, std::sqrt(d2));
    if (hit || path.stop_at_end) check_m = std::min(check_m, free_m - 0.5 * params_.obstacle_stop_margin_m);
    if (corner != 0) check_m = std::min(check_m, corner_s_m);  // the extension beyond is not driven
    cmd.status = ControlStatus::following;
    return !arc_collides(pose, std::max(v, 0.05), w, check_m, costmap);
  };

  ControlCommand cmd;
  double v = 0.0, w = 0.0;
  bool ok = command_for(lookahead, cmd, v, w);
  if (!ok && lookahead > params_.min_lookahead_m) ok = command_for(params_.min_lookahead_m, cmd, v, w);
  if (cmd.status == ControlStatus::rotating) {
    ControlCommand r = rotate(t_s, w, ControlStatus::rotating);
    r.lookahead_m = cmd.lookahead_m;
    r.carrot = cmd.carrot;
    r.free_distance_m = free_m;
    return r;
  }
  if (!ok) {
    cmd.status = ControlStatus::collision_ahead;
    cmd.v_mps = 0.0;
    cmd.w_radps = 0.0;
    last_v_ = 0.0;
    last_w_ = 0.0;
    last_t_s_ = t_s;
    return cmd;
  }
  return finish(t_s, v, w, cmd);
}

}  // namespace swath::nav
