// The whole executor on a simulated robot: a full mission, a low-battery mission (dock, charge,
// resume with no goal skipped), a reboot mid-mission (resume at the right goal), an e-stop that
// holds until the operator's reset, the blade only on tool-on swaths, a spent retry budget
// that parks the robot.
#include "executor/app/executor.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "executor/app/executor_test_rig.hpp"
#include "executor/mission/bt/alloc_counter.hpp"
#include "executor/mission/checkpoint/checkpoint.hpp"
#include "firmware_bridge/protocol.hpp"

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

// ISO 13850: releasing the e-stop does not by itself restart the machine. The base latches the
// stop, the executor latches it too and never re-arms on its own: the robot stays still, blade
// off, until the operator's reset, then resumes at the goal it stopped at and finishes.
TEST(Executor, AfterAnEstopReleaseTheRobotStaysStoppedUntilTheOperatorResets) {
  Rig rig(small_route());
  ASSERT_TRUE(rig.run([&] { return rig.status().goals_reached >= 8 && rig.status().state == MissionState::covering; }, 300));
  rig.base->set_estop(true);
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::safety_stop; }, 2));
  rig.run([] { return false; }, 2);
  EXPECT_EQ(rig.status().cmd_v_mps, 0.0);
  EXPECT_FALSE(rig.status().tool_on);
  EXPECT_LT(std::abs(rig.vehicle->speed_mps()), 0.01);
  const ResetOutcome pressed = rig.executor->operator_reset(rig.t);
  EXPECT_TRUE(pressed.refused);
  EXPECT_NE(std::string(pressed.message).find("e-stop is still pressed"), std::string::npos) << pressed.message;
  const std::uint32_t next_goal = rig.status().next_goal_index;
  const Point2 stopped_at = rig.vehicle->pose().position();

  rig.base->set_estop(false);
  bool moved = false, tool = false, left_stop = false;
  rig.run([] { return false; }, 30, [&] {
    moved = moved || rig.status().cmd_v_mps != 0.0 || rig.status().cmd_w_radps != 0.0 ||
            std::abs(rig.base->left_speed_mps()) + std::abs(rig.base->right_speed_mps()) > 1e-3;
    tool = tool || rig.status().tool_on || rig.base->tool_on();
    left_stop = left_stop || rig.status().state != MissionState::safety_stop;
  });
  EXPECT_FALSE(moved) << "the robot drove after the release without a reset";
  EXPECT_FALSE(tool) << "the blade ran after the release without a reset";
  EXPECT_FALSE(left_stop);
  EXPECT_LT(distance(rig.vehicle->pose().position(), stopped_at), 0.01);
  EXPECT_NE(rig.status().latched_faults & kFaultEstop, 0u);
  EXPECT_NE(rig.status().base_fault_bits & fw::proto::kFaultEstop, 0u);

  const ResetOutcome reset = rig.executor->operator_reset(rig.t);
  EXPECT_FALSE(reset.refused) << reset.message;
  EXPECT_TRUE(reset.base_rearm_sent);
  EXPECT_NE(reset.cleared_faults & kFaultEstop, 0u);
  ASSERT_TRUE(rig.run([&] { return rig.status().state != MissionState::safety_stop; }, 5)) << "no resume after the reset";
  EXPECT_EQ(rig.status().latched_faults, 0u);
  EXPECT_EQ(rig.status().next_goal_index, next_goal);  // where it stopped, nothing skipped
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600));
  EXPECT_EQ(rig.status().state, MissionState::finished);
  EXPECT_EQ(rig.status().goals_reached, rig.status().goals_total);
  EXPECT_EQ(rig.status().goals_dropped, 0u);
}

// The blade turns only while covering a tool-on segment: never in a safety stop, on the way
// to the route start, recovering, docking or charging, at the executor and at the base alike.
TEST(Executor, TheBladeRunsOnlyWhileCoveringAToolOnSegment) {
  Rig rig(small_route());
  int tool_cycles = 0, stop_cycles = 0;
  bool stopped_once = false;
  std::vector<std::string> wrong;
  ASSERT_TRUE(rig.run([&] { return terminal(rig.status().state); }, 600, [&] {
    const ExecutorStatus& s = rig.status();
    if (s.tool_on) ++tool_cycles;
    if (s.tool_on && s.state != MissionState::covering) wrong.push_back(std::string("tool on in ") + to_string(s.state));
    // A command goes out at the next step and the base acts on it in its next tick: from the
    // third cycle of a stop the base's blade output must be off too.
    stop_cycles = s.state == MissionState::safety_stop ? stop_cycles + 1 : 0;
    if (stop_cycles >= 3 && rig.base->tool_on()) wrong.push_back("base tool on in safety_stop");
    // A stop in the middle of a tool-on swath: the blade must stop with the wheels.
    if (!stopped_once && s.tool_on && s.goals_reached >= 10) {
      stopped_once = true;
      rig.scenario.faults.push_back({sim::FaultKind::gnss_outage, rig.t, rig.t + 3.0});
    }
  }));
  EXPECT_TRUE(stopped_once);
  EXPECT_GT(tool_cycles, 0);
  EXPECT_TRUE(wrong.empty()) << wrong.size() << " cycles, first: " << (wrong.empty() ? "" : wrong.front());
}

// A way out of the dock that stays blocked: undocking fails, the robot returns to the (still
// touched) dock at full charge and would undock again for ever. The retry budgets bound every
// such loop: the robot parks, still, blade off, the reason kept, until the operator's reset.
TEST(Executor, ABlockedWayOutParksTheRobotUntilTheOperatorResets) {
  Route route = small_route();
  const Pose2 docked = docked_pose(route.dock, DockGeometry{});
  // A post just beyond the staging pose, on the dock axis.
  const double x0 = docked.x_m + 0.95, y0 = docked.y_m;
  route.obstacles.push_back({{x0, y0 - 0.15}, {x0 + 0.3, y0 - 0.15}, {x0 + 0.3, y0 + 0.15}, {x0, y0 + 0.15}});
  Rig rig(route);
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::parked; }, 600))
      << "never parked, in " << to_string(rig.status().state) << " after " << rig.t << " s";
  const std::string reason = rig.status().park_reason;
  EXPECT_FALSE(reason.empty());
  bool moved = false, tool = false, left = false;
  rig.run([] { return false; }, 60, [&] {
    moved = moved || rig.status().cmd_v_mps != 0.0 || rig.status().cmd_w_radps != 0.0;
    tool = tool || rig.status().tool_on;
    left = left || rig.status().state != MissionState::parked;
  });
  EXPECT_FALSE(moved);
  EXPECT_FALSE(tool);
  EXPECT_FALSE(left);
  EXPECT_EQ(rig.status().park_reason, reason);
  bool logged = false;
  for (const auto& [topic, json] : rig.log.records) {
    if (topic == "/mission/state" && json.find("\"parked\"") != std::string::npos &&
        json.find(reason) != std::string::npos) logged = true;
  }
  EXPECT_TRUE(logged) << "no /mission/state record with the park reason";
  const ResetOutcome r = rig.executor->operator_reset(rig.t);
  EXPECT_FALSE(r.refused) << r.message;
  EXPECT_EQ(std::string(r.cleared_park_reason), reason);
  rig.run([] { return true; }, 0.05);
  EXPECT_NE(rig.status().state, MissionState::parked);
  EXPECT_STREQ(rig.status().park_reason, "");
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
