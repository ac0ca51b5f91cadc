// Spin, BackUp and undocking against hand-made costmaps (inflated by the real Inflator), on a
// unicycle integrated from the commands: blocked motions fail before the body reaches the
// obstacle, free ones still complete.
#include "executor/mission/recovery/recovery_motions.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::nav {
namespace {

using exec::StepResult;
using exec::VelocityCommand;
using exec::docked_pose;
using exec::pose_relative;

constexpr double kRes = 0.05;

struct Maps {
  Costmap2D obstacles{200, 200, kRes, {0.0, 0.0}, kCostFree};  // 10 m × 10 m
  Costmap2D global{200, 200, kRes, {0.0, 0.0}, kCostFree};
  Costmap2D local{120, 120, kRes, {2.0, 2.0}, kCostFree};  // the window around the robot
  // A box of lethal cells [x0, x1] × [y0, y1] in the local map, inflated as LocalCostmap does.
  void box(double x0, double y0, double x1, double y1) {
    for (double y = y0; y <= y1; y += kRes / 2) {
      for (double x = x0; x <= x1; x += kRes / 2) obstacles.set_cost(obstacles.world_to_cell({x, y}), kCostLethal);
    }
    Costmap2D inflated(200, 200, kRes, {0.0, 0.0}, kCostFree);
    Inflator(kRes, InflationParams{}).inflate(obstacles, inflated);
    for (int y = 0; y < local.height(); ++y) {
      for (int x = 0; x < local.width(); ++x) local.set_cost({x, y}, inflated.cost_at(local.cell_centre({x, y})));
    }
  }
  MotionGuard guard() const { return MotionGuard(global, local); }
  std::uint8_t cost(const Pose2& p) const { return combined_cost_at(global, local, p.position()); }
};

Pose2 integrate(const Pose2& p, const VelocityCommand& c, double dt) {
  return {p.x_m + c.v_mps * dt * std::cos(p.yaw_rad), p.y_m + c.v_mps * dt * std::sin(p.yaw_rad),
          wrap_angle_rad(p.yaw_rad + c.w_radps * dt)};
}

// Runs a behaviour at 20 Hz (odometry = map pose here) until it ends; the worst cost the
// robot centre met is returned through max_cost.
template <typename Step>
StepResult drive(Pose2& pose, const Maps& m, Step step, std::uint8_t& max_cost, double t_max_s = 30.0) {
  max_cost = m.cost(pose);
  for (double t = 0.0; t < t_max_s; t += 0.05) {
    VelocityCommand c{1.0, 1.0};
    const StepResult r = step(t, pose, c);
    if (r != StepResult::running) {
      EXPECT_EQ(c.v_mps, 0.0);
      EXPECT_EQ(c.w_radps, 0.0);
      return r;
    }
    pose = integrate(pose, c, 0.05);
    max_cost = std::max(max_cost, m.cost(pose));
  }
  return StepResult::running;
}

TEST(CombinedCost, MaxOfBothMapsLocalOnlyInsideItsWindow) {
  Maps m;
  m.global.set_cost(m.global.world_to_cell({3.0, 3.0}), 100);
  m.local.set_cost(m.local.world_to_cell({3.0, 3.0}), 50);
  m.local.set_cost(m.local.world_to_cell({4.0, 4.0}), 200);
  m.global.set_cost(m.global.world_to_cell({9.0, 9.0}), 77);  // outside the local window
  EXPECT_EQ(combined_cost_at(m.global, m.local, {3.0, 3.0}), 100);
  EXPECT_EQ(combined_cost_at(m.global, m.local, {4.0, 4.0}), 200);
  EXPECT_EQ(combined_cost_at(m.global, m.local, {9.0, 9.0}), 77);
  EXPECT_EQ(combined_cost_at(m.global, m.local, {-1.0, 5.0}), kCostUnknown);
  // combine() builds the same values cell by cell.
  Costmap2D dst(200, 200, kRes, {0.0, 0.0}, kCostFree);
  combine(m.global, m.local, dst);
  for (Point2 p : {Point2{3.0, 3.0}, Point2{4.0, 4.0}, Point2{9.0, 9.0}, Point2{5.0, 5.0}}) {
    EXPECT_EQ(dst.cost_at(p), combined_cost_at(m.global, m.local, p));
  }
}

TEST(MotionGuard, DrivingIntoObstacleRule) {
  EXPECT_FALSE(drives_into_obstacle(0, 252));
  EXPECT_TRUE(drives_into_obstacle(0, kCostInscribed));
  EXPECT_FALSE(drives_into_obstacle(kCostInscribed, kCostInscribed));  // moving away from contact
  EXPECT_TRUE(drives_into_obstacle(kCostInscribed, kCostLethal));
  EXPECT_TRUE(drives_into_obstacle(0, kCostUnknown));  // off the map
}

TEST(SpinRecovery, FreeSpinCompletes) {
  Maps m;
  m.box(6.5, 4.0, 7.0, 6.0);  // 1.5 m ahead: inflated, but not touching the body
  Pose2 pose{5.0, 5.0, 0.0};
  SpinRecovery spin;
  spin.start(0.0, pose, 1.57);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    return spin.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::succeeded);
  EXPECT_NEAR(pose.yaw_rad, 1.57, 0.05);
}

TEST(SpinRecovery, BodyTouchingAnObstacleDoesNotTurn) {
  Maps m;
  m.box(5.4, 4.0, 6.0, 6.0);  // 0.4 m from the centre: inside the 0.6 m footprint
  Pose2 pose{5.0, 5.0, 0.0};
  ASSERT_TRUE(impassable(m.cost(pose)));
  SpinRecovery spin;
  spin.start(0.0, pose, 1.57);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    return spin.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::failed);
  EXPECT_DOUBLE_EQ(pose.yaw_rad, 0.0);
}

TEST(SpinRecovery, StopsWhenAnObstacleComesIntoContactMidSpin) {
  Maps m;
  Pose2 pose{5.0, 5.0, 0.0};
  SpinRecovery spin;
  spin.start(0.0, pose, 3.0);
  int cycles = 0;
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    if (++cycles == 20) m.box(4.5, 5.3, 5.5, 5.6);  // someone steps against its side
    return spin.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::failed);
  EXPECT_EQ(cycles, 20);
}

TEST(BackUpRecovery, FreeBackUpCompletes) {
  Maps m;
  m.box(3.5, 4.0, 3.8, 6.0);  // 1.2 m behind: the 0.3 m back-up keeps the body clear
  Pose2 pose{5.0, 5.0, 0.0};
  BackUpRecovery back;
  back.start(0.0, pose, 0.30, 0.15);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    return back.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::succeeded);
  EXPECT_NEAR(pose.x_m, 4.7, 0.01);
  EXPECT_FALSE(impassable(worst));
}

TEST(BackUpRecovery, ObstacleBehindFailsBeforeTheBodyTouchesIt) {
  Maps m;
  m.box(4.0, 4.0, 4.2, 6.0);  // 0.8 m behind: backing 0.3 m would put the body 0.1 m into it
  Pose2 pose{5.0, 5.0, 0.0};
  ASSERT_FALSE(impassable(m.cost(pose)));
  BackUpRecovery back;
  back.start(0.0, pose, 0.30, 0.15);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    return back.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::failed);
  EXPECT_FALSE(impassable(worst)) << "drove onto cost " << int(worst);
  EXPECT_GT(pose.x_m, 4.8);
}

TEST(BackUpRecovery, TouchingAnObstacleAheadStillBacksAway) {
  Maps m;
  m.box(5.5, 4.0, 6.0, 6.0);  // 0.5 m ahead: the body touches it
  Pose2 pose{5.0, 5.0, 0.0};
  ASSERT_TRUE(impassable(m.cost(pose)));
  BackUpRecovery back;
  back.start(0.0, pose, 0.30, 0.15);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double t, const Pose2& p, VelocityCommand& c) {
    return back.update(t, p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::succeeded);
  EXPECT_FALSE(impassable(m.cost(pose)));
}

// Dock facing +x at (3, 5) with its wall just behind; undocking drives out along +x.
struct DockScene {
  exec::DockingParams params;
  Pose2 dock{3.0, 5.0, 0.0};
  Pose2 start() const { return docked_pose(dock, params.geometry); }
};

TEST(GuardedUndock, FreeExitReachesStagingFromTheWall) {
  Maps m;
  DockScene s;
  m.box(2.6, 4.0, 2.9, 6.0);  // the dock's wall: the docked body is in contact (inscribed)
  Pose2 pose = s.start();
  ASSERT_TRUE(impassable(m.cost(pose)));
  GuardedUndock undock(s.params);
  undock.start(s.dock);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double, const Pose2& p, VelocityCommand& c) {
    return undock.update(p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::succeeded);
  EXPECT_NEAR(pose_relative(s.dock, pose).x_m, s.params.geometry.docked_offset_m + s.params.staging_distance_m, 0.02);
}

TEST(GuardedUndock, ObstacleOnTheExitFailsWithoutReachingIt) {
  Maps m;
  DockScene s;
  // Something left 1.6 m in front of the dock: the exit to staging (1.05 m) runs the body into it.
  m.box(4.6, 4.5, 5.0, 5.5);
  Pose2 pose = s.start();
  ASSERT_FALSE(impassable(m.cost(pose)));
  GuardedUndock undock(s.params);
  undock.start(s.dock);
  std::uint8_t worst = 0;
  const auto r = drive(pose, m, [&](double, const Pose2& p, VelocityCommand& c) {
    return undock.update(p, p, m.guard(), c);
  }, worst);
  EXPECT_EQ(r, StepResult::failed);
  EXPECT_FALSE(impassable(worst)) << "drove onto cost " << int(worst);
  // And an unguarded run of the same controller would have: the check is what stopped it.
  Pose2 p = s.start();
  exec::UndockController raw(s.params);
  raw.start(s.dock);
  std::uint8_t raw_worst = 0;
  drive(p, m, [&](double, const Pose2& q, VelocityCommand& c) { return raw.update(q, c); }, raw_worst);
  EXPECT_TRUE(impassable(raw_worst));
}

}  // namespace
}  // namespace swath::nav
