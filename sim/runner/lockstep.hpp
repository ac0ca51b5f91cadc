// The lockstep runner: the simulator owns time and steps the unchanged executor. Physics at
// 100 Hz (base-firmware emulator over a SEQPACKET CAN pair with fault injection, true vehicle
// motion), GNSS bytes at 10 Hz, LiDAR scans at 10 Hz, rear-camera frames at 10 Hz while the
// executor wants them, executor.step at 20 Hz. Deterministic for a scenario seed. Writes
// OUT/mission.mcap (truth, sensors, the executor's records, sim stats), OUT/can.log (candump)
// and OUT/sim_raw.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "formats/route/route_codec.hpp"
#include "sim/runner/dropped_goals.hpp"
#include "sim/runner/time_optimal.hpp"
#include "sim/scenario/scenario.hpp"

namespace swath::exec {
struct RobotConfig;
}

namespace swath::sim {

struct LockstepOptions {
  Scenario scenario;
  std::filesystem::path out_dir;
  double physics_dt_s = 0.01;
  double exec_period_s = 0.05;
  double time_limit_s = 0.0;   // 0: the scenario's, else derived from the route
  bool write_mcap = true;
  bool write_can_log = true;
  bool progress = false;       // one line per simulated minute on stderr
};

struct SimStats {
  bool mission_success = false;
  std::string final_state;
  std::string end_reason;
  double duration_s = 0.0;          // first to last motion
  double sim_time_s = 0.0;          // whole simulated time
  double route_length_m = 0.0;
  double executed_length_m = 0.0;   // true path length driven
  double time_optimal_s = 0.0;
  std::uint32_t goals_total = 0, goals_reached = 0, goals_deferred = 0, goals_dropped = 0;
  // Every dropped goal with the executor's reason, and how many of them the scenario blocked
  // (sim/runner/dropped_goals.hpp). mission_success: finished, and every goal reached or
  // dropped because the scenario blocked it.
  std::vector<DroppedGoalRecord> dropped_goals;
  std::uint32_t goals_dropped_by_scenario = 0;
  // Ground the scenario took out of reach for good: its lasting boxes, each grown by
  // blocked_grow_m (keep-out distance minus half the tool width). eta_c leaves it out of its
  // denominator, and only it.
  std::vector<Ring> blocked_regions;
  double blocked_grow_m = 0.0;
  std::uint32_t recoveries = 0, dockings = 0, battery_returns = 0, reboots = 0;
  double min_obstacle_clearance_m = 0.0;  // footprint edge to the nearest mapped or unknown obstacle
  // Pedestrians walk their paths regardless of the robot, so one may walk into a stopped robot;
  // what the robot must never do is drive while touching one.
  double min_pedestrian_clearance_m = 0.0;
  std::uint32_t pedestrian_contacts_moving = 0;
  // Geofence breaches on the true trajectory (sim/runner/breach_count.hpp): the total and by the
  // kind of edge crossed (soft: the reference point beyond the geofence margin outside boundary
  // and dock lane; hard: the true footprint across the edge).
  std::uint32_t geofence_breaches = 0;
  std::uint32_t geofence_breaches_soft = 0, geofence_breaches_hard = 0;
  double min_boundary_margin_m = 0.0;
  double pose_rmse_m = 0.0, heading_rmse_deg = 0.0, max_pose_error_m = 0.0;
  // The executor's protection levels against the truth, over the epochs the robot moved: the
  // share whose true error was within the published bound (position, heading), the largest
  // finite position bound, and the largest true error while the executor vouched for the pose.
  double pose_bound_containment = 1.0, heading_bound_containment = 1.0;
  double max_pose_bound_m = 0.0, max_error_while_vouched_m = 0.0;
  // The executor's online odometry calibration at the end, and the error fractions it left.
  double odom_distance_scale = 1.0, odom_turn_scale = 1.0, odom_scale_error = 0.0, odom_turn_error = 0.0;
  double sim_wall_s = 0.0, realtime_factor = 0.0;
  // The same on this process's CPU time: on a loaded machine the wall clock also counts others.
  double sim_cpu_s = 0.0, realtime_factor_cpu = 0.0;
  // The executor's thread CPU time per step(). On a virtual machine a single cycle can be
  // charged for time the host took (a fixed loop shows 2-25 ms outliers here): compare p99 and
  // max across repeated runs before calling a cycle long.
  double exec_cycle_mean_us = 0.0, exec_cycle_max_us = 0.0;
  double exec_cycle_p50_us = 0.0, exec_cycle_p99_us = 0.0;
  struct StateCycles {
    std::string state;  // the mission state the step ended in
    std::uint64_t cycles = 0;
    double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;
  };
  std::vector<StateCycles> exec_cycle_by_state;  // states the mission was in, in enum order
  double min_soc = 1.0;
  double safety_stop_s = 0.0;       // time in the safety_stop state, whatever the fault
  double gnss_fixed_fraction = 0.0;
  double float_fraction = 0.0;  // share of the run the receiver reported RTK float
  // What the GNSS faults did to the stream (s): float reported, a multipath jump reported as
  // fixed, the dual-antenna heading missing while the receiver talked.
  double gnss_float_s = 0.0, gnss_multipath_fixed_s = 0.0, heading_lost_s = 0.0;
  std::uint64_t can_frames = 0;
  // What the injected faults did. At the base: command watchdog trips, times the tool output
  // came on, corrupt frames rejected, operator resets that cleared a latched fault (reset input
  // or command), every fault bit it latched (names), time its e-stop was reported latched.
  std::uint64_t watchdog_trips = 0, base_tool_enables = 0, base_crc_errors = 0, resets = 0;
  std::vector<std::string> base_faults_latched;
  double estop_latched_s = 0.0;
  // Time the base's tool output was on while the robot stood in a safety stop, the base was
  // faulted or one of its stop inputs was active. Must be 0.
  double tool_on_while_stopped_s = 0.0;
  // Wheel travel from the end of a fault the base latches (or of any fault with a reset) to its
  // reset, or to the end of the run without one. Must be 0 (ISO 13850: a release does not start).
  double moved_before_reset_m = 0.0;
  // On the link: frames the scenario dropped, corrupted, delayed.
  std::uint64_t can_frames_dropped = 0, can_frames_corrupted = 0, can_frames_delayed = 0;
  // The executor's safety stops after it set off: the distinct faults that stopped it (its own
  // names, "lidar_stale"), and how many began on a stale sensor (GNSS, LiDAR, base).
  std::vector<std::string> safety_stop_faults;
  std::uint32_t stale_sensor_stops = 0;
  std::string park_reason;          // why the executor first parked the robot ("" = it did not)
};

// Throws std::runtime_error when an output cannot be written.
SimStats run_lockstep(const DecodedRoute& route, const exec::RobotConfig& config,
                      const LockstepOptions& options);

// sim_raw.json content.
std::string to_json(const SimStats& s);

class World;
// Classifies the dropped goals against the scenario's boxes and fills the stats' drop and
// blocked-region fields (keep-out: footprint radius plus safety margin, the site's settings).
void account_drops(DroppedGoals& drops, const World& world, const RobotParams& robot, SimStats& st);

}  // namespace swath::sim
