#include "executor/control/collision_checker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swath::nav {
namespace {

Costmap2D free_map() { return Costmap2D(200, 200, 0.05, {-5.0, -5.0}, 0); }

const std::vector<Point2> kStraight{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}};

void block(Costmap2D& m, Point2 p, std::uint8_t cost = kCostInscribed) { m.set_cost(m.world_to_cell(p), cost); }

TEST(CollisionChecker, AFreePathIsClearToItsEnd) {
  const auto m = free_map();
  const PathProjection at = project_onto_path(kStraight, {0.5, 0.0});
  const PathClearance c = clearance_along_path(kStraight, at, {0.5, 0.0}, m);
  EXPECT_FALSE(c.blocked);
  EXPECT_EQ(c.free_m, at.remaining_m);
}

TEST(CollisionChecker, TheFirstBlockedPointAlongThePathWithinACell) {
  auto m = free_map();
  block(m, {2.5, 0.0});
  block(m, {3.5, 0.0});
  const PathProjection at = project_onto_path(kStraight, {0.5, 0.0});
  const PathClearance c = clearance_along_path(kStraight, at, {0.5, 0.0}, m);
  EXPECT_TRUE(c.blocked);
  // Sampled every cell (5 cm): the first sample in the cell holding x = 2.5 lies 2.0-2.05 m on.
  EXPECT_GE(c.free_m, 2.0 - 1e-9);
  EXPECT_LE(c.free_m, 2.05 + 1e-9);
}

TEST(CollisionChecker, TheBlockedRegionTheRobotIsInIsLeftNotStoppedFor) {
  auto m = free_map();
  for (double x = 0.3; x < 0.7; x += 0.05) block(m, {x, 0.0});
  const PathProjection at = project_onto_path(kStraight, {0.5, 0.0});
  EXPECT_FALSE(clearance_along_path(kStraight, at, {0.5, 0.0}, m).blocked);
  // The next blocked region ahead counts again.
  block(m, {3.0, 0.0});
  const PathClearance c = clearance_along_path(kStraight, at, {0.5, 0.0}, m);
  EXPECT_TRUE(c.blocked);
  EXPECT_NEAR(c.free_m, 2.5, 0.05);
}

TEST(CollisionChecker, ArcRunsIntoAnObstacleOnlyWithinItsReach) {
  auto m = free_map();
  block(m, {0.5, 0.0}, kCostLethal);
  const Pose2 pose{0.0, 0.0, 0.0};
  EXPECT_TRUE(arc_collides(m, pose, 0.4, 0.0, 1.0));
  EXPECT_FALSE(arc_collides(m, pose, 0.4, 0.0, 0.4));
  // Reversing, or turning away on a tight arc, does not meet it.
  EXPECT_FALSE(arc_collides(m, pose, -0.4, 0.0, 1.0));
  EXPECT_FALSE(arc_collides(m, pose, 0.2, 1.0, 1.0));  // radius 0.2 m, left
  // Turning in place sweeps nothing new.
  EXPECT_FALSE(arc_collides(m, pose, 0.0, 1.0, 1.0));
}

TEST(CollisionChecker, ARobotAlreadyOverlappingAnObstacleMayLeaveButNotDriveIntoOne) {
  auto m = free_map();
  for (double x = -0.2; x < 1.0; x += 0.05) block(m, {x, 0.0}, kCostInscribed);
  const Pose2 pose{0.0, 0.0, 0.0};
  EXPECT_FALSE(arc_collides(m, pose, 0.4, 0.0, 0.8));  // only inscribed cost ahead
  block(m, {0.6, 0.0}, kCostLethal);
  EXPECT_TRUE(arc_collides(m, pose, 0.4, 0.0, 0.8));
  // From a free cell, inscribed cost ahead is a collision.
  EXPECT_TRUE(arc_collides(m, {-0.5, 0.0, 0.0}, 0.4, 0.0, 0.8));
}

}  // namespace
}  // namespace swath::nav
