// The whole executor on a simulated robot: a full mission, a low-battery mission (dock, charge,
// resume with no goal skipped) and a reboot mid-mission (resume at the right goal).
#include "executor/app/executor.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "executor/app/executor_test_rig.hpp"
#include "executor/mission/bt/alloc_counter.hpp"
#include "executor/mission/checkpoint/checkpoint.hpp"

namespace swath::exec {
namespace {

using testing::Rig;
using testing::small_route;

bool terminal(MissionState s) { return s == MissionState::finished || s == MissionState::failed; }

bool saw(const Rig& rig, MissionState s) { return std::find(rig.states.begin(), rig.states.end(), s) != rig.states.end(); }

TEST(Executor, ACompleteMissionFromDockToDock) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600.0));
  const auto& s = rig.status();
  EXPECT_EQ(s.state, MissionState::finished);
  EXPECT_EQ(s.goals_reached, s.goals_total);
  EXPECT_EQ(s.goals_dropped, 0u);
  EXPECT_EQ(s.dockings, 1u);
  EXPECT_TRUE(rig.charging_contact());
  for (auto st : {MissionState::undocking, MissionState::to_route_start, MissionState::covering,
                  MissionState::returning_to_dock, MissionState::docking}) {
    EXPECT_TRUE(saw(rig, st)) << to_string(st);
  }
  rig.executor->sync_checkpoint();
  EXPECT_FALSE(std::filesystem::exists(rig.state_dir / CheckpointStore::kFileName));  // cleared when done
}

TEST(Executor, CoveringAllocatesNothingPerCycle) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::covering; }, 300));
  rig.run([] { return false; }, 2.0);  // past the first plans, buffers at their working size
  rig.allocations = &swath::testing::allocations;
  const long tick0 = rig.tick;
  const std::uint32_t reached0 = rig.status().goals_reached;
  rig.run([&] { return rig.status().state != MissionState::covering; }, 20.0);
  EXPECT_GE(rig.tick - tick0, 100) << "left covering after " << rig.tick - tick0 << " cycles, in "
                                   << to_string(rig.status().state);
  EXPECT_GE(rig.status().goals_reached, reached0 + 5);
  EXPECT_EQ(rig.step_allocations, 0) << "heap allocations in step/on_gnss_bytes/on_lidar while covering";
}

// Every state of a mission and the transitions between them (undocking, to the route start,
// covering, back to the dock, docking, charging, finished) after the first cycles, with the log
// sink recording: step() queues the records, flush_log() hands them over outside the count.
TEST(Executor, AWholeMissionAllocatesNothingPerCycleAfterStartUp) {
  Rig rig(small_route());
  rig.run([] { return false; }, 0.5);  // start-up: the first plans size their buffers
  rig.allocations = &swath::testing::allocations;
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600.0));
  EXPECT_EQ(rig.status().state, MissionState::finished);
  for (auto st : {MissionState::undocking, MissionState::to_route_start, MissionState::covering,
                  MissionState::returning_to_dock, MissionState::docking}) {
    EXPECT_TRUE(saw(rig, st)) << to_string(st);
  }
  EXPECT_FALSE(rig.log.records.empty());
  EXPECT_EQ(rig.status().log_records_dropped, 0u);
  EXPECT_EQ(rig.step_allocations, 0) << "heap allocations in step/on_gnss_bytes/on_lidar over the mission";
}

TEST(Executor, LogRecordsWaitForFlushLog) {
  Rig rig(small_route());
  rig.run([] { return false; }, 0.05);
  const std::size_t after_one = rig.log.writes;
  EXPECT_GT(after_one, 0u);  // the checkpoint note, the first pose and state
  // Without flush_log() the records stay queued: nothing reaches the sink from step().
  for (int i = 0; i < 40; ++i) rig.executor->step(rig.t + 0.05 * (i + 1));
  EXPECT_EQ(rig.log.writes, after_one);
  rig.executor->flush_log();
  EXPECT_GT(rig.log.writes, after_one);  // the poses of those 2 s
}

TEST(Executor, LowBatteryDocksChargesAndResumesWithoutSkippingAGoal) {
  Rig rig(small_route(), 0.5);  // a small battery so charging takes minutes, not hours
  // Cover a while, then the battery runs low.
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 12 && rig.status().state == MissionState::covering; }, 300));
  rig.base->set_soc(0.20);
  const std::uint32_t interrupted_at = rig.status().next_goal_index;
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::charging; }, 300));
  EXPECT_LE(rig.status().goals_reached, 14u);  // it did not carry on covering
  std::uint32_t resumed_at = 0;
  double soc_at_resume = 0;
  bool resumed = false;
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 1500, [&] {
    if (!resumed && rig.status().state == MissionState::to_route_start) {
      resumed = true;
      resumed_at = rig.status().next_goal_index;
      soc_at_resume = rig.status().battery_soc;
    }
  }));
  const auto& s = rig.status();
  EXPECT_EQ(s.state, MissionState::finished);
  EXPECT_TRUE(resumed);
  EXPECT_GE(resumed_at, interrupted_at);      // where it stopped, not the first goal...
  EXPECT_LE(resumed_at, interrupted_at + 2);  // ...nor further on (goals passed on the way back)
  EXPECT_EQ(s.goals_reached, s.goals_total);  // no goal skipped
  EXPECT_EQ(s.goals_dropped, 0u);
  EXPECT_EQ(s.dockings, 2u);
  EXPECT_GE(soc_at_resume, rig.config.battery.resume_soc - 0.02);  // charged before resuming
}

TEST(Executor, RebootMidMissionResumesAtTheCheckpointedGoal) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 25; }, 300));
  rig.run([] { return false; }, 1.5);  // let the 1 Hz checkpoint catch up
  const std::uint32_t before = rig.status().next_goal_index;
  Checkpoint saved;
  rig.executor->sync_checkpoint();
  ASSERT_EQ(CheckpointStore(rig.state_dir).load(rig.hash, saved), CheckpointLoad::loaded);
  rig.boot();
  rig.run([] { return true; }, 0.05);
  EXPECT_EQ(rig.status().next_goal_index, saved.next_goal_index);
  EXPECT_LE(saved.next_goal_index, before);
  EXPECT_GE(saved.next_goal_index + 3, before);
  EXPECT_EQ(rig.status().goals_reached, saved.goals_reached);
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600));
  EXPECT_EQ(rig.status().state, MissionState::finished);
  EXPECT_EQ(rig.status().goals_reached, rig.status().goals_total);
  EXPECT_EQ(rig.status().goals_dropped, 0u);
}

TEST(Executor, ACheckpointOfAnotherRouteIsRefused) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 10; }, 300));
  rig.run([] { return false; }, 1.5);
  rig.boot(0xBADBADu);  // another route's plan hash
  rig.run([] { return true; }, 0.05);
  EXPECT_EQ(rig.status().goals_reached, 0u);
  EXPECT_EQ(rig.status().next_goal_index, 0u);
  bool refused = false;
  for (const auto& [topic, json] : rig.log.records) {
    if (topic == "/mission/checkpoint" && json.find("refused") != std::string::npos) refused = true;
  }
  EXPECT_TRUE(refused);
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 5; }, 300));
  rig.run([] { return false; }, 1.5);
  Checkpoint kept;  // and it is left alone while the other route runs
  EXPECT_EQ(CheckpointStore(rig.state_dir).load(rig.hash, kept), CheckpointLoad::loaded);
  EXPECT_GE(kept.goals_reached, 10u);
}

TEST(Executor, EstopStopsTheWheelsAndTheMissionContinuesAfterRelease) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::covering; }, 300));
  rig.base->set_estop(true);
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::safety_stop; }, 2));
  rig.run([] { return false; }, 2);
  EXPECT_EQ(rig.status().cmd_v_mps, 0.0);
  EXPECT_FALSE(rig.status().tool_on);
  EXPECT_LT(std::abs(rig.vehicle->speed_mps()), 0.01);
  rig.base->set_estop(false);
  rig.run([&] { return rig.status().state == MissionState::covering; }, 5);
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600));
  EXPECT_EQ(rig.status().state, MissionState::finished);
}

// swath-exec run started off the dock, its first cycles before the first GNSS fix: the pose is
// then (0, 0), here 0.5 m outside the field (as on seq01). The robot holds still as "no pose
// yet" and goes on once the fix comes; before, the geofence judged (0, 0) and latched a stop
// for good.
TEST(Executor, NoPoseBeforeTheFirstFixHoldsWithoutLatchingTheGeofence) {
  Route route = small_route();
  for (Point2& p : route.boundary) p.x = std::max(p.x, 0.5);
  Rig rig(route);
  rig.vehicle = std::make_unique<sim::DiffDrive>(rig.route.staging, rig.config.localization.track_width_m,
                                                 rig.scenario.vehicle, 7);
  rig.scenario.faults.push_back({sim::FaultKind::gnss_outage, 0.0, 1.0});
  rig.run([] { return false; }, 0.9);
  EXPECT_EQ(rig.status().state, MissionState::safety_stop);
  EXPECT_EQ(rig.status().cmd_v_mps, 0.0);
  EXPECT_EQ(rig.status().cmd_w_radps, 0.0);
  bool no_pose_logged = false;
  for (const auto& [topic, json] : rig.log.records) {
    if (topic == "/mission/state" && json.find("no_pose") != std::string::npos) no_pose_logged = true;
    EXPECT_EQ(json.find("geofence"), std::string::npos) << topic << " " << json;
  }
  EXPECT_TRUE(no_pose_logged);
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 3; }, 120));
}

}  // namespace
}  // namespace swath::exec
