// Closed-loop checks of the unchanged navigation classes: a unicycle robot, a ray-cast LiDAR
// and a scripted world (kinematic_world.hpp) around GlobalCostmap, LocalCostmap, GoalManager and
// Navigator, with a minimal stand-in for the behaviour tree's recovery (wait, then re-plan).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "executor/mission/goals/kinematic_world.hpp"
#include "executor/mission/goals/navigator.hpp"
#include "formats/route/route_codec.hpp"

namespace swath::nav {
namespace {

using testkit::Box;
using testkit::Disc;
using testkit::World;

struct RunStats {
  bool complete = false;
  double t_end_s = 0.0;
  double xte_sq_sum = 0.0;
  int xte_n = 0;
  double xte_max = 0.0;
  double xte_all_sq_sum = 0.0;  // whole swaths, turns' transients included
  int xte_all_n = 0;
  double xte_all_max = 0.0;
  double min_gap_m = 1e9;  // robot body (footprint radius) to the nearest obstacle surface
  std::vector<double> wp_min_dist;
  std::uint32_t reached = 0, postponements = 0, dropped = 0;
  int recoveries = 0;
  std::vector<std::pair<double, double>> speed;  // (t, v)
  std::vector<Pose2> poses;
  double xte_rms() const { return xte_n ? std::sqrt(xte_sq_sum / xte_n) : 0.0; }
  double xte_all_rms() const { return xte_all_n ? std::sqrt(xte_all_sq_sum / xte_all_n) : 0.0; }
};

RunStats run(const Route& route, const World& world, double t_max_s, double swath_end_skip_m = 1.0) {
  GlobalCostmap global(route);
  LocalCostmap local;
  GoalManager goals(route.waypoints);
  Navigator nav(global, local, goals);
  const auto& w = route.waypoints;
  // Each swath's first and last point, so cross-track error is taken on the straight part.
  std::map<std::uint32_t, std::pair<Point2, Point2>> ends;
  for (const Waypoint& p : w) {
    if (!p.swath_id) continue;
    auto it = ends.find(p.swath_id);
    if (it == ends.end()) ends[p.swath_id] = {p.p, p.p};
    else it->second.second = p.p;
  }
  RunStats st;
  st.wp_min_dist.assign(w.size(), 1e9);
  Pose2 pose{w[0].p.x, w[0].p.y, w[0].yaw_rad};
  double v = 0.0, w_cmd = 0.0, wait_until = -1.0;
  testkit::LidarModel lidar;
  std::vector<exec::LidarPoint> pts;
  pts.reserve(4096);
  const double dt = 0.05;
  int cycle = 0;
  const bool trace = std::getenv("NAV_TRACE") != nullptr;  // debugging aid: one line per cycle
  for (double t = 0.0; t < t_max_s; t += dt, ++cycle) {
    if (cycle % 2 == 0) {  // 10 Hz LiDAR
      testkit::scan(world, pose, t, lidar, pts);
      local.update(t, pose, pts);
    } else {
      local.move_to(pose);
    }
    const std::uint32_t front = goals.next_goal_index();
    NavOutput out = nav.step(t, pose, v);
    if (out.status == NavStatus::route_complete) {
      st.complete = true;
      st.t_end_s = t;
      break;
    }
    if (t < wait_until) {
      out.v_mps = out.w_radps = 0.0;
    } else if (out.status != NavStatus::running) {
      // Behaviour-tree stand-in: wait 2 s, then plan afresh.
      ++st.recoveries;
      wait_until = t + 2.0;
      nav.reset(t + 2.0, pose);
      out.v_mps = out.w_radps = 0.0;
    }
    if (trace) {
      std::printf("t=%.2f pose=(%.2f,%.2f,%.2f) v=%.3f w=%.3f nav=%s ctl=%s plan=%s front=%u gap=%.2f free=%.2f\n", t, pose.x_m,
                  pose.y_m, pose.yaw_rad, out.v_mps, out.w_radps, to_string(out.status), to_string(out.control),
                  to_string(out.plan), front, world.clearance(pose.position(), t) - 0.6, out.free_distance_m);
    }
    v = out.v_mps;
    w_cmd = out.w_radps;
    pose = testkit::integrate(pose, v, w_cmd, dt);
    st.poses.push_back(pose);
    st.speed.push_back({t, v});
    st.min_gap_m = std::min(st.min_gap_m, world.clearance(pose.position(), t) - 0.6);
    const std::size_t lo = front > 6 ? front - 6 : 0, hi = std::min<std::size_t>(w.size(), front + 12);
    for (std::size_t i = lo; i < hi; ++i) st.wp_min_dist[i] = std::min(st.wp_min_dist[i], distance(w[i].p, pose.position()));
    // Cross-track error against the route segment the robot is on (the nearest one around the
    // front goal, which is pruned up to 0.85 m ahead), taken while that is a swath segment:
    // whole swaths, ends and the turns on them included; "interior" leaves out each swath's
    // first and last swath_end_skip_m.
    double best = 1e9;
    bool on_swath = false, interior = false;
    for (std::size_t i = front > 40 ? front - 40 : 0; i + 1 < w.size() && i <= front + 1; ++i) {
      const Point2 a = w[i].p, d = w[i + 1].p - a;
      if (dot(d, d) < 1e-12) continue;
      const double tt = std::clamp(dot(pose.position() - a, d) / dot(d, d), 0.0, 1.0);
      const Point2 q = a + tt * d;
      const double e = distance(q, pose.position());
      if (e < best) {
        best = e;
        on_swath = w[i].swath_id && w[i].swath_id == w[i + 1].swath_id && w[i + 1].kind == SegmentKind::swath;
        if (on_swath) {
          const auto& se = ends[w[i].swath_id];
          interior = distance(q, se.first) >= swath_end_skip_m && distance(q, se.second) >= swath_end_skip_m;
        }
      }
    }
    if (on_swath && best < 0.45) {  // (not while detouring around an obstacle)
      st.xte_all_sq_sum += best * best;
      ++st.xte_all_n;
      st.xte_all_max = std::max(st.xte_all_max, best);
      if (interior) {
        st.xte_sq_sum += best * best;
        ++st.xte_n;
        st.xte_max = std::max(st.xte_max, best);
      }
    }
  }
  st.reached = goals.goals_reached();
  st.postponements = goals.postponements();
  st.dropped = goals.goals_dropped();
  return st;
}

void report(const char* name, const RunStats& s) {
  std::printf("[%s] complete=%d t=%.1fs xte_rms whole swaths=%.4fm (max %.3fm, n=%d), interior=%.4fm (max %.3fm) min_gap=%.3fm reached=%u postponements=%u dropped=%u recoveries=%d\n",
              name, s.complete, s.t_end_s, s.xte_all_rms(), s.xte_all_max, s.xte_all_n, s.xte_rms(), s.xte_max, s.min_gap_m, s.reached,
              s.postponements, s.dropped, s.recoveries);
}

Route field(double length_m, int swaths) {
  return testkit::boustrophedon({0.0, 0.0}, length_m, swaths, 0.9, 0.5, 1.5);
}

// seq05's field is about 40 m × 40 m; the office's boustrophedon at d_s = 0.9 m, d_max = 0.5 m.
TEST(NavigatorLoop, BoustrophedonFollowedWithinFiveCentimetres) {
  const Route route = field(40.0, 45);
  const RunStats s = run(route, World{}, 8000.0);
  report("boustrophedon 40x40", s);
  ASSERT_TRUE(s.complete);
  EXPECT_EQ(s.reached, route.waypoints.size());
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.postponements, 0u);
  EXPECT_EQ(s.recoveries, 0);
  EXPECT_LE(s.xte_all_rms(), 0.05);
  EXPECT_GT(s.xte_all_n, 10000);
  // No waypoint skipped: the robot passed within the pruning radius of every one.
  for (std::size_t i = 0; i < route.waypoints.size(); ++i) EXPECT_LE(s.wp_min_dist[i], 0.85) << i;
}

// The office planner's own seq05 route (`swath plan sites/seq05`), with its known obstacles in
// the world for the LiDAR. Needs a planned route: SWATH_NAV_ROUTE=path/to/route.swr (ctest's
// nav_seq05_test plans one and runs this case; the plain entry leaves it out).
TEST(NavigatorLoop, Seq05PlannedRouteFollowed) {
  const char* path = std::getenv("SWATH_NAV_ROUTE");
  ASSERT_NE(path, nullptr) << "set SWATH_NAV_ROUTE to a route.swr from `swath plan sites/seq05`";
  auto decoded = read_route_file(path);
  ASSERT_TRUE(decoded.ok());
  const Route& route = decoded->route;
  World world;
  world.polygons = route.obstacles;
  const RunStats s = run(route, world, 8000.0);
  report("seq05 planned route", s);
  ASSERT_TRUE(s.complete);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_LE(s.xte_all_rms(), 0.05);  // whole swaths: no first/last-metre exclusion
  EXPECT_GT(s.xte_all_n, 10000);
  EXPECT_GT(s.min_gap_m, 0.0);
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < route.waypoints.size(); ++i) skipped += s.wp_min_dist[i] > 0.85;
  EXPECT_EQ(skipped, 0u);
}

TEST(NavigatorLoop, StaticBoxOnASwathIsPassedAroundAndItsGoalsDropped) {
  const Route route = field(16.0, 5);
  World world;
  world.boxes.push_back({{7.8, 0.7}, {8.2, 1.1}});  // on swath 2 (y = 0.9)
  const RunStats s = run(route, world, 1500.0);
  report("static box", s);
  ASSERT_TRUE(s.complete);
  EXPECT_GT(s.postponements, 0u);
  EXPECT_GT(s.dropped, 0u);
  EXPECT_EQ(s.reached + s.dropped, route.waypoints.size());
  EXPECT_GT(s.min_gap_m, 0.0);  // never touched the box
  // Only goals the robot cannot stand on were given up; the robot drove past the box.
  for (std::size_t i = 0; i < route.waypoints.size(); ++i) {
    if (s.wp_min_dist[i] > 0.85) {
      EXPECT_LT(world.clearance(route.waypoints[i].p, 0.0), 0.7) << i;
    }
  }
  bool passed = false;
  for (const Pose2& p : s.poses) passed |= p.x_m > 9.0 && std::abs(p.y_m - 0.9) < 0.5;
  EXPECT_TRUE(passed);
}

TEST(NavigatorLoop, BoxThatLeavesHasItsDeferredGoalsCoveredLater) {
  const Route route = field(16.0, 5);
  World world;
  world.boxes.push_back({{7.8, 0.7}, {8.2, 1.1}});
  world.box_active.push_back([](double t) { return t < 120.0; });  // gone after swath 3 or so
  const RunStats s = run(route, world, 1500.0);
  report("box removed", s);
  ASSERT_TRUE(s.complete);
  EXPECT_GT(s.postponements, 0u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.reached, route.waypoints.size());
}

TEST(NavigatorLoop, PedestrianCrossingSlowsAndStopsTheRobotWithClearance) {
  // One swath through a corridor (walls 1.3 m either side, so there is no way around a person
  // standing in it); the pedestrian steps in through a gap at x = 8, stands 6 s, steps back out.
  const Route route = field(16.0, 1);
  World world;
  for (const double y : {-1.5, 1.3}) {
    world.boxes.push_back({{3.0, y}, {7.6, y + 0.2}});
    world.boxes.push_back({{8.4, y}, {13.0, y + 0.2}});
  }
  const double t_in = 14.0, t_out = 20.0, speed = 1.2, y_far = -4.0;
  world.discs.push_back({[=](double t) {
                           double y = y_far;
                           if (t > t_in - (-y_far) / speed) y = std::min(0.0, y_far + speed * (t - (t_in + y_far / speed)));
                           if (t > t_out) y = std::max(y_far, -speed * (t - t_out));
                           return Point2{8.0, y};
                         },
                         0.3});
  const RunStats s = run(route, world, 300.0);
  report("pedestrian", s);
  ASSERT_TRUE(s.complete);
  EXPECT_GT(s.min_gap_m, 0.15);
  // It slowed, then stopped in front of the pedestrian, then went on.
  bool stopped = false, slowed = false;
  double x_stop = 0.0;
  for (std::size_t i = 0; i < s.speed.size(); ++i) {
    const double t = s.speed[i].first, v = s.speed[i].second;
    if (t < t_in - 1.0 || t > t_out + 1.0) continue;
    if (v < 1e-3 && !stopped) {
      stopped = true;
      x_stop = s.poses[i].x_m;
    }
    if (!stopped && v > 0.05 && v < 0.3) slowed = true;
  }
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(slowed);
  EXPECT_LT(x_stop, 8.0 - 0.3 - 0.6);
  // The goals it had to postpone under the pedestrian were covered after it left.
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.reached, route.waypoints.size());
}

}  // namespace
}  // namespace swath::nav
