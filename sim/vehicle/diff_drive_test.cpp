#include "sim/vehicle/diff_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::sim {
namespace {

TEST(DiffDrive, StraightAndCircleWithoutErrorsAreExact) {
  VehicleErrors none{0.0, 0.0, 0.0};
  DiffDrive d({0, 0, 0}, 0.5, none, 1);
  for (int i = 0; i < 1000; ++i) d.step(0.01, 0.4, 0.4);
  EXPECT_NEAR(d.pose().x_m, 4.0, 1e-9);
  EXPECT_NEAR(d.pose().y_m, 0.0, 1e-9);
  // Left 0.3, right 0.5 on a 0.5 m track: w = 0.4 rad/s, v = 0.4, radius 1 m.
  DiffDrive c({0, 0, 0}, 0.5, none, 1);
  const double quarter_s = (M_PI / 2) / 0.4;
  const int n = 10000;
  for (int i = 0; i < n; ++i) c.step(quarter_s / n, 0.3, 0.5);
  EXPECT_NEAR(c.pose().x_m, 1.0, 1e-6);
  EXPECT_NEAR(c.pose().y_m, 1.0, 1e-6);
  EXPECT_NEAR(c.pose().yaw_rad, M_PI / 2, 1e-6);
}

TEST(DiffDrive, MiscalibrationMakesTheTrueMotionDifferFromTheEncoders) {
  VehicleErrors e{0.02, 0.05, 0.0};  // wheels 2 % bigger, track 5 % wider than configured
  DiffDrive d({0, 0, 0}, 0.5, e, 1);
  for (int i = 0; i < 1000; ++i) d.step(0.01, 0.4, 0.4);  // the encoders say 4 m
  EXPECT_NEAR(d.pose().x_m, 4.08, 1e-9);
  EXPECT_NEAR(d.true_track_m(), 0.525, 1e-12);
  DiffDrive spin({0, 0, 0}, 0.5, e, 1);
  // Encoders say a half turn (w = 0.4/0.5 rad/s for pi/0.8 s); truth turns less: wider track.
  const int n = 1000;
  for (int i = 0; i < n; ++i) spin.step((M_PI / 0.8) / n, -0.2, 0.2);
  EXPECT_NEAR(spin.pose().yaw_rad, M_PI * 1.02 / 1.05, 1e-6);
}

TEST(DiffDrive, SlipLosesDistanceDeterministicallyPerSeed) {
  VehicleErrors e{0.0, 0.0, 0.05};
  DiffDrive a({0, 0, 0}, 0.5, e, 7), b({0, 0, 0}, 0.5, e, 7);
  for (int i = 0; i < 10000; ++i) {
    a.step(0.01, 0.4, 0.4);
    b.step(0.01, 0.4, 0.4);
  }
  EXPECT_EQ(a.pose().x_m, b.pose().x_m);
  EXPECT_LT(a.pose().x_m, 40.0 * 0.99);
  EXPECT_GT(a.pose().x_m, 40.0 * 0.9);
}

}  // namespace
}  // namespace swath::sim
