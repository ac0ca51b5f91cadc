#include "planner/region/region.hpp"

#include <gtest/gtest.h>

namespace swath::region {
namespace {

Ring rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

TEST(Region, SquareObstacleBufferArea) {
  const Ring b = rect(0, 0, 20, 20);
  const auto a = admissible_region(b, {rect(9, 9, 11, 11)}, 0.5, {}, 64);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].holes.size(), 1u);
  // 2x2 square grown by 0.5: 4 + 4*2*0.5 + pi*0.25.
  const double grown = 4 + 4 + M_PI * 0.25;
  EXPECT_NEAR(area_m2(a), 400 - grown, 0.01);
  EXPECT_LT(area_m2(a), 400 - grown);  // the circumscribed disk never under-buffers
}

TEST(Region, NeckSplitsIntoComponents) {
  // Two obstacles leave a 1 m gap; with delta 0.65 their buffers close it.
  const Ring b = rect(0, 0, 20, 10);
  const auto a = admissible_region(b, {rect(9, 0, 11, 4.5), rect(9, 5.5, 11, 10)}, 0.65);
  EXPECT_EQ(a.size(), 2u);
  const auto open = admissible_region(b, {rect(9, 0, 11, 4.5), rect(9, 5.5, 11, 10)}, 0.4);
  EXPECT_EQ(open.size(), 1u);
}

TEST(Region, NonConvexObstacleAndOverlaps) {
  const Ring b = rect(0, 0, 30, 30);
  const Ring ell{{5, 5}, {15, 5}, {15, 7}, {7, 7}, {7, 15}, {5, 15}};
  const auto a = admissible_region(b, {ell, rect(6, 6, 9, 9)}, 0.0);
  EXPECT_NEAR(area_m2(a), 900 - (20 + 16) - 4, 1e-9);  // L (36 m2) plus the part of the square outside it
}

// Distance from p to the segment's nearest point.
double to_segment(Point2 p, const std::array<Point2, 2>& s) { return point_segment_distance(p, s[0], s[1]); }

TEST(Region, HardEdgesRemoveTheirBandAndSoftOnesDoNot) {
  const Ring b = rect(0, 0, 20, 10);
  const auto soft = admissible_region(b, {}, 0.65);
  EXPECT_NEAR(area_m2(soft), 200.0, 1e-9);  // today's rule: A reaches the soft boundary
  // South and east edges hard (a fence, a wall), the others soft.
  HardEdges hard{{{Point2{0, 0}, Point2{20, 0}}, {Point2{20, 0}, Point2{20, 10}}}, 1.25};
  const auto a = admissible_region(b, {}, 0.65, hard, 64);
  ASSERT_EQ(a.size(), 1u);
  // The band is never thinner than the clearance (the disk circumscribes) and at most 0.12 %
  // thicker with 64 sides.
  EXPECT_LT(area_m2(a), (20 - 1.25) * (10 - 1.25) + 1e-9);
  EXPECT_GT(area_m2(a), (20 - 1.25 * 1.0013) * (10 - 1.25 * 1.0013));
  double nearest_hard = 1e9, nearest_soft = 1e9;
  for (const Point2& p : a[0].outer) {
    for (const auto& s : hard.segments) nearest_hard = std::min(nearest_hard, to_segment(p, s));
    nearest_soft = std::min({nearest_soft, p.x, 10 - p.y});
  }
  EXPECT_GE(nearest_hard, 1.25 - 1e-9);
  EXPECT_NEAR(nearest_soft, 0.0, 1e-9);
  EXPECT_THROW((void)admissible_region(b, {}, 0.65, HardEdges{hard.segments, 0.0}), std::invalid_argument);
}

TEST(Clip, CrossingObstacleIsClippedAndOutsideIsAnError) {
  const Ring b = rect(0, 0, 10, 10);
  const ClipResult c = clip_obstacles(b, {rect(8, 4, 12, 6), rect(2, 2, 3, 3)}, {"obstacle 1", "obstacle 2"});
  EXPECT_NEAR(c.area_m2, 4 + 1, 1e-9);
  EXPECT_EQ(c.warnings.size(), 1u);
  EXPECT_THROW((void)clip_obstacles(b, {rect(20, 20, 21, 21)}, {"obstacle 7"}), std::runtime_error);
  try {
    (void)clip_obstacles(b, {rect(20, 20, 21, 21)}, {"obstacle 7"});
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 7"), std::string::npos);
  }
}

TEST(Clip, OverlapsCountedOnce) {
  const ClipResult c = clip_obstacles(rect(0, 0, 10, 10), {rect(1, 1, 3, 3), rect(2, 2, 4, 4)}, {"a", "b"});
  EXPECT_NEAR(c.area_m2, 7.0, 1e-9);
}

}  // namespace
}  // namespace swath::region
