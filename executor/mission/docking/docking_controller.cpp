#include "executor/mission/docking/docking_controller.hpp"

#include <algorithm>
#include <cmath>

namespace swath::exec {

namespace {
double clampd(double v, double lo, double hi) { return std::min(hi, std::max(lo, v)); }
}  // namespace

double docking_speed_cap_mps(const DockingParams& p) {
  return std::min(p.max_speed_mps,
                  speed_for_stopping_distance_mps(p.reverse_stop_distance_m, p.stop_latency_s, p.stop_decel_mps2));
}

DockBody dock_body(const DockGeometry& g) {
  return {-g.marker_behind_plate_m, -g.marker_behind_plate_m - g.wall_depth_m, 0.5 * g.wall_width_m};
}

const char* to_string(DockPhase p) {
  switch (p) {
    case DockPhase::idle: return "idle";
    case DockPhase::searching: return "searching";
    case DockPhase::repositioning: return "repositioning";
    case DockPhase::approaching: return "approaching";
    case DockPhase::waiting_for_charge: return "waiting_for_charge";
    case DockPhase::docked: return "docked";
    case DockPhase::failed: return "failed";
  }
  return "?";
}

void DockingController::start(double t_s, const Pose2& dock_in_odom) {
  dock_odom_ = dock_in_odom;
  dock_yaw_var_ = p_.prior_yaw_sigma_rad * p_.prior_yaw_sigma_rad;
  have_marker_ = false;
  attempts_ = 1;
  detections_ = 0;
  phase_ = DockPhase::searching;
  phase_start_s_ = t_s;
  last_detection_s_ = -1e9;
}

double DockingController::yaw_prior_in_dock(const Pose2& odom) const {
  return wrap_angle_rad(odom.yaw_rad - dock_odom_.yaw_rad);
}

void DockingController::fuse(const Pose2& odom, const MarkerObservation& m) {
  // Heading: Kalman update with the PnP heading. Turning since the last fusion lets odometry's
  // heading (and with it the dock's heading in the odometry frame) drift a little.
  const double turned = have_marker_ ? wrap_angle_rad(odom.yaw_rad - fused_odom_yaw_rad_) : 0.0;
  fused_odom_yaw_rad_ = odom.yaw_rad;
  dock_yaw_var_ += std::pow(p_.odom_yaw_drift_frac * turned, 2) + p_.dock_yaw_walk_rad * p_.dock_yaw_walk_rad;
  const double implied_dock_yaw = wrap_angle_rad(odom.yaw_rad - m.robot_in_dock.yaw_rad);
  const double meas_var = std::pow(p_.pnp_yaw_sigma_per_m * std::max(m.range_m, 0.05), 2);
  const double gain = dock_yaw_var_ / (dock_yaw_var_ + meas_var);
  dock_odom_.yaw_rad = wrap_angle_rad(dock_odom_.yaw_rad + gain * wrap_angle_rad(implied_dock_yaw - dock_odom_.yaw_rad));
  dock_yaw_var_ *= 1.0 - gain;

  // Position: from the marker's bearing and range, with the filtered heading.
  const double psi = wrap_angle_rad(odom.yaw_rad - dock_odom_.yaw_rad);
  const double c = std::cos(psi), s = std::sin(psi);
  // Camera axes in D (looking backwards, level): right = (-s, c, 0), down = -z, forward = (-c, -s, 0).
  const double cam_x = -p_.geometry.marker_behind_plate_m - (m.marker_x_m * -s + m.marker_z_m * -c);
  const double cam_y = -(m.marker_x_m * c + m.marker_z_m * -s);
  const Pose2 robot_d{cam_x - (c * p_.camera.x_m - s * p_.camera.y_m),
                      cam_y - (s * p_.camera.x_m + c * p_.camera.y_m), psi};
  const Pose2 implied = pose_compose(odom, pose_inverse(robot_d));
  const double a_pos = have_marker_ ? p_.filter_coef : 1.0;  // the first sighting replaces the prior
  dock_odom_.x_m += a_pos * (implied.x_m - dock_odom_.x_m);
  dock_odom_.y_m += a_pos * (implied.y_m - dock_odom_.y_m);
  have_marker_ = true;
  ++detections_;
}

StepResult DockingController::retry(double t_s) {
  if (attempts_ > p_.max_retries) {
    phase_ = DockPhase::failed;
    return StepResult::failed;
  }
  ++attempts_;
  begin_reposition(t_s);
  return StepResult::running;
}

void DockingController::begin_reposition(double t_s) {
  phase_ = DockPhase::repositioning;
  phase_start_s_ = t_s;
  reposition_step_ = 0;
}

// Back to the staging pose in the dock frame: turn towards it, drive (forwards or backwards,
// whichever needs less turning), turn to face along the axis. True when there.
bool DockingController::reposition(const Pose2& r, VelocityCommand& cmd) {
  const double sx = p_.geometry.docked_offset_m + p_.staging_distance_m;
  const double dx = sx - r.x_m, dy = -r.y_m;
  const double dist = std::hypot(dx, dy);
  if (reposition_step_ < 2 && dist < 0.02) reposition_step_ = 2;
  if (reposition_step_ < 2) {
    double heading = std::atan2(dy, dx);
    double dir = 1.0;
    if (std::abs(wrap_angle_rad(heading - r.yaw_rad)) > M_PI / 2) {
      heading = wrap_angle_rad(heading + M_PI);
      dir = -1.0;
    }
    const double e = wrap_angle_rad(heading - r.yaw_rad);
    cmd.w_radps = clampd(p_.heading_gain * e, -p_.max_turn_radps, p_.max_turn_radps);
    if (reposition_step_ == 0) {
      cmd.v_mps = 0.0;
      if (std::abs(e) < 0.03) reposition_step_ = 1;
    } else {
      const double along = dist * std::cos(e);
      cmd.v_mps = dir * clampd(0.6 * along, p_.min_speed_mps, docking_speed_cap_mps(p_));
      if (along < 0.01) reposition_step_ = 2;
    }
    return false;
  }
  const double e = wrap_angle_rad(0.0 - r.yaw_rad);
  cmd.v_mps = 0.0;
  cmd.w_radps = clampd(p_.heading_gain * e, -p_.max_turn_radps, p_.max_turn_radps);
  return std::abs(e) < 0.02;
}

// Reverse along the dock axis: a heading set-point that steers the lateral error out over a
// look-ahead shorter than the distance left. With the look-ahead equal to the distance left the
// lateral error shrinks only in proportion and the heading set-point y/look stays constant: the
// robot entered the final zone still angled at y/0.12 (a 1.2 cm offset is 0.1 rad) and aborted.
// At a fraction of it the lateral error falls with a higher power of the distance left and
// the heading set-point goes to zero before the plate.
void DockingController::approach(const Pose2& r, VelocityCommand& cmd) const {
  const double remaining = r.x_m - p_.geometry.docked_offset_m;
  const double look = clampd(p_.lookahead_fraction * remaining, p_.lookahead_min_m, p_.lookahead_max_m);
  double desired = std::atan2(r.y_m, look);  // reversing: a positive heading moves y down
  // Near the final zone the heading matters more than the last centimetre of lateral error
  // (the contacts take 3 cm but only 5°): never steer at an angle the final check would refuse.
  if (remaining < 2.0 * p_.final_zone_m) {
    desired = clampd(desired, -0.5 * p_.final_yaw_rad, 0.5 * p_.final_yaw_rad);
  }
  const double e = wrap_angle_rad(desired - r.yaw_rad);
  cmd.w_radps = clampd(p_.heading_gain * e, -p_.max_turn_radps, p_.max_turn_radps);
  const double speed = clampd(0.5 * remaining + p_.min_speed_mps, p_.min_speed_mps, docking_speed_cap_mps(p_));
  cmd.v_mps = std::abs(e) > 0.35 ? 0.0 : -speed * std::cos(e);
}

StepResult DockingController::update(double t_s, const Pose2& odom, bool charging,
                                     const MarkerObservation* marker, VelocityCommand& cmd) {
  cmd = {};
  if (phase_ == DockPhase::idle) return StepResult::failed;
  if (phase_ == DockPhase::failed) return StepResult::failed;
  if (charging) {  // already on the contacts (nav2: charging means docked)
    phase_ = DockPhase::docked;
    return StepResult::succeeded;
  }
  if (marker != nullptr) {
    fuse(odom, *marker);
    last_detection_s_ = t_s;
  }
  const Pose2 r = robot_in_dock(odom);
  switch (phase_) {
    case DockPhase::searching:
      if (have_marker_ && t_s - last_detection_s_ < 0.5) {
        if (std::abs(r.y_m) > p_.align_lateral_m || std::abs(r.yaw_rad) > p_.align_yaw_rad) {
          begin_reposition(t_s);
        } else {
          phase_ = DockPhase::approaching;
          phase_start_s_ = t_s;
          stall_ref_ = odom;
          stall_ref_s_ = t_s;
        }
      } else if (t_s - phase_start_s_ > p_.detect_timeout_s) {
        return retry(t_s);
      }
      return StepResult::running;
    case DockPhase::repositioning:
      if (reposition(r, cmd)) {
        cmd = {};
        phase_ = DockPhase::searching;
        phase_start_s_ = t_s;
      }
      return StepResult::running;
    case DockPhase::approaching: {
      // The approach steers on the marker: lost for as long as a search may take, the estimate
      // rests on odometry alone and the next sighting is not coming; go round again (an attempt).
      if (t_s - last_detection_s_ > p_.detect_timeout_s) return retry(t_s);
      const double remaining = r.x_m - p_.geometry.docked_offset_m;
      if (remaining < p_.final_zone_m &&
          (std::abs(r.y_m) > p_.final_lateral_m || std::abs(r.yaw_rad) > p_.final_yaw_rad)) {
        return retry(t_s);  // the contacts would not mate: go round again
      }
      if (std::hypot(odom.x_m - stall_ref_.x_m, odom.y_m - stall_ref_.y_m) > 0.01) {
        stall_ref_ = odom;
        stall_ref_s_ = t_s;
      }
      const bool stalled = t_s - stall_ref_s_ > p_.stall_time_s;
      if (remaining < -p_.overshoot_m || stalled) {
        phase_ = DockPhase::waiting_for_charge;
        phase_start_s_ = t_s;
        return StepResult::running;
      }
      approach(r, cmd);
      return StepResult::running;
    }
    case DockPhase::waiting_for_charge:
      if (t_s - phase_start_s_ > p_.charge_wait_s) return retry(t_s);
      return StepResult::running;
    case DockPhase::docked: return StepResult::succeeded;
    case DockPhase::idle:
    case DockPhase::failed: break;
  }
  return StepResult::failed;
}

StepResult UndockController::update(const Pose2& odom, VelocityCommand& cmd) const {
  const Pose2 r = pose_relative(dock_odom_, odom);
  const double target = p_.geometry.docked_offset_m + p_.staging_distance_m;
  cmd = {};
  if (r.x_m >= target) return StepResult::succeeded;
  // Forward along the axis: the mirror of the approach.
  const double look = clampd(target - r.x_m, p_.lookahead_min_m, p_.lookahead_max_m);
  const double e = wrap_angle_rad(std::atan2(-r.y_m, look) - r.yaw_rad);
  cmd.w_radps = clampd(p_.heading_gain * e, -p_.max_turn_radps, p_.max_turn_radps);
  cmd.v_mps = clampd(0.5 * (target - r.x_m) + p_.min_speed_mps, p_.min_speed_mps, docking_speed_cap_mps(p_));
  return StepResult::running;
}

}  // namespace swath::exec
