#include "sim/runner/time_optimal.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::sim {
namespace {

TEST(TimeOptimal, TrapezoidAndTriangleProfiles) {
  // 10 m at 0.5 m/s, 0.5 m/s^2: 1 s up, 1 s down (0.5 m total), 9.5 m cruising.
  EXPECT_NEAR(trapezoid_time_s(10.0, 0.5, 0.5), 2.0 + 19.0, 1e-12);
  // 0.25 m never reaches v_max: 2 sqrt(d / a).
  EXPECT_NEAR(trapezoid_time_s(0.25, 0.5, 0.5), 2.0 * std::sqrt(0.5), 1e-12);
  EXPECT_EQ(trapezoid_time_s(0.0, 0.5, 0.5), 0.0);
}

TEST(TimeOptimal, StopsAndTurnsOnlyAtSharpVertices) {
  MotionLimits l;
  // A U-turn route: 10 m east, 1 m north, 10 m west: two 90 deg stops.
  std::vector<Waypoint> u{{{0, 0}}, {{5, 0}}, {{10, 0}}, {{10, 1}}, {{0, 1}}};
  const double turn = trapezoid_time_s(M_PI / 2, l.w_max_radps, l.alpha_max_radps2);
  const double expect = 2 * trapezoid_time_s(10.0, 0.5, 0.5) + trapezoid_time_s(1.0, 0.5, 0.5) + 2 * turn;
  EXPECT_NEAR(time_optimal_s(u, l), expect, 1e-9);
  // A 10 deg kink costs nothing.
  const double k = 10.0 * M_PI / 180.0;
  std::vector<Waypoint> kink{{{0, 0}}, {{5, 0}}, {{5 + 5 * std::cos(k), 5 * std::sin(k)}}};
  EXPECT_NEAR(time_optimal_s(kink, l), trapezoid_time_s(10.0, 0.5, 0.5), 1e-9);
  EXPECT_NEAR(route_length_m(u), 21.0, 1e-12);
}

}  // namespace
}  // namespace swath::sim
