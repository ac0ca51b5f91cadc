#include "executor/localization/ekf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "formats/geo/geometry.hpp"

namespace swath::loc {
namespace {

TEST(Ekf, JacobianMatchesFiniteDifferences) {
  StateVec x;
  x << 1.0, -2.0, 0.3, 0.12, -0.08, 2.5, 0.4, 0.05, -0.02, 0.03, -0.04, 0.6;
  Ekf ekf;
  ekf.set_state(x, StateCov::Identity());
  const double dt = 0.05;
  const StateCov f = ekf.jacobian(dt);
  for (int j = 0; j < kStateDim; ++j) {
    const double h = 1e-6;
    StateVec xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const StateVec col = (Ekf::transition(xp, dt) - Ekf::transition(xm, dt)) / (2 * h);
    for (int i = 0; i < kStateDim; ++i) EXPECT_NEAR(f(i, j), col[i], 1e-8) << i << "," << j;
  }
}

TEST(Ekf, PredictionAddsDtQAndMovesAlongHeading) {
  Ekf ekf;
  StateVec x = StateVec::Zero();
  x[kYaw] = M_PI / 2;
  x[kVx] = 0.4;
  ekf.set_state(x, StateCov::Zero());
  ekf.predict(0.05);  // one linearisation step: P = F 0 F' + dt Q
  for (int i = 0; i < kStateDim; ++i) {
    EXPECT_NEAR(ekf.covariance()(i, i), 0.05 * EkfConfig{}.q_rate[i], 1e-15) << i;
  }
  ekf.predict(9.95);
  EXPECT_NEAR(ekf.state()[kX], 0.0, 1e-9);
  EXPECT_NEAR(ekf.state()[kY], 4.0, 1e-9);
  // Yaw also integrates the growing yaw-rate variance: 0.03 t + 0.02 t^3 / 3 in the limit.
  EXPECT_NEAR(ekf.covariance()(kYaw, kYaw), 0.3 + 0.02 * 1000.0 / 3.0, 0.1);
}

TEST(Ekf, GateIsADistance) {
  // S = P + R = 1 in each axis: an innovation of 4.9 passes tau = 5, 5.1 does not.
  for (const double off : {4.9, 5.1}) {
    Ekf ekf;
    StateCov p = StateCov::Identity();
    p(kX, kX) = 0.5;
    ekf.set_state(StateVec::Zero(), p);
    const UpdateResult r = ekf.update_position(Eigen::Vector2d(off, 0.0),
                                               Eigen::Matrix2d::Identity() * 0.5 -
                                                   Eigen::Matrix2d(Eigen::Vector2d(0, 0.5).asDiagonal()),
                                               Eigen::Vector2d::Zero(), 5.0);
    EXPECT_NEAR(r.d2, off * off, 1e-9);
    EXPECT_EQ(r.accepted, off < 5.0);
    EXPECT_EQ(ekf.state()[kX] != 0.0, off < 5.0);
  }
}

TEST(Ekf, YawInnovationIsWrapped) {
  Ekf ekf;
  StateVec x = StateVec::Zero();
  x[kYaw] = 179.0 * M_PI / 180.0;
  StateCov p = StateCov::Identity();
  p(kYaw, kYaw) = 1e-3;
  ekf.set_state(x, p);
  const UpdateResult r = ekf.update_yaw(-179.0 * M_PI / 180.0, 1e-3, 5.0);
  ASSERT_TRUE(r.accepted);
  EXPECT_NEAR(std::abs(ekf.state()[kYaw]), M_PI, 1e-9);  // halfway: exactly +-180 deg
  EXPECT_NEAR(r.d2, std::pow(2.0 * M_PI / 180.0, 2) / 2e-3, 1e-9);
}

TEST(Ekf, LeverArmEntersThePositionModel) {
  Ekf ekf;
  StateVec x = StateVec::Zero();
  x[kYaw] = M_PI / 2;  // facing north: the master antenna 0.3 m behind is 0.3 m south
  StateCov p = StateCov::Identity() * 1e-6;
  ekf.set_state(x, p);
  const UpdateResult r = ekf.update_position(Eigen::Vector2d(0.0, -0.3),
                                             Eigen::Matrix2d::Identity() * 1e-6,
                                             Eigen::Vector2d(-0.3, 0.0), 5.0);
  EXPECT_TRUE(r.accepted);
  EXPECT_NEAR(r.d2, 0.0, 1e-12);
}

// Roll, pitch, z and the unobserved rates stay exactly decoupled from the planar states, so
// their unbounded variance growth never leaks into x, y, yaw.
TEST(Ekf, UnobservedStatesStayDecoupled) {
  Ekf ekf;
  ekf.set_state(StateVec::Zero(), StateCov::Identity() * 0.01);
  for (int i = 0; i < 2000; ++i) {
    ekf.predict(0.05);
    ekf.update_twist(0.4, 0.1, Eigen::Matrix2d::Identity() * 1e-4, 10.0);
    if (i % 2 == 0) {
      const double t = 0.05 * i;
      ekf.update_position(Eigen::Vector2d(std::cos(t), std::sin(t)),
                          Eigen::Matrix2d::Identity() * 1e-4, Eigen::Vector2d(-0.3, 0.0), 1e9);
      ekf.update_yaw(0.1 * t, 1e-4, 1e9);
    }
  }
  const StateVec& x = ekf.state();
  for (const int i : {kZ, kRoll, kPitch, kVz, kWx, kWy}) EXPECT_EQ(x[i], 0.0) << i;
  for (const int i : {kRoll, kPitch}) {
    for (const int j : {kX, kY, kYaw, kVx, kVy, kWz}) EXPECT_EQ(ekf.covariance()(i, j), 0.0);
  }
  EXPECT_TRUE(ekf.covariance().allFinite());
}

}  // namespace
}  // namespace swath::loc
