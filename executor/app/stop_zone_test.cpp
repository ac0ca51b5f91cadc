// The stop zone in the composed executor while docking: the dock's own wall never trips it, a
// box that appears behind the robot on its reverse approach stops it short of the box, and
// once the box is gone the robot docks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "executor/app/executor.hpp"
#include "executor/app/executor_test_rig.hpp"

namespace swath::exec {
namespace {

using testing::Rig;
using testing::small_route;

// A box in the dock frame D: x in [x0, x1], |y| <= half_width.
struct BoxInDock {
  double x0_m, x1_m, half_width_m;
  // Gap between the robot's 0.60 m footprint at `robot_in_dock` and the box (< 0: contact).
  double gap_m(const Pose2& r) const {
    const double dx = std::max({x0_m - r.x_m, 0.0, r.x_m - x1_m});
    const double dy = std::max(std::fabs(r.y_m) - half_width_m, 0.0);
    return std::hypot(dx, dy) - 0.60;
  }
};

// LiDAR hits on the outline of a box of D, at two heights in the obstacle band, body frame.
void add_box_hits(const Pose2& dock, const Pose2& truth, const BoxInDock& b, std::vector<LidarPoint>& pts) {
  auto add = [&](double x, double y) {
    const Pose2 q = pose_relative(truth, pose_compose(dock, {x, y, 0.0}));
    for (float z : {0.3f, 0.4f}) pts.push_back({static_cast<float>(q.x_m), static_cast<float>(q.y_m), z, true});
  };
  for (double x = b.x0_m; x <= b.x1_m + 1e-9; x += 0.03) {
    add(x, -b.half_width_m);
    add(x, b.half_width_m);
  }
  for (double y = -b.half_width_m; y <= b.half_width_m + 1e-9; y += 0.03) {
    add(b.x0_m, y);
    add(b.x1_m, y);
  }
}

TEST(ExecutorStopZone, ABoxBehindTheRobotOnTheDockApproachStopsItWithoutContact) {
  Rig rig(small_route());
  const Pose2 dock = rig.route.dock;
  const DockGeometry& g = rig.config.docking.geometry;
  // The dock's wall as the LiDAR sees it, always there; a box on the plate in front of it.
  const BoxInDock wall{-g.marker_behind_plate_m - g.wall_depth_m, -g.marker_behind_plate_m, 0.5 * g.wall_width_m};
  const BoxInDock box{-0.05, 0.15, 0.15};
  bool box_there = false;
  rig.lidar_extra = [&](const Pose2& truth, std::vector<LidarPoint>& pts) {
    add_box_hits(dock, truth, wall, pts);
    if (box_there) add_box_hits(dock, truth, box, pts);
  };
  auto in_dock = [&] { return pose_relative(dock, rig.vehicle->pose()); };
  // Until the reverse approach has the robot's rear 0.25 m from where the box will be.
  ASSERT_TRUE(rig.run([&] { return rig.status().state == MissionState::docking && box.gap_m(in_dock()) < 0.25; }, 900.0))
      << "never reached the dock approach";
  box_there = true;
  double min_gap_m = box.gap_m(in_dock());
  // Until the robot stands in a safety stop before the box (it would reverse into it in 1 s).
  const bool stopped = rig.run(
      [&] { return rig.status().state == MissionState::safety_stop && std::fabs(rig.vehicle->speed_mps()) < 0.005; },
      3.0, [&] { min_gap_m = std::min(min_gap_m, box.gap_m(in_dock())); });
  EXPECT_TRUE(stopped);
  EXPECT_GT(min_gap_m, 0.0) << "the robot reversed into the box";
  // The box is taken away within the zone's hold: the zone clears on its own (nothing latched)
  // and the robot docks, the dock's wall behind it all along. (A box left there would make the
  // approach restart after each hold and spend the docking attempts: the robot parks.)
  box_there = false;
  EXPECT_TRUE(rig.run([&] { return rig.status().dockings >= 1 && rig.charging_contact(); }, 120.0));
}

}  // namespace
}  // namespace swath::exec
