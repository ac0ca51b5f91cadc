// Every failsafe in its enabled and disabled state (ArduPilot's habit, FACTS.md).
#include "executor/mission/safety/safety_monitor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace swath::exec {
namespace {

const Ring kField{{0, 0}, {20, 0}, {20, 10}, {0, 10}};

// A pedestrian's legs: a 0.3 m wide cluster of hits, its near edge `ahead_m` in front.
std::vector<Point2> person_at(double ahead_m, double lateral_m = 0.0) {
  std::vector<Point2> pts;
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) pts.push_back({ahead_m + 0.05 * k, lateral_m - 0.15 + 0.075 * i});
  return pts;
}
const std::vector<Point2> kPersonAhead = person_at(0.80);

// Healthy inputs at time t, well inside the field.
SafetyInputs healthy(double t) {
  SafetyInputs in;
  in.t_s = t;
  in.pose = {5, 5, 0};
  in.yaw_sigma_rad = 0.01;
  in.position_within_allowance = in.heading_within_allowance = true;  // RTK fixed
  in.last_gnss_s = in.last_lidar_s = in.last_base_s = t;
  in.v_mps = 0.4;  // covering at the nominal speed, nothing near
  return in;
}

std::string names(std::uint16_t f) {
  char buf[160];
  return describe_faults(f, buf, sizeof buf);
}

struct Case {
  const char* name;
  SafetyFault fault;
  void (*disable)(SafetyParams&);
  void (*break_it)(SafetyInputs&);
};

const Case kCases[] = {
    {"geofence", kFaultGeofence, [](SafetyParams& p) { p.geofence_enabled = false; },
     [](SafetyInputs& in) { in.pose = {20.5, 5, 0}; }},
    {"gnss_stale", kFaultGnssStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_gnss_s = in.t_s - 1.5; }},
    {"lidar_stale", kFaultLidarStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_lidar_s = in.t_s - 0.8; }},
    {"base_stale", kFaultBaseStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_base_s = in.t_s - 0.5; }},
    {"localization", kFaultLocalization, [](SafetyParams& p) { p.localization_enabled = false; },
     [](SafetyInputs& in) { in.position_within_allowance = false; }},
    {"stop_zone", kFaultStopZone, [](SafetyParams& p) { p.stop_zone_enabled = false; },
     [](SafetyInputs& in) { in.obstacle_points = kPersonAhead; }},
    {"estop", kFaultEstop, [](SafetyParams& p) { p.estop_enabled = false; },
     [](SafetyInputs& in) { in.estop = true; }},
};

TEST(Safety, HealthyInputsRaiseNothing) {
  SafetyMonitor m({}, kField);
  for (double t = 0; t < 5; t += 0.05) EXPECT_EQ(m.update(healthy(t)), kFaultNone);
  EXPECT_FALSE(m.stop());
}

TEST(Safety, EachFailsafeStopsWhenEnabled) {
  for (const Case& c : kCases) {
    SafetyMonitor m({}, kField);
    m.update(healthy(0));
    SafetyInputs bad = healthy(1);
    c.break_it(bad);
    EXPECT_EQ(m.update(bad), c.fault) << c.name;
    EXPECT_TRUE(m.stop()) << c.name;
    EXPECT_EQ(names(m.faults()), c.name);
  }
}

TEST(Safety, EachFailsafeIsSilentWhenDisabled) {
  for (const Case& c : kCases) {
    SafetyParams p;
    c.disable(p);
    SafetyMonitor m(p, kField);
    SafetyInputs bad = healthy(1);
    c.break_it(bad);
    EXPECT_EQ(m.update(bad) & c.fault, 0) << c.name;
  }
}

// A large yaw sigma alone (the dual-antenna yaw lost a second ago: Table 1's Q) must let the
// robot drive on while the localizer vouches for the heading on odometry, or the
// course-over-ground fallback, which needs 1.5 m of motion, could never take over. The position
// must always be vouched for: a fused float fix has a small sigma and can be metres off.
TEST(Safety, LocalizationStopsOnlyBeyondTheOdometryAllowance) {
  const SafetyParams p;
  struct Way {
    double yaw_sigma_rad;
    bool position_allowance, heading_allowance;
    std::uint16_t expect;
  };
  const Way ways[] = {
      {0.5, true, true, kFaultNone},            // heading lost, fallback filling; or RTK float
      {0.5, true, false, kFaultLocalization},   // heading allowance spent
      {0.01, true, false, kFaultNone},          // small yaw sigma: the sigma is a guide
      {0.01, false, true, kFaultLocalization},  // position allowance spent, float fused
      {0.5, false, false, kFaultLocalization},
  };
  for (const Way& w : ways) {
    SafetyMonitor m(p, kField);
    SafetyInputs in = healthy(0);
    in.yaw_sigma_rad = w.yaw_sigma_rad;
    in.position_within_allowance = w.position_allowance;
    in.heading_within_allowance = w.heading_allowance;
    EXPECT_EQ(m.update(in), w.expect) << w.yaw_sigma_rad << " rad, position "
                                      << w.position_allowance << ", heading " << w.heading_allowance;
  }
}

TEST(Safety, GeofenceUsesTheMarginAndLatches) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.pose = {20.2, 5, 0};  // outside, but within the 0.3 m margin
  EXPECT_EQ(m.update(in), kFaultNone);
  EXPECT_NEAR(m.outside_distance_m({20.2, 5}), 0.2, 1e-9);
  EXPECT_NEAR(m.outside_distance_m({5, 5}), -5.0, 1e-9);
  in.pose = {20.4, 5, 0};
  EXPECT_EQ(m.update(in), kFaultGeofence);
  in = healthy(10);  // back inside: still stopped until an operator resets it
  EXPECT_EQ(m.update(in), kFaultGeofence);
  EXPECT_EQ(m.geofence_breaches(), 1u);
  m.reset_geofence();
  EXPECT_EQ(m.update(healthy(11)), kFaultNone);
}

// swath-exec's first cycle may come before the first GNSS fix: the localizer's pose is then
// (0, 0), which on seq01 lies outside the field. That must hold the robot as "no pose yet",
// not latch a geofence stop for good, and the pose's sigmas must not count either.
TEST(Safety, NoPoseYetHoldsWithoutJudgingThePose) {
  SafetyMonitor m({}, Ring{{2, 2}, {20, 2}, {20, 10}, {2, 10}});
  SafetyInputs in = healthy(0);
  in.pose_valid = false;
  in.pose = {0, 0, 0};
  in.yaw_sigma_rad = 1e9;
  in.position_within_allowance = in.heading_within_allowance = false;
  EXPECT_EQ(m.update(in), kFaultNoPose);
  EXPECT_TRUE(m.stop());
  EXPECT_EQ(names(m.faults()), "no_pose");
  EXPECT_EQ(m.geofence_breaches(), 0u);
  // The first fix: the pose is inside and the robot may go at once.
  EXPECT_EQ(m.update(healthy(0.05)), kFaultNone);
  // A valid pose outside the field still latches.
  in = healthy(0.1);
  in.pose = {0, 0, 0};
  EXPECT_EQ(m.update(in), kFaultGeofence);
}

TEST(Safety, TransientFaultsClearAfterTheHoldTime) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.obstacle_points = kPersonAhead;
  EXPECT_EQ(m.update(in), kFaultStopZone);
  EXPECT_EQ(m.update(healthy(0.5)), kFaultStopZone);  // held
  EXPECT_EQ(m.update(healthy(1.05)), kFaultNone);
}

TEST(Safety, SensorsNeverSeenAreStale) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.last_gnss_s = in.last_lidar_s = in.last_base_s = -1e300;
  EXPECT_EQ(m.update(in), kFaultGnssStale | kFaultLidarStale | kFaultBaseStale);
}

TEST(Safety, NaNSigmaIsDegraded) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.yaw_sigma_rad = std::nan("");
  in.heading_within_allowance = false;
  EXPECT_EQ(m.update(in), kFaultLocalization);
}

// Hits along a wall parallel to the path, `lateral_m` to the left, from 2 m behind to 2 m ahead.
std::vector<Point2> wall_beside(double lateral_m) {
  std::vector<Point2> pts;
  for (double x = -2.0; x <= 2.0; x += 0.02) pts.push_back({x, lateral_m});
  return pts;
}

TEST(StopZone, StopsForAPedestrianSteppingInFront) {
  const SafetyMonitor m({}, kField);
  // At 0.4 m/s the zone reaches 0.20 + 0.10 = 0.30 m ahead of the 0.62 m ring.
  EXPECT_NEAR(m.stop_zone_length_m(0.4), 0.30, 1e-9);
  EXPECT_GT(m.stop_zone_hits(person_at(0.85), 0.4, 0.0), 4);
  EXPECT_GT(m.stop_zone_hits(person_at(0.70, 0.3), 0.4, 0.0), 4);  // half in the way
  EXPECT_EQ(m.stop_zone_hits(person_at(1.10), 0.4, 0.0), 0);       // beyond the braking zone
  // The zone grows with speed: the same person is in it at 1 m/s.
  EXPECT_GT(m.stop_zone_hits(person_at(1.10), 1.0, 0.0), 4);
}

TEST(StopZone, DrivesAlongAnObstacleAtThePlannersMargin) {
  const SafetyMonitor m({}, kField);
  // The planner keeps the reference point δ = 0.65 m from mapped obstacles: no stop there,
  // where a 0.90 m radius around the reference point froze the robot (seq03, seq04).
  EXPECT_EQ(m.stop_zone_hits(wall_beside(0.65), 0.4, 0.0), 0);
  EXPECT_EQ(m.stop_zone_hits(wall_beside(-0.65), 0.4, 0.0), 0);
  // 1 cm from the body, it stops.
  EXPECT_GT(m.stop_zone_hits(wall_beside(0.61), 0.4, 0.0), 4);
  // Creeping round a corner towards it (seq04: 2.5 cm/s on a 0.16 m radius): the next half
  // second brings the body no closer than 3 cm, so no stop; at 0.4 m/s on that arc it would.
  EXPECT_EQ(m.stop_zone_hits(wall_beside(0.65), 0.025, 0.16), 0);
  EXPECT_GT(m.stop_zone_hits(wall_beside(0.65), 0.4, 2.56), 4);
}

TEST(StopZone, IsSweptAlongTheMotion) {
  const SafetyMonitor m({}, kField);
  const auto ahead = person_at(0.70);
  EXPECT_GT(m.stop_zone_hits(ahead, 0.4, 0.0), 4);
  EXPECT_EQ(m.stop_zone_hits(ahead, 0.0, 0.0), 0);    // standing: nothing sweeps
  EXPECT_EQ(m.stop_zone_hits(ahead, 0.0, 0.6), 0);    // turning in place: a round body sweeps nothing
  EXPECT_EQ(m.stop_zone_hits(ahead, -0.15, 0.0), 0);  // backing away from it
  const auto behind = person_at(-0.75);
  EXPECT_GT(m.stop_zone_hits(behind, -0.15, 0.0), 4);  // backing into it
  EXPECT_EQ(m.stop_zone_hits(behind, 0.4, 0.0), 0);
  // Turning left (0.4 m radius) away from a post ahead on the right; straight on hits it.
  const std::vector<Point2> post(5, Point2{0.80, -0.25});
  EXPECT_GT(m.stop_zone_hits(post, 0.4, 0.0), 4);
  EXPECT_EQ(m.stop_zone_hits(post, 0.4, 1.0), 0);
  EXPECT_GT(m.stop_zone_hits(post, 0.4, -1.0), 4);
}

TEST(StopZone, TouchingTheRingStopsInAnyDirection) {
  const SafetyMonitor m({}, kField);
  const std::vector<Point2> touching(5, Point2{0.0, 0.61});
  EXPECT_EQ(m.stop_zone_hits(touching, 0.0, 0.0), 5);
  EXPECT_EQ(m.stop_zone_hits(touching, -0.15, 0.0), 5);
}

TEST(StopZone, NeedsMinPointsAndUsesTheRoutesFootprint) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  const std::vector<Point2> three(3, Point2{0.8, 0.0}), four(4, Point2{0.8, 0.0});
  in.obstacle_points = three;  // a few noisy returns
  EXPECT_EQ(m.update(in), kFaultNone);
  in.obstacle_points = four;
  EXPECT_EQ(m.update(in), kFaultStopZone);
  // A bigger robot's footprint reaches what the default one does not.
  SafetyParams big;
  big.footprint_radius_m = 0.90;
  EXPECT_GT(SafetyMonitor(big, kField).stop_zone_hits(wall_beside(0.65), 0.4, 0.0), 4);
}

// The dock's back wall as the LiDAR sees it: hits along its face, `ahead_x_m` in D from the
// plate, across its 0.6 m width, in the body frame of a robot at `r` in D.
std::vector<Point2> dock_wall_in_body(const Pose2& r, double wall_x_m = -0.30) {
  std::vector<Point2> pts;
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  for (double y = -0.30; y <= 0.30; y += 0.02) {
    const double dx = wall_x_m - r.x_m, dy = y - r.y_m;
    pts.push_back({c * dx + s * dy, -s * dx + c * dy});
  }
  return pts;
}

// A box's face in D (x, y centre), 0.3 m wide across the axis, in the body frame of `r`.
std::vector<Point2> box_in_dock_frame(const Pose2& r, double x_m, double y_m) {
  std::vector<Point2> pts;
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  for (double y = y_m - 0.15; y <= y_m + 0.15; y += 0.03) {
    const double dx = x_m - r.x_m, dy = y - r.y_m;
    pts.push_back({c * dx + s * dy, -s * dx + c * dy});
  }
  return pts;
}

const DockBody kDockBody{-0.30, -0.45, 0.30};  // the marker wall: 0.15 m deep, 0.6 m wide

// The monitor with ISO 13855's approach allowance on (robot.toml approach_allowance_enabled).
SafetyParams with_allowance() {
  SafetyParams p;
  p.approach_allowance_enabled = true;
  return p;
}

// Reversing onto the plate (the robot 0.25 m past docked, heading +x in D, v < 0), the zone
// stays on: the dock's own wall does not trip it, a box or a person behind the robot does.
TEST(StopZone, StaysOnWhileDockingAndLeavesOutOnlyTheDocksBody) {
  SafetyMonitor m(with_allowance(), kField);
  m.set_dock_body(kDockBody);
  const Pose2 r{0.60, 0.0, 0.0};
  SafetyInputs in = healthy(0);
  in.robot_in_dock = r;
  in.v_mps = -0.10;
  const auto wall = dock_wall_in_body(r);
  ASSERT_GT(m.stop_zone_hits(wall, -0.10, 0.0, m.approach_allowance_m(-0.10, 0.0)), 4);  // in the zone
  in.obstacle_points = wall;
  EXPECT_EQ(m.update(in), kFaultNone);
  // A box on the plate between the robot and the wall.
  const auto box = box_in_dock_frame(r, -0.05, 0.0);
  std::vector<Point2> both = wall;
  both.insert(both.end(), box.begin(), box.end());
  in.t_s = 0.05;
  in.obstacle_points = both;
  EXPECT_EQ(m.update(in), kFaultStopZone);
  // A person beside the dock, off its body.
  SafetyMonitor m2(with_allowance(), kField);
  m2.set_dock_body(kDockBody);
  const auto person = box_in_dock_frame(r, -0.20, 0.55);
  in.obstacle_points = person;
  EXPECT_EQ(m2.update(in), kFaultStopZone);
  // Charging on the plate, standing: the wall 5 cm behind the body is outside the ring anyway,
  // and a hand on the robot stops it (no undocking into it).
  SafetyMonitor m3(with_allowance(), kField);
  m3.set_dock_body(kDockBody);
  in.robot_in_dock = {0.35, 0.0, 0.0};
  in.v_mps = 0.0;
  const auto wall_charging = dock_wall_in_body(in.robot_in_dock);
  in.obstacle_points = wall_charging;
  EXPECT_EQ(m3.update(in), kFaultNone);
  const std::vector<Point2> hand(5, Point2{0.0, 0.61});
  in.obstacle_points = hand;
  EXPECT_EQ(m3.update(in), kFaultStopZone);
}

// Reversing sweeps the zone behind the robot: a box 0.3 m behind the body stops the reverse
// approach; driving forwards away from it does not.
TEST(StopZone, ReverseSweepsBehind) {
  const SafetyMonitor m(with_allowance(), kField);
  const auto behind = person_at(-0.95);
  const double reverse = m.approach_allowance_m(-0.10, 0.0);
  EXPECT_GT(m.stop_zone_hits(behind, -0.10, 0.0, reverse), 4);
  EXPECT_EQ(m.stop_zone_hits(behind, 0.10, 0.0, 0.0), 0);
}

// ISO 13855: S = K·T + C with K = 1.6 m/s and T the latency (scan 0.1 s, cycle 0.05 s, CAN
// 0.02 s) plus the braking time v / a.
TEST(StopZone, SizedForAPersonWalkingTowardsTheRobot) {
  const SafetyMonitor m(with_allowance(), kField);
  EXPECT_NEAR(m.latency_s(), 0.17, 1e-12);
  EXPECT_NEAR(m.approach_allowance_m(0.4, 0.0), 1.6 * (0.17 + 0.4 / 0.8), 1e-12);
  EXPECT_NEAR(m.approach_allowance_m(0.0, 1.0), 1.6 * 0.17, 1e-12);  // turning in place
  EXPECT_EQ(m.approach_allowance_m(0.0, 0.0), 0.0);                  // standing reaches no one
  // A person 1.3 m ahead at 0.4 m/s: beyond the robot's own 0.92 m, within K·T of it.
  SafetyInputs in = healthy(0);
  in.obstacle_points = kPersonAhead;
  const auto far_person = person_at(1.30);
  in.obstacle_points = far_person;
  SafetyMonitor a(with_allowance(), kField);
  EXPECT_EQ(m.stop_zone_hits(far_person, 0.4, 0.0), 0);
  EXPECT_EQ(a.update(in), kFaultStopZone);
  // The same person beside the robot, 1.3 m to the left: it can walk into the side.
  SafetyMonitor b(with_allowance(), kField);
  const auto beside = person_at(-0.05, 1.30);
  in.obstacle_points = beside;
  EXPECT_EQ(b.update(in), kFaultStopZone);
  EXPECT_GE(m.stop_zone_reach_m(0.4), 0.62 + 0.30 + 1.072 - 1e-9);
}

// Hits on a mapped obstacle cannot walk: only the robot's own motion counts for them, so the
// robot passes mapped obstacles at the planner's δ = 0.65 m; the same wall unmapped stops it.
TEST(StopZone, MappedObstaclesGetOnlyTheRobotsMotion) {
  // A wall 0.65 m left of the robot at (5, 5) heading east: from x = 3 to 7, 0.2 m thick.
  const Ring wall{{3.0, 5.65}, {7.0, 5.65}, {7.0, 5.85}, {3.0, 5.85}};
  SafetyInputs in = healthy(0);
  const auto hits = wall_beside(0.65);
  in.obstacle_points = hits;
  SafetyMonitor mapped(with_allowance(), kField);
  mapped.set_mapped_obstacles({wall});
  EXPECT_TRUE(mapped.on_mapped_obstacle({5.0, 5.65}));
  EXPECT_FALSE(mapped.on_mapped_obstacle({5.0, 5.40}));
  EXPECT_EQ(mapped.update(in), kFaultNone);
  SafetyMonitor unmapped(with_allowance(), kField);
  EXPECT_EQ(unmapped.update(in), kFaultStopZone);
  // A person stepping off the mapped wall towards the robot is no longer explained by it.
  SafetyMonitor m2(with_allowance(), kField);
  m2.set_mapped_obstacles({wall});
  const auto person = person_at(0.0, 1.20);
  std::vector<Point2> both = hits;
  both.insert(both.end(), person.begin(), person.end());
  in.obstacle_points = both;
  EXPECT_EQ(m2.update(in), kFaultStopZone);
}

// A low box the LiDAR no longer sees (below its field of view near the robot) but the local
// costmap remembers stops the robot as a scan hit would.
TEST(StopZone, RememberedObstaclesCount) {
  SafetyMonitor m(with_allowance(), kField);
  SafetyInputs in = healthy(0);
  const auto box = person_at(0.85);
  in.remembered_points = box;
  EXPECT_EQ(m.update(in), kFaultStopZone);
  SafetyParams off;
  off.stop_zone_enabled = false;
  EXPECT_EQ(SafetyMonitor(off, kField).update(in), kFaultNone);
}

TEST(StopZone, ApproachAllowanceIsOnByDefaultAndCanBeTurnedOff) {
  EXPECT_GT(SafetyMonitor({}, kField).approach_allowance_m(0.4, 0.0), 1.0);
  SafetyParams off;
  off.approach_allowance_enabled = false;
  EXPECT_EQ(SafetyMonitor(off, kField).approach_allowance_m(0.4, 0.0), 0.0);
  SafetyInputs in = healthy(0);
  const auto far_person = person_at(1.30);
  in.obstacle_points = far_person;
  EXPECT_EQ(SafetyMonitor({}, kField).update(in), kFaultStopZone);
  EXPECT_EQ(SafetyMonitor(off, kField).update(in), kFaultNone);
}

// Points the local costmap has held occupied for static_after_s stand still (a box, a
// standing person): only the robot's own zone counts for them. A point 1.0 m ahead of the
// robot at 0.4 m/s is beyond its own 0.92 m and within K·T of it.
TEST(StopZone, StaticPointsGetOnlyTheRobotsOwnZone) {
  const SafetyParams p;
  ASSERT_TRUE(p.approach_allowance_enabled);
  SafetyInputs in = healthy(10.0);
  const auto ahead = person_at(1.0);
  in.obstacle_points = ahead;
  ASSERT_EQ(SafetyMonitor(p, kField).stop_zone_hits(ahead, 0.4, 0.0), 0);
  // Just appeared: its cells were first marked by this scan.
  std::vector<double> since(ahead.size(), 10.0);
  in.obstacle_occupied_since_s = since;
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultStopZone);
  // Held a little less than static_after_s: it may still walk.
  std::fill(since.begin(), since.end(), 10.0 - 0.9 * p.static_after_s);
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultStopZone);
  // Held longer than static_after_s: static.
  std::fill(since.begin(), since.end(), 10.0 - 1.5 * p.static_after_s);
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultNone);
  // A cell cleared and marked again is new again (the costmap resets it to now).
  since[0] = since[1] = since[2] = since[3] = 10.0;
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultStopZone);
  // Static points still stop the robot inside its own zone.
  const auto near = person_at(0.80);
  const std::vector<double> old(near.size(), 0.0);
  in.obstacle_points = near;
  in.obstacle_occupied_since_s = old;
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultStopZone);
  // Remembered (blind-zone) points are classified the same way.
  in.obstacle_points = {};
  in.obstacle_occupied_since_s = {};
  in.remembered_points = ahead;
  const std::vector<double> remembered_old(ahead.size(), 0.0);
  in.remembered_occupied_since_s = remembered_old;
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultNone);
  in.remembered_occupied_since_s = {};
  EXPECT_EQ(SafetyMonitor(p, kField).update(in), kFaultStopZone);
}

TEST(StopZone, StoppingDistanceAndTheSpeedThatMeetsIt) {
  EXPECT_NEAR(stopping_distance_m(0.2, 0.17, 0.8), 0.2 * 0.17 + 0.04 / 1.6, 1e-12);
  EXPECT_NEAR(stopping_distance_m(-0.2, 0.17, 0.8), stopping_distance_m(0.2, 0.17, 0.8), 1e-12);
  for (double d : {0.01, 0.05, 0.3}) {
    EXPECT_NEAR(stopping_distance_m(speed_for_stopping_distance_mps(d, 0.17, 0.8), 0.17, 0.8), d, 1e-12);
  }
  EXPECT_EQ(speed_for_stopping_distance_mps(0.0, 0.17, 0.8), 0.0);
}

// pv15-like: the dock stands 5 m west of the field, the route leaves east from staging.
Route dock_outside_route() {
  Route r;
  r.boundary = kField;
  r.dock = {-5.0, 5.0, 0.0};
  r.staging = {-4.3, 5.0, 0.0};
  for (double x = -4.3; x <= 3.0; x += 0.5) {
    Waypoint w;
    w.p = {x, 5.0};
    r.waypoints.push_back(w);
  }
  return r;
}

TEST(Geofence, DockCorridorAdmitsTheLaneOnly) {
  const Route r = dock_outside_route();
  const Corridor c = dock_corridor(r, 0.60);
  ASSERT_GE(c.path.size(), 3u);
  EXPECT_EQ(c.path.front(), r.dock.position());
  EXPECT_EQ(c.path[1], r.staging.position());
  EXPECT_GE(c.path.back().x, 0.6);  // it ends inside the field by the half width
  EXPECT_LT(c.path.back().x, 1.2);

  SafetyMonitor fenced({}, kField, c);
  auto breach = [&](Point2 p) {
    SafetyMonitor m({}, kField, c);
    SafetyInputs in = healthy(0);
    in.pose = {p.x, p.y, 0.0};
    return (m.update(in) & kFaultGeofence) != 0;
  };
  EXPECT_FALSE(breach({-4.9, 5.0}));   // docked
  EXPECT_FALSE(breach({-4.3, 5.0}));   // staging
  EXPECT_FALSE(breach({-2.0, 5.5}));   // on the lane, off its axis
  EXPECT_FALSE(breach({5.0, 5.0}));    // in the field
  EXPECT_TRUE(breach({-2.0, 6.0}));    // beside the lane: outside both
  EXPECT_TRUE(breach({-2.0, 3.9}));
  EXPECT_TRUE(breach({-6.0, 5.0}));    // behind the dock
  EXPECT_TRUE(breach({20.5, 5.0}));    // the far side is fenced as before
  EXPECT_TRUE(breach({-0.5, 8.0}));
  // Its mouth at the boundary is rounded to a 1.2 m disc: no sliver of outside ground between
  // lane and field, and no more than that.
  EXPECT_FALSE(breach({-0.5, 6.0}));
  EXPECT_TRUE(breach({-0.5, 6.6}));
  EXPECT_NEAR(fenced.outside_distance_m({-2.0, 6.0}), 0.4, 1e-9);
  // Without the corridor the dock itself is outside.
  SafetyMonitor plain({}, kField);
  SafetyInputs in = healthy(0);
  in.pose = {-4.9, 5.0, 0.0};
  EXPECT_EQ(plain.update(in), kFaultGeofence);
}

TEST(Geofence, DockInsideTheFieldAddsNoCorridor) {
  Route r = dock_outside_route();
  r.dock = {2.0, 5.0, 0.0};
  r.staging = {2.7, 5.0, 0.0};
  EXPECT_TRUE(dock_corridor(r, 0.60).path.empty());
}

}  // namespace
}  // namespace swath::exec
