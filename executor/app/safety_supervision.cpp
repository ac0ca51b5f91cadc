// Safety supervision: the safety monitor's inputs from the localizer, the sensors' ages, the
// stop zone's hits and the base's faults, and the stop it orders.
#include <cmath>

#include "executor/app/executor_impl.hpp"

namespace swath::exec {

void Executor::Impl::run_safety(double t_s) {
  const loc::LocalizerHealth h = loc.health();
  SafetyInputs in;
  in.t_s = t_s;
  in.pose_valid = h.initialised;
  in.pose = pose_;
  in.yaw_sigma_rad = h.initialised ? h.sigma_yaw_rad : 1e9;
  in.position_within_allowance = h.position_within_allowance;
  in.heading_within_allowance = h.heading_within_allowance;
  in.last_gnss_s = last_gnss_s;
  in.last_lidar_s = last_lidar_s;
  in.last_base_s = base.status().rx_t_s >= 0 ? base.status().rx_t_s : -1e300;
  // The zone is swept along the last command, or the measured motion when that is faster.
  in.v_mps = status.cmd_v_mps;
  in.w_radps = status.cmd_w_radps;
  if (std::fabs(v_now) > std::fabs(in.v_mps)) {
    in.w_radps = std::fabs(in.v_mps) > 1e-3 ? in.w_radps * v_now / in.v_mps : 0.0;
    in.v_mps = v_now;
  }
  // On in every state, docking, charging and undocking included: the monitor leaves out the
  // dock's own body, placed by the marker estimate while the docking controller has one.
  in.obstacle_points = near_hits;
  const std::size_t n_remembered =
      local.blind_zone_obstacles(pose_, safety.stop_zone_reach_m(std::fabs(in.v_mps)), remembered);
  in.remembered_points = std::span<const Point2>(remembered.data(), n_remembered);
  const bool dock_estimated = docking.phase() != DockPhase::idle && docking.phase() != DockPhase::failed;
  in.robot_in_dock = dock_estimated ? docking.robot_in_dock(odom_) : pose_relative(route.dock, pose_);
  // A latched base fault (e-stop, motor) disables the drive: the mission must not carry on.
  in.estop = base.status().estop_input || base.status().faulted;
  safety.update(in);
  // The operator released the e-stop: re-arm the base (at most once a second).
  if (cfg.safety.rearm_after_estop && base.status().faulted && !base.status().estop_input &&
      base.status_fresh(t_s) && t_s - last_rearm_s >= 1.0) {
    base.rearm();
    last_rearm_s = t_s;
  }
}

void Executor::Impl::supervise(double t_s) {
  if (safety.stop() && !done) {
    if (!stopped) mission_tree.halt();  // running actions stop; the tree restarts when clear
    stopped = true;
    set_state(MissionState::safety_stop);
  } else {
    stopped = false;
    tick_mission(t_s);
  }
}

}  // namespace swath::exec
