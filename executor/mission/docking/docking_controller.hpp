// Marker-guided reverse docking (paper Fig. 5; nav2_docking's behaviour, FACTS.md): from the
// staging pose, find the dock's marker with the rear camera, line up on the dock axis, reverse
// onto the contact plate, and succeed when the base reports charging; on a miss go back to
// staging and retry (3 retries); a marker lost for detect_timeout_s during the approach is such a
// miss too. Undocking drives out along the dock axis to staging.
//
// The dock pose is estimated in the odometry frame (smooth, no GNSS jumps) and filtered. Its
// position comes from the marker's bearing and range (low-pass), its heading from the PnP pose
// in a 1-D Kalman filter whose measurement error grows with range: a distant small square pins
// its heading poorly, but many frames of it still beat the prior, and an error in the dock's
// heading rotates the whole estimated approach about the marker (the robot lines up on a wrong
// axis and only sees it in the last centimetres).
#pragma once

#include <cstdint>

#include "executor/dock_marker/dock_geometry.hpp"
#include "executor/dock_marker/marker_detector.hpp"
#include "executor/mission/safety/safety_monitor.hpp"

namespace swath::exec {

struct DockingParams {
  DockGeometry geometry;
  RearCamera camera;
  double staging_distance_m = 0.70;  // staging pose ahead of the docked pose, along the axis
  double detect_timeout_s = 5.0;
  double max_speed_mps = 0.10;
  double min_speed_mps = 0.03;
  double max_turn_radps = 0.6;
  double heading_gain = 2.0;
  double lookahead_min_m = 0.12;
  double lookahead_max_m = 0.45;
  double lookahead_fraction = 0.5;  // of the distance left to the docked pose
  double align_lateral_m = 0.05;  // off the axis by more at staging: reposition first
  double align_yaw_rad = 0.15;
  double final_zone_m = 0.12;     // the last stretch, where the contacts must line up
  double final_lateral_m = 0.025;
  double final_yaw_rad = 0.08;
  double overshoot_m = 0.03;      // stop when the estimate is this far past the docked pose
  double charge_wait_s = 5.0;     // nav2_docking: wait up to 5 s for charging
  double stall_time_s = 1.0;
  int max_retries = 3;
  double filter_coef = 0.1;       // nav2_docking's dock pose filter (position)
  // The dock's heading is a 1-D Kalman filter: the prior's uncertainty (localization's heading
  // about the dock), the PnP heading's per-frame error growing with range (measured in the
  // docking trials: 0.016 rad at 0.2 m, 0.037 at 0.4 m, 0.06 at 0.8 m; frames correlate
  // ~0.6 at lag 1, so the sigma is inflated to count them as ~1 in 5 independent), and the drift
  // odometry adds when the robot turns.
  double prior_yaw_sigma_rad = 2.0 * M_PI / 180.0;
  double pnp_yaw_sigma_per_m = 0.2;
  double odom_yaw_drift_frac = 0.01;
  // Per fused frame: a wheel slip turns the robot without odometry knowing, so the filter must
  // never grow so sure of itself that close-range PnP cannot pull it (a floor on the gain).
  double dock_yaw_walk_rad = 0.003;
  // Speed cap for every docking motion, reversing onto the plate above all: from the moment
  // the approach must stop (a stop-zone fault for what is behind, the overshoot check) the
  // robot covers v·T + v²/(2a) before it is at rest, T the detection and reaction latency and
  // a the braking deceleration (SafetyMonitor::latency_s, SafetyParams::stop_decel_mps2; the
  // executor copies both). It must come to rest within reverse_stop_distance_m: the gap
  // between the docked robot's rear and the dock's back wall, which the stop zone leaves out
  // (marker_behind_plate_m − (footprint radius 0.60 − docked_offset_m) = 0.05 m).
  double reverse_stop_distance_m = 0.05;
  double stop_latency_s = 0.17;
  double stop_decel_mps2 = 0.8;
};

// The speed no docking motion exceeds: max_speed_mps, capped to stop within
// reverse_stop_distance_m.
double docking_speed_cap_mps(const DockingParams& p);
// The dock's body (DockGeometry's wall and housing) as the stop zone leaves it out, dock frame.
DockBody dock_body(const DockGeometry& g);

enum class DockPhase : std::uint8_t {
  idle, searching, repositioning, approaching, waiting_for_charge, docked, failed
};
const char* to_string(DockPhase p);

enum class StepResult : std::uint8_t { running, succeeded, failed };

struct VelocityCommand {
  double v_mps = 0.0;
  double w_radps = 0.0;
};

class DockingController {
 public:
  explicit DockingController(const DockingParams& p) : p_(p) {}
  // `dock_in_odom`: the dock pose in the odometry frame as localization believes it (a prior
  // the marker refines).
  void start(double t_s, const Pose2& dock_in_odom);
  // One control cycle. `marker` is nullptr when no new detection arrived since the last cycle.
  StepResult update(double t_s, const Pose2& odom, bool charging, const MarkerObservation* marker,
                    VelocityCommand& cmd);
  void stop() { phase_ = DockPhase::idle; }

  // The robot's heading in the dock frame by the current estimate (the detector's prior).
  double yaw_prior_in_dock(const Pose2& odom) const;
  Pose2 robot_in_dock(const Pose2& odom) const { return pose_relative(dock_odom_, odom); }
  Pose2 dock_in_odom() const { return dock_odom_; }
  DockPhase phase() const { return phase_; }
  int attempts() const { return attempts_; }
  int detections() const { return detections_; }

 private:
  void fuse(const Pose2& odom, const MarkerObservation& m);
  StepResult retry(double t_s);
  void begin_reposition(double t_s);
  bool reposition(const Pose2& r, VelocityCommand& cmd);
  void approach(const Pose2& r, VelocityCommand& cmd) const;

  DockingParams p_;
  DockPhase phase_ = DockPhase::idle;
  Pose2 dock_odom_;
  double dock_yaw_var_ = 0.0;     // the filtered dock heading's variance, rad²
  double fused_odom_yaw_rad_ = 0.0;  // odometry heading at the last fusion (drift bookkeeping)
  bool have_marker_ = false;
  int attempts_ = 0;
  int detections_ = 0;
  int reposition_step_ = 0;
  double phase_start_s_ = 0.0;
  double last_detection_s_ = -1e9;
  Pose2 stall_ref_;
  double stall_ref_s_ = 0.0;
};

// Leaves the dock: forward along the dock axis until the staging distance, holding the axis.
class UndockController {
 public:
  explicit UndockController(const DockingParams& p) : p_(p) {}
  void start(const Pose2& dock_in_odom) { dock_odom_ = dock_in_odom; }
  StepResult update(const Pose2& odom, VelocityCommand& cmd) const;

 private:
  DockingParams p_;
  Pose2 dock_odom_;
};

}  // namespace swath::exec
