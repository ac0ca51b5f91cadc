// Failsafes that override the mission: each one, when enabled, stops the wheels and the tool.
// Geofence breaches latch (an operator must look); the others clear once the condition has
// been gone for `clear_hold_s`, so a flickering sensor cannot make the robot lurch.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "executor/mission/safety/hard_edges.hpp"
#include "formats/geo/geometry.hpp"
#include "formats/route/route.hpp"

namespace swath::exec {

struct SafetyParams {
  bool geofence_enabled = true;
  double geofence_margin_m = 0.30;   // stop when the pose is this far outside the boundary
  // At a hard boundary edge (the route's edges section: a wall, fence, ditch or road) the
  // footprint is judged, not the reference point: it overlapping the edge by more than this is a
  // breach (latched). Approaching one is the stop zone's (hard_edge_spacing_m): the planner
  // keeps the centre delta = 0.65 m from it, only 5 cm beyond the 0.60 m footprint, so any
  // margin wider than that would stop the robot on its own path. 2 cm: the Mid-360's range error
  // and well under a 5 cm costmap cell, so localization noise at delta never latches.
  double geofence_hard_margin_m = 0.02;
  // Hard edges enter the stop zone as mapped-obstacle points this far apart along the edge:
  // the local costmap's cell (nav::LocalCostmapParams::resolution_m, 5 cm), what a LiDAR sees
  // of a wall after rasterisation.
  double hard_edge_spacing_m = 0.05;
  bool stale_sensors_enabled = true;
  double gnss_timeout_s = 1.0;
  double lidar_timeout_s = 0.5;
  double base_timeout_s = 0.3;
  bool localization_enabled = true;
  // Localization: the position must rest on a trusted (RTK-fixed) fix or on wheel odometry
  // within the localizer's error model of it (loc::LocalizerConfig::odom_*); its sigma is no
  // guide either way: Table 1's Q passes 0.30 m within 2 s of the last fix whatever the robot
  // does, and a float fix fused once the allowance is spent brings it back under 0.30 m while
  // it can be metres off (so a sigma bound starts and stops the robot every few seconds). A yaw
  // sigma above max_yaw_sigma_rad stops the robot once the heading is not within the model's
  // allowance either (untrusted headings are never fused, so there the sigma is a guide).
  double max_yaw_sigma_rad = 0.15;
  // Stop zone in the style of Nav2's collision monitor: the footprint with a small ring around
  // it, swept ahead along the current motion (v, w) for the distance driven in stop_time_s
  // plus the braking distance (Nav2's time_before_collision). A fixed radius around the reference point
  // cannot work: the planner may route the reference point δ = 0.65 m from a mapped obstacle,
  // only 5 cm beyond the 0.60 m footprint, so anything wider than that freezes the robot beside
  // obstacles the map already knows, while only what lies ahead can be driven into.
  bool stop_zone_enabled = true;
  double stop_ring_m = 0.02;          // around the footprint; kept inside δ - footprint (5 cm)
  // Proportional to speed, so a slow tight turn beside an obstacle at δ is not stopped for
  // where the arc would be a second later.
  double stop_time_s = 0.5;
  double stop_decel_mps2 = 0.8;       // braking distance at this deceleration on top
  int stop_min_points = 4;            // hits needed (Nav2's min_points): one noisy return is not an obstacle
  double footprint_radius_m = 0.60;   // the route's (apply_route_robot)
  // A person walking towards the robot (ISO 13855: S = K·T + C). Points that may be a walking
  // person (neither on a mapped obstacle nor static, see static_after_s): the zone around
  // them grows by K·T while the robot moves, T the time from the person stepping in to the
  // robot at rest: a LiDAR frame, an executor cycle, a CAN command period, and the braking time
  // |v| / stop_decel_mps2. C is stop_ring_m: the Mid-360's rings see a leg at every height of
  // the band, so no reach-over allowance.
  bool approach_allowance_enabled = true;
  double approach_speed_mps = 1.6;    // K: ISO 13855's walking speed, 1600 mm/s
  // A point whose local-costmap cell (or a neighbour: nav::LocalCostmap::occupied_near_since_s)
  // has been held occupied this long is static (a box, a standing person) and gets only the
  // robot's own zone: a person walking at K leaves a 5 cm cell within 0.03 s, and a cell held
  // 1 s means a surface stayed within 10 cm for that second. A standing person who starts
  // walking moves into cells that are new again within a scan. Equal to clear_hold_s, so a stop
  // for a static obstacle just come into view clears as a stop does: by the time the hold is
  // over its cells are static. At least two LiDAR frames (robot_config checks).
  double static_after_s = 1.0;
  double scan_period_s = 0.10;        // Livox Mid-360 point-cloud frame, 10 Hz (datasheet)
  double cycle_period_s = 0.05;       // the executor's 20 Hz loop
  double can_period_s = 0.02;         // WheelCmd every 20 ms (firmware_bridge/PROTOCOL.md)
  // A point this close to a mapped obstacle is on it: the global grid's cell diagonal (a
  // polygon is rasterised at 5 cm cell centres, 0.071 m) plus the Mid-360's 2 cm range error.
  double mapped_tolerance_m = 0.10;
  // Around the dock's body (DockBody): the error of the robot's position relative to the dock,
  // the route's RTK-surveyed dock and the RTK-fixed pose each 3σ ≈ 0.06 m (Table 1's 0.02 m),
  // √2 · 0.06 ≈ 0.085 m, and 1° of heading error 1 m away (the zone's reach at docking speed).
  // Not widened by the localizer's yaw sigma: while docking the marker places the dock whatever
  // that sigma is, and a body widened by it would cover the plate the robot reverses onto.
  double dock_margin_m = 0.10;
  bool estop_enabled = true;          // the base's e-stop (a hardware stop also acts on its own)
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
  // The localizer has no pose yet (no fix, not docked): the robot holds still. Not a geofence
  // or localization fault: those judge a pose, and (0, 0) before the first fix may lie outside
  // the field, which latched a geofence stop for good. Clears as soon as a pose exists.
  kFaultNoPose = 1u << 7,
};
// A comma-separated list of the fault names in `faults` ("" for none), in a static buffer-free
// form: writes into `out` (at least 128 bytes) and returns it.
const char* describe_faults(std::uint16_t faults, char* out, std::size_t size);

// Ground outside the boundary the robot may use: a polyline and the half width around it.
struct Corridor {
  std::vector<Point2> path;
  double half_width_m = 0.0;
  std::vector<Point2> mouth;  // the part of `path` that rounds the mouth at the boundary
  // Signed distance from p to the band (negative inside); +inf when there is no corridor.
  double signed_distance_m(Point2 p) const;
};

// The dock's access lane, for a dock at the edge of the site: from the contact plate to the
// staging pose (the undocking path) and on along the route's leading transit until it is inside
// the boundary by the half width, widened by `half_width_m` (the footprint radius), its mouth at
// the boundary rounded to a disc of twice the half width. Empty when
// the dock and the staging pose are inside the boundary by that much already: then nothing
// outside the boundary becomes admissible.
Corridor dock_corridor(const Route& route, double half_width_m);

// The dock's own body (its back wall with the marker, the housing behind it) as a box in the
// dock frame D of executor/dock_marker/dock_geometry.hpp (origin at the contact plate, x out of
// the dock): x in [back_x_m, front_x_m], |y| <= half_width_m. LiDAR points on it, and only
// those, are left out of the stop zone, so the zone stays on while docking, charging and
// undocking and still stops for a person or a box beside or behind the robot.
struct DockBody {
  double front_x_m = 0.0;
  double back_x_m = 0.0;
  double half_width_m = 0.0;
  bool empty() const { return !(front_x_m > back_x_m) || !(half_width_m > 0.0); }
};

// T of ISO 13855 without the braking time: a LiDAR frame, an executor cycle and a CAN command
// period, from an obstacle appearing to the base acting on the stop.
inline double detection_latency_s(const SafetyParams& p) { return p.scan_period_s + p.cycle_period_s + p.can_period_s; }

// Distance the robot covers from the moment an obstacle appears until it is at rest: the
// latency at speed plus the braking distance v² / (2a).
double stopping_distance_m(double v_mps, double latency_s, double decel_mps2);
// The speed whose stopping_distance_m is `distance_m` (0 for a distance <= 0).
double speed_for_stopping_distance_mps(double distance_m, double latency_s, double decel_mps2);

struct SafetyInputs {
  double t_s = 0.0;
  bool pose_valid = true;  // false until the localizer is initialised: pose and sigmas mean nothing
  Pose2 pose;
  double yaw_sigma_rad = 0.0;
  // The localizer vouches for the position / heading on odometry alone (loc::LocalizerHealth).
  bool position_within_allowance = false;
  bool heading_within_allowance = false;
  double last_gnss_s = -1e300;   // times the sensor data last arrived
  double last_lidar_s = -1e300;
  double last_base_s = -1e300;
  // LiDAR hits in the obstacle height band, body frame (x forward, y left, from the reference
  // point), and the motion the stop zone is swept along.
  std::span<const Point2> obstacle_points;
  // Obstacles the local costmap remembers where the LiDAR cannot see them now (below its
  // field of view near the robot: nav::LocalCostmap::blind_zone_obstacles), body frame. They
  // count as obstacle_points do.
  std::span<const Point2> remembered_points;
  // Since when the local costmap has held each point's cell or a neighbour occupied
  // (nav::LocalCostmap::occupied_near_since_s), one per point of obstacle_points /
  // remembered_points; a point without an entry (a shorter span) is new.
  std::span<const double> obstacle_occupied_since_s;
  std::span<const double> remembered_occupied_since_s;
  // The robot's pose in the dock frame D (the docking controller's marker estimate while it
  // has one, else from the route's dock pose), for leaving the dock's body out of the zone.
  Pose2 robot_in_dock{1e9, 1e9, 0.0};
  double v_mps = 0.0;
  double w_radps = 0.0;
  bool estop = false;
};

class SafetyMonitor {
 public:
  SafetyMonitor(const SafetyParams& p, Ring boundary, Corridor corridor = {});
  // Returns the active faults (what stops the robot now).
  std::uint16_t update(const SafetyInputs& in);
  std::uint16_t faults() const { return active_; }
  bool stop() const { return active_ != kFaultNone; }
  // How far outside the admissible ground (boundary or dock corridor) the pose is (negative
  // inside), metres.
  double outside_distance_m(Point2 p) const;
  // Whether p lies in the dock lane (false without one).
  bool in_dock_lane(Point2 p) const { return corridor_.signed_distance_m(p) <= 0.0; }
  std::uint32_t geofence_breaches() const { return breaches_; }
  // Clears the latched geofence stop (operator action).
  void reset_geofence() { latched_ &= static_cast<std::uint16_t>(~kFaultGeofence); }
  // The route's hard boundary edges: they stop the robot through the stop zone as a mapped
  // obstacle does, and the footprint overlapping one by more than geofence_hard_margin_m latches
  // the geofence. Reserves the buffer of edge points the stop zone samples each cycle.
  void set_hard_edges(const Route& route);
  // Stop-zone hits on the hard edges for the pose and motion of `in` (mapped-obstacle points:
  // the robot's own zone, no approach allowance), the dock lane and approach left out.
  // Allocation-free.
  int hard_edge_hits(const SafetyInputs& in);
  // How far the footprint at p reaches past the nearest hard edge (negative: its clearance);
  // -infinity without hard edges, in the dock lane or on the dock's approach.
  double hard_edge_overlap_m(Point2 p) const;

  // Length of the swept zone ahead of the footprint at speed |v_mps| (0 at a standstill, where
  // only the ring counts: turning in place sweeps nothing beyond a round footprint).
  double stop_zone_length_m(double v_mps) const;
  // ISO 13855's K·T for the motion (v, w): how far a walking person comes before the robot is
  // at rest; 0 while the robot stands still (it then reaches no one).
  double approach_allowance_m(double v_mps, double w_radps) const;
  // Detection and reaction latency T without the braking time (scan + cycle + CAN), seconds.
  double latency_s() const { return detection_latency_s(p_); }
  // Farthest a point can be from the reference point and still be in the zone at `max_speed`,
  // approach allowance included: points beyond need not be kept.
  double stop_zone_reach_m(double max_speed_mps) const;
  // Number of points inside the zone for the motion (v, w), the zone grown by `grow_m` (the
  // robot's own motion only for 0).
  int stop_zone_hits(std::span<const Point2> points, double v_mps, double w_radps, double grow_m = 0.0) const;
  // The zone as update() applies it at time t_s: points on the dock's body are left out,
  // points on a mapped obstacle or static (occupied_since_s[i] at least static_after_s before
  // t_s) count within the zone of the robot's motion, all others within the zone grown by the
  // approach allowance. `robot` is the pose in the world, `robot_in_dock` in D.
  int stop_zone_hits_classified(std::span<const Point2> points, std::span<const double> occupied_since_s,
                                double t_s, const Pose2& robot, const Pose2& robot_in_dock, double v_mps,
                                double w_radps) const;

  // Mapped obstacles (the route's): LiDAR points on them cannot walk.
  void set_mapped_obstacles(std::vector<Ring> obstacles);
  bool on_mapped_obstacle(Point2 world) const;
  void set_dock_body(const DockBody& body) { dock_body_ = body; }
  bool on_dock_body(Point2 body_point, const Pose2& robot_in_dock) const;

 private:
  struct Sweep;
  Sweep sweep(double v_mps, double w_radps) const;
  // Which points stand still: those whose cell has been occupied since static_before_s or earlier.
  struct Standing {
    std::span<const double> occupied_since_s;
    double static_before_s = -INFINITY;
    bool operator()(std::size_t i) const { return i < occupied_since_s.size() && occupied_since_s[i] <= static_before_s; }
  };
  int count_in_zone(std::span<const Point2> points, const Pose2& robot, const Pose2& robot_in_dock,
                    const Sweep& s, bool classify, double allowance_m, const Standing& standing) const;

  SafetyParams p_;
  Ring boundary_;
  Corridor corridor_;
  HardEdgeFence hard_edges_;
  std::vector<Point2> edge_points_;  // hard_edge_hits' buffer, sized by set_hard_edges
  std::vector<Ring> mapped_;
  std::vector<std::array<double, 4>> mapped_box_;  // per mapped obstacle: min x, min y, max x, max y
  DockBody dock_body_;
  std::uint16_t active_ = kFaultNone;
  std::uint16_t latched_ = kFaultNone;
  double last_bad_s_[8] = {};  // per held fault bit (1..6)
  std::uint32_t breaches_ = 0;
};

}  // namespace swath::exec
