// The batch smoother against the executor's on-line EKF on a simulated mission with GNSS
// trouble (float, a multipath jump claiming "fixed", heading loss): re-estimated offline from
// the logged fixes, yaw and wheel travel alone, the trajectory must be closer to the truth
// than the filter's.
#include <gtest/gtest.h>

#include "planner/eval/batch_smoother.hpp"
#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"
#include "tests/mission/mission_fixture.hpp"

namespace swath::mission_test {
namespace {

TEST(SmootherVsFilter, SmoothedTrajectoryIsCloserToTruth) {
  const fs::path dir = work_dir("smoother");
  const fs::path route_path = write_small_route(dir);
  const fs::path scenario = dir / "trouble.toml";
  std::ofstream(scenario) << R"(
name = "GNSS trouble"
seed = 21
time_limit_s = 1500
[gnss]
fixed_sigma_m = 0.025
[vehicle]
wheel_radius_error = 0.02
track_error = 0.03
[[fault]]
kind = "gnss_float"
start_s = 80
end_s = 140
[[fault]]
kind = "gnss_multipath"
start_s = 170
end_s = 175
value = 0.8
[[fault]]
kind = "heading_loss"
start_s = 200
end_s = 260
)";
  ASSERT_EQ(run_sim(route_path, scenario, dir), 0);
  const eval::MissionLog log = eval::read_mission_log(dir / "mission.mcap");
  ASSERT_FALSE(log.truth.empty());
  ASSERT_FALSE(log.estimate.empty());
  eval::MissionLog robot_log = log;  // what a real robot's log has: no truth
  robot_log.truth.clear();
  const eval::SmootherResult s = eval::smooth_trajectory(robot_log);
  const double filter_rmse = eval::pose_rmse_m(log.estimate, log.truth);
  const double smooth_rmse = eval::pose_rmse_m(s.trajectory, log.truth);
  RecordProperty("filter_rmse_m", std::to_string(filter_rmse));
  RecordProperty("smoother_rmse_m", std::to_string(smooth_rmse));
  std::printf("pose RMSE against truth: EKF %.4f m, batch smoother %.4f m (scales %.4f, %.4f)\n",
              filter_rmse, smooth_rmse, s.distance_scale, s.rotation_scale);
  EXPECT_LT(smooth_rmse, filter_rmse);
  auto route = read_route_file(route_path);
  ASSERT_TRUE(route);
  const double eta_true = eval::coverage_efficiency(route->route, log.truth).eta_c;
  const double eta_filter = eval::coverage_efficiency(route->route, log.estimate).eta_c;
  const double eta_smooth = eval::coverage_efficiency(route->route, s.trajectory).eta_c;
  // Reported, not asserted: at these errors both land within a percent of the true eta_c.
  std::printf("eta_c: truth %.4f, EKF %.4f, smoother %.4f\n", eta_true, eta_filter, eta_smooth);
}

}  // namespace
}  // namespace swath::mission_test
