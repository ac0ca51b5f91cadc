// The fault matrix: every scenario in scenarios/ runs a whole mission of the real executor on a
// small site through swath-sim, and its [expect] table is asserted: the mission completes or
// stops safely, no geofence breach, obstacle clearance never negative, eta_c at least the
// expected value where it completes. One ctest entry per scenario (they run in parallel).
#include <gtest/gtest.h>

#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/mission/mission_fixture.hpp"

namespace swath::mission_test {
namespace {

class FaultMatrix : public ::testing::TestWithParam<std::string> {};

TEST_P(FaultMatrix, MeetsItsExpectation) {
  const std::string name = GetParam();
  const fs::path scenario = fs::path(SWATH_SOURCE_DIR) / "tests/mission/scenarios" / (name + ".toml");
  auto sc = sim::load_scenario(scenario);
  ASSERT_TRUE(sc) << sc.error();
  const fs::path dir = work_dir("fault_" + name);
  const fs::path route_path = write_small_route(dir);
  ASSERT_EQ(run_sim(route_path, scenario, dir), 0) << "swath-sim failed, see " << (dir / "swath-sim.log");
  const nlohmann::json s = read_json(dir / "sim_raw.json");
  SCOPED_TRACE(s.dump(1));
  EXPECT_EQ(s["geofence_breaches"], 0);
  EXPECT_GE(s["min_obstacle_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(s["pedestrian_contacts_moving"], 0);
  EXPECT_LE(s["safety_stop_s"].get<double>(), sc->expect.max_safety_stop_s);
  EXPECT_GE(s["battery_returns"].get<int>(), sc->expect.min_battery_returns);
  const bool success = s["mission_success"].get<bool>();
  if (sc->expect.complete) {
    EXPECT_TRUE(success) << "ended: " << s["end_reason"];
  } else if (!success) {
    // Stopped safely: not driving at the end, in a stop or failure state, never unsafe above.
    EXPECT_NE(s["end_reason"], "time limit") << "neither completed nor stopped";
  }
  if (success) {
    auto route = read_route_file(route_path);
    ASSERT_TRUE(route);
    const eval::MissionLog log = eval::read_mission_log(dir / "mission.mcap");
    const eval::CoverageResult c = eval::coverage_efficiency(route->route, log.truth);
    EXPECT_GE(c.eta_c, sc->expect.min_eta_c);
    RecordProperty("eta_c", std::to_string(c.eta_c));
  }
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(SWATH_SOURCE_DIR) / "tests/mission/scenarios"))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, FaultMatrix, ::testing::ValuesIn(scenario_names()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace swath::mission_test
