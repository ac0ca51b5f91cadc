#include "executor/control/rotate_to_heading.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::nav {
namespace {

TEST(RotateToHeading, StartsAboveTheStartAngleAndStopsOnlyBelowTheStopAngle) {
  RotateToHeading r(0.785, 0.35);
  EXPECT_FALSE(r.update(0.5));   // between the two: keeps driving
  EXPECT_TRUE(r.update(0.9));    // beyond the start angle: turns in place
  EXPECT_TRUE(r.update(0.5));    // between the two: keeps turning (hysteresis)
  EXPECT_TRUE(r.active());
  EXPECT_FALSE(r.update(0.3));   // below the stop angle: drives
  EXPECT_FALSE(r.update(0.5));
  EXPECT_TRUE(r.update(-0.9));   // either side
  EXPECT_TRUE(r.update(-0.4));
  EXPECT_FALSE(r.update(-0.2));
}

TEST(RotateToHeading, ResetDrivesAgain) {
  RotateToHeading r(0.785, 0.35);
  ASSERT_TRUE(r.update(1.0));
  r.reset();
  EXPECT_FALSE(r.active());
  EXPECT_FALSE(r.update(0.5));
}

TEST(RotateToHeading, TurnRateCappedFarFromTheTargetAndStoppingOnItNear) {
  const double max_rate = 3.0, accel = 4.5, dt = 0.05;
  EXPECT_EQ(turn_rate_to(2.0, max_rate, accel, dt), 3.0);
  EXPECT_EQ(turn_rate_to(-2.0, max_rate, accel, dt), -3.0);
  for (const double err : {0.02, 0.1, -0.3}) {
    const double w = turn_rate_to(err, max_rate, accel, dt);
    EXPECT_LT(std::abs(w), max_rate);
    EXPECT_EQ(std::signbit(w), std::signbit(err));
    // Held one cycle, then braked at accel: it stops on the target.
    EXPECT_NEAR(std::abs(w) * dt + w * w / (2.0 * accel), std::abs(err), 1e-12) << err;
  }
  EXPECT_EQ(turn_rate_to(0.0, max_rate, accel, dt), 0.0);
}

}  // namespace
}  // namespace swath::nav
