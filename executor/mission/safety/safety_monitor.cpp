#include "executor/mission/safety/safety_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace swath::exec {

namespace {
constexpr const char* kNames[] = {"geofence", "gnss_stale", "lidar_stale", "base_stale",
                                  "localization", "stop_zone", "estop"};
}  // namespace

const char* describe_faults(std::uint16_t faults, char* out, std::size_t size) {
  std::size_t n = 0;
  if (size > 0) out[0] = '\0';
  for (int i = 0; i < 7; ++i) {
    if ((faults & (1u << i)) == 0) continue;
    const int w = std::snprintf(out + n, size - n, "%s%s", n ? "," : "", kNames[i]);
    if (w < 0 || static_cast<std::size_t>(w) >= size - n) break;
    n += static_cast<std::size_t>(w);
  }
  return out;
}

SafetyMonitor::SafetyMonitor(const SafetyParams& p, Ring boundary) : p_(p), boundary_(std::move(boundary)) {
  std::fill(std::begin(last_bad_s_), std::end(last_bad_s_), -1e300);
}

double SafetyMonitor::outside_distance_m(Point2 p) const {
  const std::size_t n = boundary_.size();
  if (n < 3) return 0.0;
  bool inside = false;
  double d = 1e300;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2 a = boundary_[i], b = boundary_[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
    d = std::min(d, point_segment_distance(p, a, b));
  }
  return inside ? -d : d;
}

std::uint16_t SafetyMonitor::update(const SafetyInputs& in) {
  std::uint16_t now = kFaultNone;
  if (p_.geofence_enabled && boundary_.size() >= 3 &&
      outside_distance_m(in.pose.position()) > p_.geofence_margin_m) {
    if ((latched_ & kFaultGeofence) == 0) ++breaches_;
    latched_ |= kFaultGeofence;
  }
  if (p_.stale_sensors_enabled) {
    if (in.t_s - in.last_gnss_s > p_.gnss_timeout_s) now |= kFaultGnssStale;
    if (in.t_s - in.last_lidar_s > p_.lidar_timeout_s) now |= kFaultLidarStale;
    if (in.t_s - in.last_base_s > p_.base_timeout_s) now |= kFaultBaseStale;
  }
  if (p_.localization_enabled &&
      (!(in.pose_sigma_m <= p_.max_pose_sigma_m) || !(in.yaw_sigma_rad <= p_.max_yaw_sigma_rad))) {
    now |= kFaultLocalization;
  }
  if (p_.stop_zone_enabled && in.nearest_obstacle_m < p_.stop_zone_m) now |= kFaultStopZone;
  if (p_.estop_enabled && in.estop) now |= kFaultEstop;

  // Hold each fault until it has been clear for clear_hold_s.
  std::uint16_t held = now;
  for (int i = 1; i < 7; ++i) {
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << i);
    if (now & bit) {
      last_bad_s_[i] = in.t_s;
    } else if (in.t_s - last_bad_s_[i] < p_.clear_hold_s) {
      held |= bit;
    }
  }
  active_ = static_cast<std::uint16_t>(held | latched_);
  return active_;
}

}  // namespace swath::exec
