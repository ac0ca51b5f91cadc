// Hard and soft boundary edges in the safety monitor: at a hard edge (wall, fence) the stop zone
// stops a robot heading into it as it does for a mapped obstacle, and the footprint overlapping
// it by more than geofence_hard_margin_m latches the geofence; at a soft edge the reference point
// may go geofence_margin_m beyond it (the paper's rule, as before).
#include "executor/mission/safety/hard_edges.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "executor/mission/safety/safety_monitor.hpp"

namespace swath::exec {
namespace {

// A 20 m x 10 m field: the south edge (edge 0) a fence, the others grass; dock and staging
// in the north-east, away from the fence.
Route fenced_field() {
  Route r;
  r.boundary = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
  r.boundary_edges = {EdgeKind::hard, EdgeKind::soft, EdgeKind::soft, EdgeKind::soft};
  r.dock = {18, 8, M_PI};
  r.staging = {17.3, 8, M_PI};
  return r;
}

SafetyInputs at(double x, double y, double t = 0.0) {
  SafetyInputs in;
  in.t_s = t;
  in.pose = {x, y, 0};
  in.yaw_sigma_rad = 0.01;
  in.position_within_allowance = in.heading_within_allowance = true;
  in.last_gnss_s = in.last_lidar_s = in.last_base_s = t;
  return in;
}

bool geofence_stops(const Route& route, double x, double y, bool with_kinds = true) {
  SafetyMonitor m({}, route.boundary);
  if (with_kinds) m.set_hard_edges(route);
  return (m.update(at(x, y)) & kFaultGeofence) != 0;
}

TEST(HardEdges, FootprintOverlappingAHardEdgeLatches) {
  const Route r = fenced_field();
  const SafetyParams p;
  // The planner's safety margin delta = 0.65 m: the footprint passes 5 cm from the fence.
  EXPECT_FALSE(geofence_stops(r, 5, 0.65));
  // Footprint 0.60 m, tolerance 0.02 m: a breach once the centre is nearer than 0.58 m.
  EXPECT_FALSE(geofence_stops(r, 5, p.footprint_radius_m - p.geofence_hard_margin_m + 0.01));
  EXPECT_TRUE(geofence_stops(r, 5, p.footprint_radius_m - p.geofence_hard_margin_m - 0.01));
  EXPECT_TRUE(geofence_stops(r, 5, 0.2));
  // Without the kinds (a 1.0 route) the same pose is only judged by its reference point.
  EXPECT_FALSE(geofence_stops(r, 5, 0.2, false));
  // The stop latches like any geofence stop.
  SafetyMonitor m({}, r.boundary);
  m.set_hard_edges(r);
  m.update(at(5, 0.5));
  EXPECT_NE(m.update(at(5, 5, 10.0)) & kFaultGeofence, 0);
  EXPECT_EQ(m.geofence_breaches(), 1U);
}

SafetyInputs moving(double x, double y, double yaw_rad, double v_mps, double t_s) {
  SafetyInputs in = at(x, y, t_s);
  in.pose.yaw_rad = yaw_rad;
  in.v_mps = v_mps;
  return in;
}

TEST(HardEdges, DrivingAlongAHardEdgeAtTheSafetyMarginDoesNotStop) {
  const Route r = fenced_field();
  SafetyMonitor m({}, r.boundary);
  m.set_hard_edges(r);
  // 10 m along the fence at 0.4 m/s, the centre at delta = 0.65 m, 20 Hz.
  for (int k = 0; k <= 500; ++k) {
    const double t_s = 0.05 * k;
    ASSERT_EQ(m.update(moving(2.0 + 0.4 * t_s, 0.65, 0.0, 0.4, t_s)), kFaultNone) << "t " << t_s;
  }
  // Turning in place there touches nothing either.
  SafetyInputs turn = moving(12.0, 0.65, 0.0, 0.0, 30.0);
  turn.w_radps = 0.5;
  EXPECT_EQ(m.update(turn), kFaultNone);
}

TEST(HardEdges, HeadingIntoAHardEdgeStopsBeforeTheFootprintTouchesIt) {
  const Route r = fenced_field();
  const SafetyParams p;
  SafetyMonitor m(p, r.boundary);
  m.set_hard_edges(r);
  // Straight at the fence at 0.4 m/s, the footprint 0.5 m from it. Once the monitor stops, the
  // robot keeps its speed for the detection latency (a scan, a cycle, a CAN period) and then
  // brakes at stop_decel_mps2.
  const double dt_s = 0.05;
  double y_m = p.footprint_radius_m + 0.5, v_mps = 0.4, t_s = 0.0, stop_at_s = -1.0;
  while (v_mps > 0.0) {
    const std::uint16_t f = m.update(moving(5.0, y_m, -M_PI / 2, v_mps, t_s));
    if (stop_at_s < 0.0 && f != kFaultNone) {
      ASSERT_NE(f & kFaultStopZone, 0) << "the stop zone stops it, not a breach";
      stop_at_s = t_s;
    }
    if (stop_at_s >= 0.0 && t_s - stop_at_s >= m.latency_s()) v_mps = std::max(0.0, v_mps - p.stop_decel_mps2 * dt_s);
    y_m -= v_mps * dt_s;
    t_s += dt_s;
    ASSERT_LT(t_s, 10.0) << "never stopped";
  }
  EXPECT_GT(y_m, p.footprint_radius_m) << "the footprint reached the fence";
  EXPECT_EQ(m.geofence_breaches(), 0U);
}

TEST(HardEdges, EdgePointsAreSampledNearTheRobotOnly) {
  const Route r = fenced_field();
  const HardEdgeFence f(r, 0.6);
  std::vector<Point2> out(f.point_capacity(0.05));
  EXPECT_GE(out.size(), 401U);  // the 20 m fence at 5 cm
  const std::size_t n = f.points_near({5, 0.65}, 1.0, 0.05, out);
  EXPECT_NEAR(static_cast<double>(n), 2 * std::sqrt(1.0 - 0.65 * 0.65) / 0.05, 2.0);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(out[i].y, 0.0, 1e-12);
    EXPECT_LE(std::hypot(out[i].x - 5, out[i].y - 0.65), 1.0 + 1e-9);
  }
  EXPECT_EQ(f.points_near({5, 5}, 1.0, 0.05, out), 0U);
  EXPECT_EQ(f.points_near({18, 0.5}, 1.0, 0.05, std::span<Point2>(out.data(), 3)), 3U);  // stops when full
}

TEST(HardEdges, SoftEdgesKeepTheReferencePointRule) {
  const Route r = fenced_field();
  // The footprint overhangs the north grass edge: no stop; the reference point 0.25 m beyond
  // it (within geofence_margin_m 0.30): no stop; 0.35 m beyond: stop.
  EXPECT_FALSE(geofence_stops(r, 5, 9.8));
  EXPECT_FALSE(geofence_stops(r, 5, 10.25));
  EXPECT_TRUE(geofence_stops(r, 5, 10.35));
  // Beside the fence's end, outside across the grass edge: the fence is 0.5 m away, clear.
  EXPECT_FALSE(geofence_stops(r, -0.2, 1.3));
}

TEST(HardEdges, OverlapMeasuresTheFootprintAgainstTheNearestHardEdge) {
  const Route r = fenced_field();
  const HardEdgeFence f(r, 0.6);
  EXPECT_FALSE(f.empty());
  EXPECT_NEAR(f.overlap_m({5, 2}), -1.4, 1e-9);
  EXPECT_NEAR(f.overlap_m({5, 0.5}), 0.1, 1e-9);
  EXPECT_NEAR(f.overlap_m({5, -0.3}), 0.9, 1e-9);  // across the fence: all of the footprint and more
  Route soft = r;
  soft.boundary_edges.clear();
  EXPECT_TRUE(HardEdgeFence(soft, 0.6).empty());
  EXPECT_EQ(HardEdgeFence(soft, 0.6).overlap_m({5, 0.1}), -std::numeric_limits<double>::infinity());
}

TEST(HardEdges, TheDocksApproachIsExempt) {
  // A dock with its back to the fence: docked, the footprint touches it; the robot must get
  // there and out again.
  Route r = fenced_field();
  r.dock = {10, 0.55, M_PI / 2};
  r.staging = {10, 1.25, M_PI / 2};
  EXPECT_FALSE(geofence_stops(r, 10, 0.55));
  EXPECT_FALSE(geofence_stops(r, 10.1, 0.9));
  EXPECT_TRUE(geofence_stops(r, 12, 0.55));  // beside the approach the fence counts
}

TEST(HardEdges, TheDockLaneThroughAHardEdgeIsPassable) {
  // A dock outside the fence, reached through a gate: the lane's own check applies there.
  Route r = fenced_field();
  r.dock = {10, -3, -M_PI / 2};
  r.staging = {10, -2.3, -M_PI / 2};
  const Corridor lane{{{10, -3}, {10, 2}}, 0.6, {}};
  SafetyMonitor m({}, r.boundary, lane);
  m.set_hard_edges(r);
  EXPECT_EQ(m.update(at(10, 0.1)) & kFaultGeofence, 0);
  EXPECT_EQ(m.hard_edge_overlap_m({10, 0.1}), -std::numeric_limits<double>::infinity());
  EXPECT_NE(m.update(at(13, 0.3)) & kFaultGeofence, 0);  // beside the gate the fence counts
}

TEST(HardEdges, TheGateIsAsWideAsTheLaneAndTheFootprint) {
  // A lane of half width 0.6 through the fence at x = 10: the fence's gate spans the lane plus
  // the footprint radius each side, [8.8, 11.2]; beyond it the fence counts again.
  Route r = fenced_field();
  r.dock = {10, -3, -M_PI / 2};
  r.staging = {10, -2.3, -M_PI / 2};
  const std::vector<Point2> lane{{10, -3}, {10, 2}};
  const HardEdgeFence f(r, 0.6, lane, 0.6);
  ASSERT_EQ(f.pieces().size(), 2u);
  EXPECT_NEAR(f.pieces()[0].b.x, 8.8, 1e-6);
  EXPECT_NEAR(f.pieces()[1].a.x, 11.2, 1e-6);
  // Outside the field just beside the lane (the lane's own check judges it): not over the
  // fence, which is as far as the gate's end.
  EXPECT_NEAR(f.overlap_m({9.3, -0.2}), 0.6 - std::hypot(0.5, 0.2), 1e-6);
  // Outside beyond the fence proper: the whole footprint is past it.
  EXPECT_NEAR(f.overlap_m({14, -0.2}), 0.8, 1e-6);
  // Inside, beside the gate's end: the footprint overlaps the fence post.
  EXPECT_NEAR(f.overlap_m({12, 0.3}), 0.3, 1e-6);
  // Without the lane the gate is closed.
  EXPECT_NEAR(HardEdgeFence(r, 0.6).overlap_m({10.5, 0.3}), 0.3, 1e-6);
}

// The fence cuts the gates formats/route does for a lane of half width w and footprint r
// (w + r beside the lane, 2 r about the dock's approach): the costmap (costmap_test) cuts the same.
TEST(HardEdges, TheFenceCutsTheSharedGates) {
  Route r = fenced_field();
  r.dock = {10, -3, -M_PI / 2};
  r.staging = {10, -2.3, -M_PI / 2};
  const std::vector<Point2> lane{{10, -3}, {10, 2}};
  const std::vector<EdgePiece> pieces = hard_edge_pieces(r, {lane, 1.2, 1.2});
  const HardEdgeFence f(r, 0.6, lane, 0.6);
  ASSERT_EQ(pieces.size(), f.pieces().size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_NEAR(distance(pieces[i].a, f.pieces()[i].a), 0.0, 1e-9);
    EXPECT_NEAR(distance(pieces[i].b, f.pieces()[i].b), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace swath::exec
