// Breaches by edge kind on a true trajectory: the footprint across a hard edge, the reference
// point beyond the margin outside a soft one.
#include "sim/runner/breach_count.hpp"

#include <gtest/gtest.h>

namespace swath::sim {
namespace {

// A 20 m x 10 m field, its south edge a fence; the dock inside, away from it.
Route fenced_field() {
  Route r;
  r.robot.footprint_radius_m = 0.6;
  r.boundary = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
  r.boundary_edges = {EdgeKind::hard, EdgeKind::soft, EdgeKind::soft, EdgeKind::soft};
  r.dock = {18, 8, M_PI};
  r.staging = {17.3, 8, M_PI};
  return r;
}

// Drives straight down from y0 to y1 at x, 5 cm a step; the boundary margin is the distance to
// the nearest edge of the rectangle, positive inside.
void drive(BreachCounter& c, double x, double y0, double y1) {
  const int n = static_cast<int>(std::abs(y1 - y0) / 0.05);
  for (int k = 0; k <= n; ++k) {
    const double y = y0 + (y1 - y0) * k / n;
    const double inside = std::min({x, 20 - x, y, 10 - y});
    const double outside = std::max({-x, x - 20, -y, y - 10});
    c.observe({x, y}, outside > 0 ? -outside : inside);
  }
}

TEST(BreachCount, FootprintAcrossAHardEdgeIsAHardBreach) {
  BreachCounter c(fenced_field(), {}, 0.30);
  drive(c, 5, 5, 0.7);  // the footprint stops 0.10 m short of the fence
  EXPECT_EQ(c.total(), 0U);
  drive(c, 5, 0.7, 0.5);  // 0.10 m into it: the reference point is still 0.5 m inside
  EXPECT_EQ(c.hard(), 1U);
  EXPECT_EQ(c.soft(), 0U);
  drive(c, 5, 0.5, -0.5);  // on through the fence: still the same breach
  EXPECT_EQ(c.total(), 1U);
}

TEST(BreachCount, SoftEdgesCountTheReferencePointAsBefore) {
  BreachCounter c(fenced_field(), {}, 0.30);
  drive(c, 5, 5, 10.25);  // footprint over the grass edge, the reference point 0.25 m beyond
  EXPECT_EQ(c.total(), 0U);
  drive(c, 5, 10.25, 10.4);
  EXPECT_EQ(c.soft(), 1U);
  EXPECT_EQ(c.hard(), 0U);
  // The same field without kinds (a 1.0 route): the fence is judged like grass.
  Route soft = fenced_field();
  soft.boundary_edges.clear();
  BreachCounter s(soft, {}, 0.30);
  drive(s, 5, 5, 0.2);
  EXPECT_EQ(s.total(), 0U);
}

TEST(BreachCount, TheDockLaneAndApproachAreNoBreach) {
  Route r = fenced_field();
  r.dock = {10, -3, -M_PI / 2};  // outside the fence, reached through a gate
  r.staging = {10, -2.3, -M_PI / 2};
  BreachCounter c(r, exec::Corridor{{{10, -3}, {10, 2}}, 0.6, {}}, 0.30);
  drive(c, 10, 5, -3);
  EXPECT_EQ(c.total(), 0U);
}

}  // namespace
}  // namespace swath::sim
