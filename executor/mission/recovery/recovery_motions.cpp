#include "executor/mission/recovery/recovery_motions.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

using exec::StepResult;

bool MotionGuard::safe(const Pose2& map_pose, double v_mps, double w_radps, double max_distance_m) const {
  const std::uint8_t from = cost_at(map_pose.position());
  const double speed = std::abs(v_mps);
  if (speed < 1e-6) return std::abs(w_radps) < 1e-9 || !impassable(from);
  const double length_m = std::min(speed * simulate_ahead_s_, std::max(max_distance_m, 0.0));
  // Half a cell per sample, so no cell on the way is stepped over.
  const double ds = 0.5 * std::min(global_.resolution_m(), local_.resolution_m());
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / ds)));
  const double dt = length_m / speed / n;
  Pose2 p = map_pose;
  for (int i = 0; i < n; ++i) {
    const double mid_yaw = p.yaw_rad + 0.5 * w_radps * dt;
    p.x_m += v_mps * dt * std::cos(mid_yaw);
    p.y_m += v_mps * dt * std::sin(mid_yaw);
    p.yaw_rad += w_radps * dt;
    if (drives_into_obstacle(from, cost_at(p.position()))) return false;
  }
  return true;
}

void SpinRecovery::start(double t_s, const Pose2& odom, double angle_rad) {
  angle_rad_ = angle_rad;
  turned_rad_ = 0.0;
  last_yaw_rad_ = odom.yaw_rad;
  t0_s_ = t_s;
}

StepResult SpinRecovery::update(double t_s, const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                                exec::VelocityCommand& cmd) {
  cmd = {};
  turned_rad_ += std::abs(wrap_angle_rad(odom.yaw_rad - last_yaw_rad_));
  last_yaw_rad_ = odom.yaw_rad;
  if (turned_rad_ >= std::abs(angle_rad_)) return StepResult::succeeded;
  if (t_s - t0_s_ > std::abs(angle_rad_) / p_.speed_radps * 2.0 + 5.0) return StepResult::failed;  // blocked wheels
  const double w = angle_rad_ >= 0 ? p_.speed_radps : -p_.speed_radps;
  if (!guard.safe(map_pose, 0.0, w)) return StepResult::failed;
  cmd.w_radps = w;
  return StepResult::running;
}

void BackUpRecovery::start(double t_s, const Pose2& odom, double distance_m, double speed_mps) {
  from_ = odom;
  distance_m_ = std::abs(distance_m);
  speed_mps_ = std::max(std::abs(speed_mps), 0.01);
  t0_s_ = t_s;
}

StepResult BackUpRecovery::update(double t_s, const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                                  exec::VelocityCommand& cmd) {
  cmd = {};
  const double travelled = distance(from_.position(), odom.position());
  if (travelled >= distance_m_) return StepResult::succeeded;
  if (t_s - t0_s_ > distance_m_ / speed_mps_ * 2.0 + 5.0) return StepResult::failed;
  if (!guard.safe(map_pose, -speed_mps_, 0.0, distance_m_ - travelled)) return StepResult::failed;
  cmd.v_mps = -speed_mps_;
  return StepResult::running;
}

StepResult GuardedUndock::update(const Pose2& odom, const Pose2& map_pose, const MotionGuard& guard,
                                 exec::VelocityCommand& cmd) const {
  const StepResult r = undock_.update(odom, cmd);
  if (r != StepResult::running || guard.safe(map_pose, cmd.v_mps, cmd.w_radps)) return r;
  cmd = {};
  return StepResult::failed;
}

}  // namespace swath::nav
