#include "executor/planning/path_smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swath::nav {
namespace {

double max_turn(const std::vector<Point2>& p) {
  double m = 0.0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Point2 a = p[i] - p[i - 1], b = p[i + 1] - p[i];
    m = std::max(m, std::abs(std::atan2(cross(a, b), dot(a, b))));
  }
  return m;
}

std::vector<Point2> corner_path() {
  std::vector<Point2> raw = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}};
  std::vector<Point2> out;
  out.reserve(512);
  resample(raw, 0.1, out);
  return out;
}

TEST(PathSmoother, KeepsEndpointsAndRoundsACorner) {
  Costmap2D free_map(100, 100, 0.05, {-1.0, -1.0}, 0);
  std::vector<Point2> p = corner_path();
  const double before = max_turn(p);
  const Point2 first = p.front(), last = p.back();
  PathSmoother s(512);
  s.smooth(p, free_map);
  EXPECT_EQ(p.front(), first);
  EXPECT_EQ(p.back(), last);
  EXPECT_NEAR(before, M_PI / 2, 1e-9);
  EXPECT_LT(max_turn(p), 0.5 * before);
}

TEST(PathSmoother, StraightLinesStayStraight) {
  Costmap2D free_map(100, 100, 0.05, {-1.0, -1.0}, 0);
  std::vector<Point2> raw = {{0.0, 0.0}, {3.0, 1.0}};
  std::vector<Point2> p;
  p.reserve(512);
  resample(raw, 0.1, p);
  PathSmoother s(512);
  s.smooth(p, free_map);
  // Points may slide along the line (the last step is shorter), never off it.
  const Point2 dir = (1.0 / std::sqrt(10.0)) * Point2{3.0, 1.0};
  for (const Point2& q : p) EXPECT_NEAR(cross(dir, q), 0.0, 1e-9);
  EXPECT_EQ(p.back(), raw.back());
}

TEST(PathSmoother, NeverMovesAPointIntoInscribedCost) {
  // The corner's inside is blocked: smoothing would cut it.
  Costmap2D m(100, 100, 0.05, {-1.0, -1.0}, 0);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const Point2 c = m.cell_centre({x, y});
      if (c.x < 1.97 && c.y > 0.03) m.set_cost({x, y}, kCostInscribed);
    }
  std::vector<Point2> p = corner_path();
  for (const Point2& q : p) ASSERT_FALSE(impassable(m.cost_at(q)));
  PathSmoother s(512);
  s.smooth(p, m);
  for (const Point2& q : p) EXPECT_FALSE(impassable(m.cost_at(q))) << q.x << "," << q.y;
}

TEST(PathSmoother, NeverPullsThePathNearerToAnObstacleThanThePlannerPutIt) {
  // Inflated cost rising towards the corner's inside: smoothing the corner would cut into it.
  Costmap2D m(100, 100, 0.05, {-1.0, -1.0}, 0);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const Point2 c = m.cell_centre({x, y});
      if (c.x < 1.97 && c.y > 0.03) {
        const double d = std::min(1.97 - c.x, c.y - 0.03);  // depth into the corner's inside
        m.set_cost({x, y}, static_cast<std::uint8_t>(std::min(252.0, 20.0 + 400.0 * d)));
      }
    }
  std::vector<Point2> p = corner_path();
  std::vector<std::uint8_t> planned;
  for (const Point2& q : p) planned.push_back(m.cost_at(q));
  PathSmoother s(512);
  s.smooth(p, m);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE(m.cost_at(p[i]), std::max<std::uint8_t>(planned[i], kCostFree)) << p[i].x << "," << p[i].y;
  }
  // In free space the same corner is rounded (the rule does not freeze smoothing).
  Costmap2D free_map(100, 100, 0.05, {-1.0, -1.0}, 0);
  std::vector<Point2> q = corner_path();
  s.smooth(q, free_map);
  EXPECT_LT(max_turn(q), 0.5);
}

TEST(Resample, SpacingAndEnds) {
  std::vector<Point2> raw = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.55}};
  std::vector<Point2> out;
  out.reserve(64);
  resample(raw, 0.1, out);
  EXPECT_EQ(out.front(), raw.front());
  EXPECT_EQ(out.back(), raw.back());
  for (std::size_t i = 0; i + 2 < out.size(); ++i) EXPECT_NEAR(distance(out[i], out[i + 1]), 0.1, 0.03);
}

TEST(TruncateAhead, StartsAtTheNearestPointAndStopsAtLength) {
  std::vector<Point2> raw = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}};
  std::vector<Point2> out;
  out.reserve(64);
  EXPECT_FALSE(truncate_ahead(raw, {2.0, 0.3}, 5.0, out));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x, 2.0, 1e-12);
  EXPECT_NEAR(out[0].y, 0.0, 1e-12);
  EXPECT_NEAR(out[1].x, 7.0, 1e-12);
  EXPECT_TRUE(truncate_ahead(raw, {9.0, 8.0}, 5.0, out));
  EXPECT_EQ(out.back(), raw.back());
}

}  // namespace
}  // namespace swath::nav
