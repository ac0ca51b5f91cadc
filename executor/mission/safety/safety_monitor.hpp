// Failsafes that override the mission: each one, when enabled, stops the wheels and the tool.
// Geofence breaches latch (an operator must look); the others clear once the condition has
// been gone for `clear_hold_s`, so a flickering sensor cannot make the robot lurch.
#pragma once

#include <cstdint>

#include "formats/geo/geometry.hpp"

namespace swath::exec {

struct SafetyParams {
  bool geofence_enabled = true;
  double geofence_margin_m = 0.30;   // stop when the pose is this far outside the boundary
  bool stale_sensors_enabled = true;
  double gnss_timeout_s = 1.0;
  double lidar_timeout_s = 0.5;
  double base_timeout_s = 0.3;
  bool localization_enabled = true;
  double max_pose_sigma_m = 0.30;
  double max_yaw_sigma_rad = 0.15;
  bool stop_zone_enabled = true;
  double stop_zone_m = 0.90;          // nearest LiDAR hit from the reference point
  bool estop_enabled = true;          // the base's e-stop (a hardware stop also acts on its own)
  bool rearm_after_estop = true;      // re-arm the base once the e-stop is released
  double clear_hold_s = 1.0;
};

enum SafetyFault : std::uint16_t {
  kFaultNone = 0,
  kFaultGeofence = 1u << 0,
  kFaultGnssStale = 1u << 1,
  kFaultLidarStale = 1u << 2,
  kFaultBaseStale = 1u << 3,
  kFaultLocalization = 1u << 4,
  kFaultStopZone = 1u << 5,
  kFaultEstop = 1u << 6,
};
// A comma-separated list of the fault names in `faults` ("" for none), in a static buffer-free
// form: writes into `out` (at least 128 bytes) and returns it.
const char* describe_faults(std::uint16_t faults, char* out, std::size_t size);

struct SafetyInputs {
  double t_s = 0.0;
  Pose2 pose;
  double pose_sigma_m = 0.0;
  double yaw_sigma_rad = 0.0;
  double last_gnss_s = -1e300;   // times the sensor data last arrived
  double last_lidar_s = -1e300;
  double last_base_s = -1e300;
  double nearest_obstacle_m = 1e300;
  bool estop = false;
};

class SafetyMonitor {
 public:
  SafetyMonitor(const SafetyParams& p, Ring boundary);
  // Returns the active faults (what stops the robot now).
  std::uint16_t update(const SafetyInputs& in);
  std::uint16_t faults() const { return active_; }
  bool stop() const { return active_ != kFaultNone; }
  // How far outside the boundary the pose is (negative inside), metres.
  double outside_distance_m(Point2 p) const;
  std::uint32_t geofence_breaches() const { return breaches_; }
  // Clears the latched geofence stop (operator action).
  void reset_geofence() { latched_ &= static_cast<std::uint16_t>(~kFaultGeofence); }

 private:
  SafetyParams p_;
  Ring boundary_;
  std::uint16_t active_ = kFaultNone;
  std::uint16_t latched_ = kFaultNone;
  double last_bad_s_[8] = {};
  std::uint32_t breaches_ = 0;
};

}  // namespace swath::exec
