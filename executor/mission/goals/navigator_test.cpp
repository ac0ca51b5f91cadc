// Fast checks of the navigator facade: no heap allocation per cycle after construction, the
// statuses the behaviour tree acts on, and the deferral of a goal the robot cannot stand on.
#include "executor/mission/goals/navigator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "executor/mission/goals/kinematic_world.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacement pairs malloc/free on purpose; GCC cannot see that once both are inlined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace swath::nav {
namespace {

struct Rig {
  explicit Rig(Route r) : route(std::move(r)), global(route), goals(route.waypoints), nav(global, local, goals) {
    pts.reserve(4096);
  }
  NavOutput cycle(double t) {
    testkit::scan(world, pose, t, lidar, pts);
    local.update(t, pose, pts);
    const NavOutput out = nav.step(t, pose, v);
    v = out.v_mps;
    pose = testkit::integrate(pose, out.v_mps, out.w_radps, 0.05);
    return out;
  }
  Route route;
  testkit::World world;
  testkit::LidarModel lidar;
  GlobalCostmap global;
  LocalCostmap local;
  GoalManager goals;
  Navigator nav;
  std::vector<exec::LidarPoint> pts;
  Pose2 pose;
  double v = 0.0;
};

TEST(Navigator, NoHeapAllocationPerCycle) {
  Rig rig(testkit::boustrophedon({0, 0}, 8.0, 3, 0.9, 0.5, 1.5));
  rig.world.boxes.push_back({{4.0, 0.7}, {4.4, 1.1}});
  rig.world.discs.push_back({[](double t) { return Point2{6.0, -3.0 + 0.3 * t}; }, 0.3});
  rig.lidar.beams = 2000;
  ASSERT_GT(g_allocations.load(), 0);  // the counter sees the construction's allocations
  double t = 0.0;
  for (int i = 0; i < 20; ++i, t += 0.05) rig.cycle(t);  // warm-up
  long in_cycles = 0;
  for (int i = 0; i < 300; ++i, t += 0.05) {
    testkit::scan(rig.world, rig.pose, t, rig.lidar, rig.pts);  // the test's sensor: not counted
    const long before = g_allocations.load();
    rig.local.update(t, rig.pose, rig.pts);
    const NavOutput out = rig.nav.step(t, rig.pose, rig.v);
    in_cycles += g_allocations.load() - before;
    rig.v = out.v_mps;
    rig.pose = testkit::integrate(rig.pose, out.v_mps, out.w_radps, 0.05);
    if (out.status == NavStatus::route_complete) break;
  }
  EXPECT_EQ(in_cycles, 0);
  EXPECT_GT(rig.goals.goals_reached(), 10u);
}

TEST(Navigator, RouteCompleteAtTheEnd) {
  Rig rig(testkit::boustrophedon({0, 0}, 3.0, 1, 0.9, 0.5, 1.5));
  NavOutput out;
  double t = 0.0;
  for (int i = 0; i < 400 && out.status != NavStatus::route_complete; ++i, t += 0.05) out = rig.cycle(t);
  EXPECT_EQ(out.status, NavStatus::route_complete);
  EXPECT_EQ(rig.goals.goals_reached(), rig.route.waypoints.size());
  EXPECT_NEAR(rig.pose.x_m, 3.0, 0.5);
  EXPECT_EQ(out.v_mps, 0.0);
}

TEST(Navigator, FinalGoalHeadingTurnedInPlaceWithoutOscillation) {
  Route r = testkit::boustrophedon({0, 0}, 3.0, 1, 0.9, 0.5, 1.5);
  r.waypoints.back().yaw_rad = M_PI / 2;  // face north at the end, 90° off the approach
  Rig rig(r);
  NavOutput out;
  double t = 0.0;
  Point2 entered{};
  bool inside = false;
  double moved_after = 0.0;
  int direction_changes = 0;
  double last_w = 0.0;
  for (int i = 0; i < 600 && out.status != NavStatus::route_complete; ++i, t += 0.05) {
    out = rig.cycle(t);
    if (!inside && distance(rig.pose.position(), r.waypoints.back().p) <= 0.5) {
      inside = true;
      entered = rig.pose.position();
    }
    if (inside) {
      moved_after = std::max(moved_after, distance(rig.pose.position(), entered));
      if (out.w_radps * last_w < 0.0) ++direction_changes;
      if (out.w_radps != 0.0) last_w = out.w_radps;
    }
  }
  ASSERT_EQ(out.status, NavStatus::route_complete);
  EXPECT_LE(std::abs(wrap_angle_rad(rig.pose.yaw_rad - M_PI / 2)), 0.5);
  EXPECT_LT(moved_after, 0.15);  // braking distance only: no driving around the goal
  EXPECT_EQ(direction_changes, 0);
}

TEST(Navigator, GoalInsideAKnownObstacleIsPostponedNotDrivenInto) {
  Route r = testkit::boustrophedon({0, 0}, 6.0, 1, 0.9, 0.5, 1.5);
  // A known obstacle over x = 3 on the swath: its goals lie in the static map's inscribed zone.
  r.obstacles.push_back({{2.9, -0.1}, {3.1, -0.1}, {3.1, 0.1}, {2.9, 0.1}});
  Rig rig(r);
  double t = 0.0;
  NavOutput out;
  double min_gap = 1e9;
  for (int i = 0; i < 2000 && out.status != NavStatus::route_complete; ++i, t += 0.05) {
    out = rig.cycle(t);
    if (out.status != NavStatus::running) rig.nav.reset(t, rig.pose);
    const double dx = std::max(std::abs(rig.pose.x_m - 3.0) - 0.1, 0.0), dy = std::max(std::abs(rig.pose.y_m) - 0.1, 0.0);
    min_gap = std::min(min_gap, std::hypot(dx, dy));
  }
  EXPECT_EQ(out.status, NavStatus::route_complete);
  EXPECT_GT(rig.goals.goals_dropped(), 0u);
  EXPECT_GT(rig.goals.postponements(), 0u);
  EXPECT_GE(min_gap, 0.6 - 0.05);  // the footprint stayed (within a cell) off the obstacle
  EXPECT_GT(rig.pose.x_m, 5.0);
}

TEST(Navigator, FarGoalBehindAKnownObstacleIsApproachedAroundIt) {
  // Two goals 12 m apart with a known obstacle across the straight line, near the window edge.
  Route r;
  r.boundary = {{-2, -4}, {14, -4}, {14, 4}, {-2, 4}};
  r.obstacles.push_back({{4.0, -1.0}, {5.0, -1.0}, {5.0, 1.0}, {4.0, 1.0}});
  r.waypoints = {{{0, 0}, 0.0}, {{12, 0}, 0.0}};
  Rig rig(r);
  double t = 0.0;
  NavOutput out;
  for (int i = 0; i < 2000 && out.status != NavStatus::route_complete; ++i, t += 0.05) {
    out = rig.cycle(t);
    ASSERT_EQ(out.status == NavStatus::route_complete || out.status == NavStatus::running, true)
        << to_string(out.status) << " at " << rig.pose.x_m << "," << rig.pose.y_m;
    const double dx = std::max({4.0 - rig.pose.x_m, 0.0, rig.pose.x_m - 5.0});
    const double dy = std::max(std::abs(rig.pose.y_m) - 1.0, 0.0);
    ASSERT_GE(std::hypot(dx, dy), 0.6 - 0.05) << rig.pose.x_m << "," << rig.pose.y_m;
  }
  EXPECT_EQ(out.status, NavStatus::route_complete);
}

TEST(Navigator, NoProgressWhenStuckBehindAWall) {
  Rig rig(testkit::boustrophedon({0, 0}, 6.0, 1, 0.9, 0.5, 1.5));
  rig.world.boxes.push_back({{2.0, -3.0}, {2.2, 3.0}});  // closes the field across
  double t = 0.0;
  bool blocked = false, no_progress = false;
  for (int i = 0; i < 400; ++i, t += 0.05) {
    const NavOutput out = rig.cycle(t);
    blocked |= out.status == NavStatus::blocked;
    no_progress |= out.status == NavStatus::no_progress;
    if (no_progress) break;
  }
  EXPECT_TRUE(blocked);
  EXPECT_TRUE(no_progress);
  EXPECT_LT(rig.pose.x_m, 2.0 - 0.6);
}

}  // namespace
}  // namespace swath::nav
