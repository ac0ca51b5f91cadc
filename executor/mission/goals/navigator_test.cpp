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
  explicit Rig(Route r, const NavigatorParams& params = {})
      : route(std::move(r)), global(route), goals(route.waypoints), nav(global, local, goals, params) {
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

// The tree resets the navigator after every blocked or no-progress status (pv15's docking
// sequence does so often). The far path after a reset must not wait on a search spread over
// cycles: heading off on the straight line meanwhile sent pv15's robot between the posts to
// 3.5 cm of one. One expansion a cycle would never finish here.
TEST(Navigator, FarPathIsSearchedAtOnceAfterEachReset) {
  Route r;
  r.boundary = {{-2, -4}, {14, -4}, {14, 4}, {-2, 4}};
  // A pocket open towards the robot across the straight line: driving at the far goal
  // directly ends inside it.
  r.obstacles.push_back({{6.0, -2.0}, {6.5, -2.0}, {6.5, 2.0}, {6.0, 2.0}});
  r.obstacles.push_back({{3.0, 1.5}, {6.0, 1.5}, {6.0, 2.0}, {3.0, 2.0}});
  r.obstacles.push_back({{3.0, -2.0}, {6.0, -2.0}, {6.0, -1.5}, {3.0, -1.5}});
  r.waypoints = {{{0, 0}, 0.0}, {{12, 0}, 0.0}};
  NavigatorParams params;
  params.far_expansions_per_cycle = 1;
  Rig rig(r, params);
  double t = 0.0;
  NavOutput out;
  int cycles_in_pocket = 0;
  for (int i = 0; i < 3000 && out.status != NavStatus::route_complete; ++i, t += 0.05) {
    out = rig.cycle(t);
    if (i % 40 == 39 || out.status != NavStatus::running) rig.nav.reset(t, rig.pose);
    if (rig.pose.x_m > 3.0 && rig.pose.x_m < 6.0 && std::abs(rig.pose.y_m) < 1.5) ++cycles_in_pocket;
  }
  EXPECT_EQ(out.status, NavStatus::route_complete);
  EXPECT_EQ(cycles_in_pocket, 0);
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


bool is_waypoint(const Route& r, Point2 p) {
  for (const Waypoint& w : r.waypoints) {
    if (distance(w.p, p) < 1e-9) return true;
  }
  return false;
}

TEST(Navigator, FollowsTheRouteItselfThroughAPrunedCornerAndTurnsOnIt) {
  // Two 3 m swaths joined by a 0.9 m link: corners at (3, 0) and (3, 0.9), turned in place.
  NavigatorParams params;
  params.controller.corner_turn_radius_m = 0.0;
  Rig rig(testkit::boustrophedon({0, 0}, 3.0, 2, 0.9, 0.5, 1.5), params);
  const Point2 corner{3.0, 0.0};
  std::uint32_t corner_index = 0;
  while (distance(rig.route.waypoints[corner_index].p, corner) > 1e-9) ++corner_index;
  NavOutput out;
  double t = 0.0, closest = 1e9;
  int cycles = 0, on_route = 0;
  bool corner_kept = false;  // in the controller's path after its goal was pruned
  for (; cycles < 1000 && out.status != NavStatus::route_complete; ++cycles, t += 0.05) {
    out = rig.cycle(t);
    on_route += out.on_route;
    if (out.on_route) {
      const auto& p = rig.nav.controller_path();
      // The route's own vertices, unsmoothed (the last point may be the 5 m truncation).
      for (std::size_t i = 0; i + 1 < p.size(); ++i) EXPECT_TRUE(is_waypoint(rig.route, p[i])) << i;
      if (rig.goals.next_goal_index() > corner_index && rig.pose.x_m < 2.9) {
        for (const Point2& q : p) corner_kept |= distance(q, corner) < 1e-9;
      }
    }
    closest = std::min(closest, distance(rig.pose.position(), corner));
  }
  ASSERT_EQ(out.status, NavStatus::route_complete);
  EXPECT_GT(on_route, cycles * 9 / 10);
  EXPECT_TRUE(corner_kept);
  EXPECT_LT(closest, 0.05);  // the swath swept to its end, not rounded off 0.85 m before
}

TEST(Navigator, FallsBackToThePlannerWhereTheRouteIsBlockedThenReturnsToIt) {
  Rig rig(testkit::boustrophedon({0, 0}, 10.0, 1, 0.9, 0.5, 1.5));
  rig.world.boxes.push_back({{5.0, -0.1}, {5.2, 0.1}});  // unknown, on the swath
  NavOutput out;
  double t = 0.0, min_gap = 1e9;
  bool planned_near_box = false, route_after_box = false;
  for (int i = 0; i < 2000 && out.status != NavStatus::route_complete; ++i, t += 0.05) {
    out = rig.cycle(t);
    if (out.status != NavStatus::running) rig.nav.reset(t, rig.pose);
    const bool near_box = rig.pose.x_m > 3.5 && rig.pose.x_m < 5.0;
    planned_near_box |= near_box && !out.on_route && out.replanned;
    route_after_box |= rig.pose.x_m > 7.5 && out.on_route;
    min_gap = std::min(min_gap, rig.world.clearance(rig.pose.position(), t) - 0.6);
  }
  EXPECT_EQ(out.status, NavStatus::route_complete);
  EXPECT_TRUE(planned_near_box);
  EXPECT_TRUE(route_after_box);
  EXPECT_GT(min_gap, 0.0);
}

}  // namespace
}  // namespace swath::nav
