#include "planner/metrics/sweep.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swath::metrics {
namespace {

Ring rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

Ring rotated(const Ring& r, double a, Point2 c) {
  Ring out;
  for (Point2 p : r) {
    const Point2 d = p - c;
    out.push_back({c.x + d.x * std::cos(a) - d.y * std::sin(a), c.y + d.x * std::sin(a) + d.y * std::cos(a)});
  }
  return out;
}

TEST(Sweep, RegionAreasMatchExactPolygonsWithinTheStatedBound) {
  const std::vector<std::pair<std::vector<PolygonWithHoles>, double>> cases = {
      {{{rect(0, 0, 10, 7), {}}}, 70.0},
      {{{rotated(rect(0, 0, 10, 10), 0.3, {5, 5}), {}}}, 100.0},
      {{{rect(0, 0, 20, 20), {rect(5, 5, 8, 9), rotated(rect(12, 12, 15, 15), 0.7, {13, 13})}}},
       400.0 - 12.0 - 9.0},
      {{{{{0, 0}, {10, 0}, {0, 10}}, {}}}, 50.0},
  };
  for (double angle : {0.0, 0.4, 1.3}) {
    for (const auto& [region, exact] : cases) {
      const RowGrid g = grid_for(region, angle);
      const double a = rasterize_region(region, g).area_m2();
      const double bound = error_bound_m2(region, g.cell_m);
      EXPECT_NEAR(a, exact, bound) << "angle " << angle;
      EXPECT_NEAR(a, exact, 0.01 * bound + 1e-3) << "midpoint rows are far better than the bound";
    }
  }
}

TEST(Sweep, SubtractAndGrownConvexMatchExactAreas) {
  const std::vector<PolygonWithHoles> field{{rect(0, 0, 10, 10), {}}};
  const RowGrid g = grid_for(field, 0.3);
  SpanSet cut(g);
  const Ring square = rect(4, 4, 6, 6);
  cut.add_convex(square);
  const SpanSet left = rasterize_region(field, g).subtract(cut);
  EXPECT_NEAR(left.area_m2(), 96.0, error_bound_m2(field, g.cell_m) + g.cell_m * 8.0);
  // A 2 x 2 square grown by 1 m: 4 + 4 * 2 * 1 + pi.
  SpanSet grown(g);
  grown.add_grown_convex(square, 1.0);
  EXPECT_NEAR(grown.area_m2(), 12.0 + M_PI, g.cell_m * (8.0 + 2.0 * M_PI));
  // Subtracting more than there is leaves nothing; subtracting nothing leaves it all.
  EXPECT_EQ(cut.subtract(grown).area_m2(), 0.0);
  EXPECT_NEAR(cut.subtract(SpanSet(g)).area_m2(), cut.area_m2(), 1e-12);
}

TEST(Sweep, StraightPassSweepsARectangleAndTurnInPlaceADisk) {
  const std::vector<PolygonWithHoles> field{{rect(-10, -10, 30, 10), {}}};
  const RowGrid g = grid_for(field, 0.2);
  SweepAccumulator acc(g, 1.0);
  acc.add_pose({0, 0, 0}, true);
  acc.add_pose({20, 0, 0}, true);
  EXPECT_NEAR(acc.sweep().area_m2(), 20.0, 0.02 * 2 * 21);
  SweepAccumulator turn(g, 1.0);
  turn.add_pose({0, 0, 0}, true);
  turn.add_pose({0, 0, 1.0}, true);
  EXPECT_NEAR(turn.sweep().area_m2(), M_PI * 0.25, 0.02 * M_PI);
  SweepAccumulator off(g, 1.0);
  off.add_pose({0, 0, 0}, true);
  off.add_pose({20, 0, 0}, false);
  EXPECT_EQ(off.sweep().area_m2(), 0.0);
}

TEST(Sweep, GroundSweptTwiceCountsOnceAndIsClippedToTheRegion) {
  const std::vector<PolygonWithHoles> field{{rect(0, 0, 10, 10), {rect(4, 4, 6, 6)}}};
  const RowGrid g = grid_for(field, 0.0);
  const SpanSet region = rasterize_region(field, g);
  std::vector<Waypoint> route;
  for (double x : {0.0, 10.0, 0.0}) route.push_back({{x, 5.0}, 0.0, SegmentKind::swath, true, false, 1});
  const SpanSet s = sweep_route(route, 1.0, g);
  // Back and forth over one 10 m line: the 10 m x 1 m band once, plus the half of the turn
  // disk at x = 10 that sticks out of the band.
  EXPECT_NEAR(s.area_m2(), 10.0 + M_PI * 0.25 / 2.0, 0.05);
  // Clipped to A: the hole takes 2 m x 1 m and the half disk beyond the boundary is cut.
  EXPECT_NEAR(s.intersect(region).area_m2(), 10.0 - 2.0, 0.05);
}

TEST(Sweep, FlaggedLinksAndTransitsDoNotCountAsPlannedSweep) {
  const std::vector<PolygonWithHoles> field{{rect(0, 0, 10, 10), {}}};
  const RowGrid g = grid_for(field, 0.0);
  std::vector<Waypoint> route{{{1, 1}, 0, SegmentKind::transit, false, false, 0},
                              {{9, 1}, 0, SegmentKind::transit, false, false, 0},
                              {{9, 9}, 0, SegmentKind::link, true, true, 0}};
  EXPECT_EQ(sweep_route(route, 1.0, g).area_m2(), 0.0);
}

TEST(Sweep, TwoSweepsIntersect) {
  const std::vector<PolygonWithHoles> field{{rect(0, 0, 10, 10), {}}};
  const RowGrid g = grid_for(field, 0.0);
  std::vector<Waypoint> a{{{0, 5}, 0, SegmentKind::swath, true, false, 1}, {{10, 5}, 0, SegmentKind::swath, true, false, 1}};
  std::vector<Waypoint> b{{{5, 0}, 0, SegmentKind::swath, true, false, 1}, {{5, 10}, 0, SegmentKind::swath, true, false, 1}};
  EXPECT_NEAR(sweep_route(a, 1.0, g).intersect(sweep_route(b, 1.0, g)).area_m2(), 1.0, 0.03);
}

TEST(Sweep, ATrajectoryOfAnHourAt20HzSweepsItsPasses) {
  const std::vector<PolygonWithHoles> field{{rect(0, 0, 45, 40), {}}};
  const RowGrid g = grid_for(field, 0.0);
  SweepAccumulator acc(g, 1.0);
  // 44 passes of 45 m at 0.4 m/s, 20 Hz: ~100 000 poses.
  for (int k = 0; k < 44; ++k) {
    const double y = 0.5 + 0.9 * k;
    for (int i = 0; i <= 2250; ++i) {
      const double x = (k % 2 == 0) ? 0.02 * i : 45.0 - 0.02 * i;
      acc.add_pose({x, y, k % 2 == 0 ? 0.0 : M_PI}, true);
    }
  }
  const double area = acc.sweep().intersect(rasterize_region(field, g)).area_m2();
  EXPECT_NEAR(area, 45.0 * (0.9 * 43 + 1.0), 2.0);
}

}  // namespace
}  // namespace swath::metrics
