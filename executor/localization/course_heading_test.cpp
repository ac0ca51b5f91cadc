#include "executor/localization/course_heading.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::loc {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(CourseHeading, StraightLineAfterFullWindow) {
  CourseHeading ch;
  CourseHeading::Estimate est;
  const double yaw = 30.0 * kDeg;
  int estimates = 0;
  for (int i = 0; i < 12; ++i) {
    const double s = 0.11 * i;  // every 0.11 m: only every third enters (delta_p = 0.3)
    const auto r = ch.add({s * std::cos(yaw), s * std::sin(yaw)}, 0.0, 0.4, 0.01, est);
    if (r == CourseHeading::Result::estimate) ++estimates;
  }
  ASSERT_EQ(estimates, 0);  // positions at 0, 0.33, 0.66, 0.99 only: window of 5 not yet full
  EXPECT_EQ(ch.size(), 4);
  const auto r = ch.add({1.32 * std::cos(yaw), 1.32 * std::sin(yaw)}, 0.0, 0.4, 0.01, est);
  ASSERT_EQ(r, CourseHeading::Result::estimate);
  EXPECT_NEAR(est.yaw_rad, yaw, 1e-9);
  EXPECT_NEAR(est.dispersion, 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(est.var_rad2), std::sqrt(2.0) * 0.01 / 1.32, 1e-9);
}

TEST(CourseHeading, NothingFromStandstillOrTurningInPlace) {
  CourseHeading ch;
  CourseHeading::Estimate est;
  for (int i = 0; i < 4; ++i) ch.add({0.31 * i, 0.0}, 0.0, 0.4, 0.01, est);
  ASSERT_EQ(ch.size(), 4);
  // Turning in place: the reference point barely moves, the speed is ~0, odometry yaw spins.
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(ch.add({0.9 + 0.4 * std::cos(i * 0.1), 0.4 * std::sin(i * 0.1)}, i * 0.1, 0.0, 0.01,
                     est),
              CourseHeading::Result::none);
  }
  EXPECT_EQ(ch.size(), 0);
}

TEST(CourseHeading, TurnsMakeTheWindowInconsistent) {
  CourseHeading ch;
  CourseHeading::Estimate est;
  const Point2 pts[] = {{0, 0}, {0.4, 0}, {0.4, 0.4}, {0.8, 0.4}, {0.8, 0.8}};
  CourseHeading::Result r = CourseHeading::Result::none;
  for (const Point2& p : pts) r = ch.add(p, 0.0, 0.4, 0.01, est);
  EXPECT_EQ(r, CourseHeading::Result::inconsistent);
  EXPECT_NEAR(est.dispersion, 1.0 - std::sqrt(2.0) / 2.0, 1e-9);  // R_bar of 0,90,0,90 deg
}

TEST(CourseHeading, ArcWithOdometryHeadingHasNoLag) {
  CourseHeading ch;
  CourseHeading::Estimate est;
  const double radius = 3.0;
  CourseHeading::Result r = CourseHeading::Result::none;
  double heading = 0.0;
  for (int i = 0; i <= 5; ++i) {
    const double a = i * 0.35 / radius;  // arc steps of 0.35 m, counter-clockwise
    heading = a + M_PI / 2;
    r = ch.add({radius * std::cos(a), radius * std::sin(a)}, heading + 1.0, 0.4, 0.01, est);
  }
  ASSERT_EQ(r, CourseHeading::Result::estimate);
  // The odometry heading carries an arbitrary offset (+1 rad) the estimate must not inherit,
  // and the window spans 16 deg of turn, which plain Eq. 10 would lag by 8 deg.
  EXPECT_NEAR(wrap_angle_rad(est.yaw_rad - heading), 0.0, 0.1 * kDeg);
}

TEST(CourseHeading, ReversingPointsBackwards) {
  CourseHeading ch;
  CourseHeading::Estimate est;
  CourseHeading::Result r = CourseHeading::Result::none;
  for (int i = 0; i < 5; ++i) r = ch.add({-0.31 * i, 0.0}, 0.0, -0.3, 0.01, est);
  ASSERT_EQ(r, CourseHeading::Result::estimate);
  EXPECT_NEAR(est.yaw_rad, 0.0, 1e-9);  // moving west backwards = facing east
  // Switching to forward empties the window.
  EXPECT_EQ(ch.add({-1.6, 0.0}, 0.0, 0.3, 0.01, est), CourseHeading::Result::none);
  EXPECT_EQ(ch.size(), 1);
}

}  // namespace
}  // namespace swath::loc
