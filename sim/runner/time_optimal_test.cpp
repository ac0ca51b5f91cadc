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

TEST(TimeOptimal, LengthOrTurningWhicheverTakesLonger) {
  MotionLimits l;
  // A U-turn route: 10 m east, 1 m north, 10 m west: 21 m and pi of turning.
  std::vector<Waypoint> u{{{0, 0}}, {{5, 0}}, {{10, 0}}, {{10, 1}}, {{0, 1}}};
  EXPECT_NEAR(time_optimal_s(u, l), trapezoid_time_s(21.0, 0.5, 0.5), 1e-9);
  EXPECT_NEAR(route_length_m(u), 21.0, 1e-12);
  // A tight zig-zag: 20 legs of 0.1 m with 170 deg turns; turning dominates.
  std::vector<Waypoint> z;
  for (int i = 0; i <= 20; ++i) z.push_back({{0.1 * i, (i % 2) * 0.6}});
  double turn = 0.0;
  for (int i = 2; i <= 20; ++i) {
    const Point2 a = z[i - 1].p - z[i - 2].p, b = z[i].p - z[i - 1].p;
    turn += std::abs(wrap_angle_rad(std::atan2(b.y, b.x) - std::atan2(a.y, a.x)));
  }
  EXPECT_NEAR(time_optimal_s(z, l), trapezoid_time_s(turn, l.w_max_radps, l.alpha_max_radps2), 1e-9);
  EXPECT_GT(trapezoid_time_s(turn, l.w_max_radps, l.alpha_max_radps2), trapezoid_time_s(route_length_m(z), 0.5, 0.5));
}

}  // namespace
}  // namespace swath::sim
