// The geofence at hard and soft boundary edges: at a hard edge (wall, fence) it stops when the
// footprint comes within geofence_hard_margin_m of the edge; at a soft edge the reference point
// may go geofence_margin_m beyond it (the paper's rule, as before).
#include "executor/mission/safety/hard_edges.hpp"

#include <gtest/gtest.h>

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

TEST(HardEdges, FootprintNearAHardEdgeStops) {
  const Route r = fenced_field();
  const SafetyParams p;
  // Footprint 0.60 m, margin 0.12 m: the centre may come to 0.72 m of the fence.
  EXPECT_FALSE(geofence_stops(r, 5, p.footprint_radius_m + p.geofence_hard_margin_m + 0.01));
  EXPECT_TRUE(geofence_stops(r, 5, p.footprint_radius_m + p.geofence_hard_margin_m - 0.01));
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

}  // namespace
}  // namespace swath::exec
