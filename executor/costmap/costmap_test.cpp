#include "executor/costmap/costmap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swath::nav {
namespace {

TEST(Inflation, Nav2ValuesAtKnownDistances) {
  InflationParams p;
  p.inscribed_radius_m = 0.6;
  p.inflation_radius_m = 2.0;
  p.cost_scaling_k = 10.0;
  EXPECT_EQ(inflation_cost(0.0, p), kCostLethal);
  EXPECT_EQ(inflation_cost(0.3, p), kCostInscribed);
  EXPECT_EQ(inflation_cost(0.6, p), kCostInscribed);
  EXPECT_EQ(inflation_cost(0.7, p), 92);  // 252·e^-1 = 92.7, truncated
  // FACTS.md: cost 10 is reached 3.227/k beyond the inscribed radius.
  EXPECT_EQ(inflation_cost(0.6 + 3.227 / 10.0 - 0.001, p), 10);
  EXPECT_EQ(inflation_cost(0.6 + 3.227 / 10.0 + 0.002, p), 9);
  EXPECT_EQ(inflation_cost(2.01, p), kCostFree);
  for (int c = 1; c <= 252; ++c) {
    const double d = distance_from_cost(static_cast<std::uint8_t>(c), p);
    EXPECT_NEAR(kCostMaxNonObstacle * std::exp(-p.cost_scaling_k * (d - 0.6)), c, 1e-9);
  }
}

TEST(Inflation, DefaultsKeepGoalsAtTheSafetyMarginBelowCmax) {
  const InflationParams p;
  EXPECT_LE(inflation_cost(0.65, p), 10);   // δ of the office planner
  EXPECT_GT(inflation_cost(0.63, p), 10);   // the body would nearly touch
  EXPECT_EQ(inflation_cost(p.inscribed_radius_m, p), kCostInscribed);
}

TEST(Costmap2D, WorldCellRoundTrip) {
  Costmap2D m(10, 20, 0.05, {1.0, -2.0}, kCostFree);
  EXPECT_EQ(m.world_to_cell({1.0, -2.0}), (Cell{0, 0}));
  EXPECT_EQ(m.world_to_cell({1.049, -1.951}), (Cell{0, 0}));
  EXPECT_EQ(m.world_to_cell({0.999, -2.0}), (Cell{-1, 0}));
  EXPECT_FALSE(m.in_bounds(m.world_to_cell({0.999, -2.0})));
  const Point2 c = m.cell_centre({3, 7});
  EXPECT_NEAR(c.x, 1.175, 1e-12);
  EXPECT_NEAR(c.y, -1.625, 1e-12);
  EXPECT_EQ(m.world_to_cell(c), (Cell{3, 7}));
  EXPECT_EQ(m.cost_at({100.0, 0.0}), kCostUnknown);
}

TEST(Inflator, StampMatchesDistanceToNearestLethalCell) {
  InflationParams p{0.2, 1.0, 5.0};
  Costmap2D obst(60, 60, 0.05, {0.0, 0.0}, kCostFree);
  // A filled 6×6 block plus a single cell: interior cells of the block must not matter.
  for (int y = 20; y < 26; ++y)
    for (int x = 20; x < 26; ++x) obst.set_cost({x, y}, kCostLethal);
  obst.set_cost({45, 45}, kCostLethal);
  Costmap2D out(60, 60, 0.05, {0.0, 0.0}, kCostFree);
  Inflator(0.05, p).inflate(obst, out);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) {
      double best = 1e9;
      for (int oy = 0; oy < 60; ++oy)
        for (int ox = 0; ox < 60; ++ox)
          if (obst.cost({ox, oy}) == kCostLethal) best = std::min(best, std::hypot(ox - x, oy - y) * 0.05);
      ASSERT_EQ(out.cost({x, y}), inflation_cost(best, p)) << x << "," << y;
    }
  }
}

TEST(Inflator, InscribedZoneKeptWhenInflationRadiusIsSmaller) {
  InflationParams p{1.0, 0.5, 10.0};
  Costmap2D obst(60, 60, 0.05, {0.0, 0.0}, kCostFree);
  obst.set_cost({30, 30}, kCostLethal);
  Costmap2D out(60, 60, 0.05, {0.0, 0.0}, kCostFree);
  Inflator(0.05, p).inflate(obst, out);
  EXPECT_EQ(out.cost({30 + 19, 30}), kCostInscribed);  // 0.95 m
  EXPECT_EQ(out.cost({30 + 21, 30}), kCostFree);       // 1.05 m
}

Route square_route() {
  Route r;
  r.boundary = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  r.obstacles.push_back({{4, 4}, {5, 4}, {5, 5}, {4, 5}});
  return r;
}

TEST(GlobalCostmap, OutsideBoundaryLethalObstaclesInflated) {
  GlobalCostmap g(square_route());
  const Costmap2D& m = g.costmap();
  const InflationParams& p = GlobalCostmapParams{}.inflation;
  EXPECT_EQ(m.cost_at({-0.5, 5.0}), kCostLethal);
  EXPECT_EQ(m.cost_at({10.5, 5.0}), kCostLethal);
  EXPECT_EQ(m.cost_at({0.3, 5.0}), kCostFree);  // boundary not inflated: a geofence
  EXPECT_EQ(m.cost_at({4.5, 4.5}), kCostLethal);
  EXPECT_EQ(m.cost_at({4.5, 3.7}), kCostInscribed);
  // Cell centres lie on −2 + (i + ½)·0.05; the lowest lethal row of the obstacle is at
  // y = 4.025, so the cell centred at y = 3.375 is 0.65 m (the office's δ) from it.
  const Point2 q{4.525, 3.375};
  EXPECT_EQ(m.cost_at(q), inflation_cost(0.65, p));
  EXPECT_EQ(m.cost_at(q), 4);
  EXPECT_EQ(m.cost_at({4.5, 2.0}), kCostFree);
}

TEST(GlobalCostmap, ClearRestoresTheStaticMap) {
  GlobalCostmap g(square_route());
  const std::vector<std::uint8_t> before(g.costmap().data().begin(), g.costmap().data().end());
  g.clear();
  EXPECT_TRUE(std::equal(before.begin(), before.end(), g.costmap().data().begin()));
}

std::vector<exec::LidarPoint> ring_scan(double range_m, bool hit, float z = 0.5f, int n = 720) {
  std::vector<exec::LidarPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    pts.push_back({static_cast<float>(range_m * std::cos(a)), static_cast<float>(range_m * std::sin(a)), z, hit});
  }
  return pts;
}

TEST(LocalCostmap, MarksHitsInHeightBandAndInflates) {
  LocalCostmap lc;
  const Pose2 robot{20.0, 30.0, 0.7};
  std::vector<exec::LidarPoint> pts = {{2.0f, 0.0f, 0.5f, true}, {0.0f, 2.0f, 0.02f, true}, {0.0f, -2.0f, 3.0f, true}};
  lc.update(0.0, robot, pts);
  const Point2 hit{20.0 + 2.0 * std::cos(0.7), 30.0 + 2.0 * std::sin(0.7)};
  EXPECT_EQ(lc.costmap().cost_at(hit), kCostLethal);
  EXPECT_EQ(lc.costmap().cost_at({20.0 - 2.0 * std::sin(0.7), 30.0 + 2.0 * std::cos(0.7)}), kCostFree);  // ground
  EXPECT_EQ(lc.costmap().cost_at({20.0 + 2.0 * std::sin(0.7), 30.0 - 2.0 * std::cos(0.7)}), kCostFree);  // overhead
  // Along the beam towards the hit: free, then inscribed inside the footprint radius of it.
  EXPECT_EQ(lc.costmap().cost_at({20.0 + 1.0 * std::cos(0.7), 30.0 + 1.0 * std::sin(0.7)}), kCostFree);
  EXPECT_EQ(lc.costmap().cost_at({20.0 + 1.6 * std::cos(0.7), 30.0 + 1.6 * std::sin(0.7)}), kCostInscribed);
}

TEST(LocalCostmap, RayTraceClearsAnObstacleThatLeft) {
  LocalCostmap lc;
  const Pose2 robot{0.0, 0.0, 0.0};
  lc.update(0.0, robot, std::vector<exec::LidarPoint>{{3.0f, 0.0f, 0.5f, true}});
  ASSERT_EQ(lc.costmap().cost_at({3.0, 0.0}), kCostLethal);
  // The pedestrian walked away: the same beam now returns from farther.
  lc.update(0.1, robot, std::vector<exec::LidarPoint>{{4.0f, 0.0f, 0.5f, true}});
  EXPECT_EQ(lc.obstacles().cost_at({3.0, 0.0}), kCostFree);
  EXPECT_EQ(lc.costmap().cost_at({4.0, 0.0}), kCostLethal);
  // Now no return at all (max range 30 m): cleared up to the raytrace range, end included.
  lc.update(0.2, robot, std::vector<exec::LidarPoint>{{30.0f, 0.0f, 0.0f, false}});
  EXPECT_EQ(lc.obstacles().cost_at({4.0, 0.0}), kCostFree);
  EXPECT_EQ(lc.costmap().cost_at({4.0, 0.0}), kCostFree);
  // Beyond the raytrace range nothing was seen.
  EXPECT_EQ(lc.obstacles().cost_at({0.0, 4.9}), kCostUnknown);
}

TEST(LocalCostmap, RollingWindowKeepsOverlapOnWholeCells) {
  LocalCostmap lc;
  lc.update(0.0, {0.0, 0.0, 0.0}, std::vector<exec::LidarPoint>{{2.0f, 1.0f, 0.5f, true}});
  ASSERT_EQ(lc.costmap().cost_at({2.0, 1.0}), kCostLethal);
  // Move 1.23 m east without new data: the mark stays at the same world place.
  lc.move_to({1.23, 0.0, 0.0});
  EXPECT_EQ(lc.costmap().cost_at({2.0, 1.0}), kCostLethal);
  const Point2 o = lc.costmap().origin();
  EXPECT_NEAR(std::remainder(o.x, 0.05), 0.0, 1e-9);
  EXPECT_NEAR(o.x + 5.0, 1.25, 0.051);
  // Far away: the mark has left the window, cells coming in are unknown.
  lc.move_to({20.0, 0.0, 0.0});
  EXPECT_EQ(lc.costmap().cost_at({2.0, 1.0}), kCostUnknown);
  EXPECT_EQ(lc.obstacles().cost_at({20.0, 1.0}), kCostUnknown);
}

TEST(LocalCostmap, ClearForgetsEverything) {
  LocalCostmap lc;
  lc.update(0.0, {0.0, 0.0, 0.0}, ring_scan(2.0, true));
  ASSERT_EQ(lc.costmap().cost_at({2.0, 0.0}), kCostLethal);
  lc.clear();
  EXPECT_EQ(lc.costmap().cost_at({2.0, 0.0}), kCostFree);
}

TEST(Combine, MaxOfLocalAndGlobal) {
  GlobalCostmap g(square_route());
  LocalCostmap lc;
  lc.update(0.0, {2.0, 2.0, 0.0}, std::vector<exec::LidarPoint>{{1.0f, 0.0f, 0.5f, true}});
  Costmap2D dst(lc.costmap().width(), lc.costmap().height(), 0.05, lc.costmap().origin(), 0);
  combine(g.costmap(), lc.costmap(), dst);
  EXPECT_EQ(dst.cost_at({3.0, 2.0}), kCostLethal);   // local
  EXPECT_EQ(dst.cost_at({4.5, 4.5}), kCostLethal);   // global obstacle
  EXPECT_EQ(dst.cost_at({-1.0, 2.0}), kCostLethal);  // outside the boundary
  EXPECT_EQ(dst.cost_at({2.0, 3.5}), kCostFree);
  // Not on the same lattice: the general path gives the same answer at cell centres.
  Costmap2D off(50, 50, 0.05, {1.0125, 1.0125}, 0);
  combine(g.costmap(), lc.costmap(), off);
  EXPECT_EQ(off.cost_at({3.0, 2.0}), lc.costmap().cost_at(off.cell_centre(off.world_to_cell({3.0, 2.0}))));
}

}  // namespace
}  // namespace swath::nav
