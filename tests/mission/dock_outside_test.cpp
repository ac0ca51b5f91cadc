// pv15's situation on the small site: the dock stands 3 m outside the boundary and the route
// leaves along a lane from the staging pose. A low battery mid-mission makes the robot return
// through the lane, dock, charge, undock, drive the lane out and resume; the executor's geofence
// must accept the lane (a latched geofence stop would end the mission unfinished).
#include <gtest/gtest.h>

#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"
#include "tests/mission/mission_fixture.hpp"

namespace swath::mission_test {
namespace {

Route dock_outside_route() {
  Route r = small_route();
  r.dock = {-3.0, 8.0, 0.0};
  r.staging = {-2.3, 8.0, 0.0};
  std::vector<Waypoint> lane;
  for (double x = -2.3; x < 2.7; x += 0.5) {
    Waypoint w;
    w.p = {x, 8.0};
    w.kind = SegmentKind::transit;
    lane.push_back(w);
  }
  // The small route starts and ends at its own staging pose (2.7, 8): reach it along the lane.
  r.waypoints.insert(r.waypoints.begin(), lane.begin(), lane.end());
  r.waypoints.insert(r.waypoints.end(), lane.rbegin(), lane.rend());
  return r;
}

TEST(DockOutside, ReturnsThroughTheLaneAndResumes) {
  const fs::path dir = work_dir("dock_outside");
  const fs::path route_path = dir / "route.swr";
  auto bytes = encode_route(dock_outside_route());
  ASSERT_TRUE(bytes) << bytes.error();
  ASSERT_FALSE(write_route_file(route_path, *bytes));
  const fs::path scenario = fs::path(SWATH_SOURCE_DIR) / "tests/mission/scenarios/low_battery.toml";
  ASSERT_EQ(run_sim(route_path, scenario, dir), 0) << "swath-sim failed, see " << (dir / "swath-sim.log");
  const nlohmann::json s = read_json(dir / "sim_raw.json");
  SCOPED_TRACE(s.dump(1));
  EXPECT_TRUE(s["mission_success"].get<bool>()) << "ended: " << s["end_reason"];
  EXPECT_GE(s["battery_returns"].get<int>(), 1);
  EXPECT_EQ(s["goals_dropped"], 0);
  EXPECT_GE(s["min_obstacle_clearance_m"].get<double>(), 0.0);
  // It drove to the dock 3 m outside the boundary and back, never beyond the geofence's margin
  // outside boundary and lane (the lane's mouth has a passable soft band of that width).
  EXPECT_GE(s["dockings"].get<int>(), 1);
  EXPECT_EQ(s["geofence_breaches"], 0);
  EXPECT_GT(s["min_boundary_margin_m"].get<double>(), -0.30);
  auto route = read_route_file(route_path);
  ASSERT_TRUE(route);
  const eval::MissionLog log = eval::read_mission_log(dir / "mission.mcap");
  EXPECT_GE(eval::coverage_efficiency(route->route, log.truth).eta_c, 0.95);
}

}  // namespace
}  // namespace swath::mission_test
