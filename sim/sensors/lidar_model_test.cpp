#include "sim/sensors/lidar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swath::sim {
namespace {

TEST(LidarModel, SeesTheObstacleAheadInTheBodyFrameAndTheGround) {
  Route r;
  r.boundary = {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}};
  r.obstacles = {{{3, 5}, {5, 5}, {5, 7}, {3, 7}}};  // 2 m square north-east of the robot
  Scenario sc;
  World w(r, sc);
  LidarParams p;
  p.dropout = 0.0;
  LidarModel lidar(w, p, 1);
  // Robot at (4, 0) heading north: the obstacle's near face is 5 m straight ahead.
  auto pts = lidar.scan(0.0, {4.0, 0.0, M_PI / 2});
  EXPECT_EQ(pts.size(), 2000u);
  int ahead = 0, ground = 0;
  for (const auto& q : pts) {
    if (!q.hit) {
      EXPECT_NEAR(std::hypot(q.x_m, q.y_m), 10.0, 1e-4);
      continue;
    }
    if (q.z_m > 0.1 && std::abs(q.y_m) < 0.5 && q.x_m > 0) {
      EXPECT_NEAR(q.x_m, 5.0, 0.1);  // body frame: forward
      ++ahead;
    }
    if (q.z_m < 0.1) ++ground;
  }
  EXPECT_GE(ahead, 3 * 5);  // three rings reach it, a few beams each
  EXPECT_GE(ground, 450);   // the -7 deg ring on open ground (~4 m away)
}

// A 0.2 m box straight ahead of the sensor (0.45 m up): the −7° ring shows its face from 2.85 m
// (0.1 m up) to 2.04 m; nearer, every ring passes over it. A ring outside the −7°..+52° field
// of view is refused.
TEST(LidarModel, LowObstacleIsBelowTheFieldOfViewNearTheSensor) {
  Route r;
  r.boundary = {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}};
  LidarParams p;
  p.dropout = 0.0;
  p.range_sigma_m = 0.0;
  p.sensor_z_m = 0.45;
  auto box_hits = [&](double ahead_m) {
    Scenario sc;
    Box b;
    b.at.p = Point2{ahead_m + 0.15, 0.0};
    b.length_m = b.width_m = 0.3;
    b.height_m = 0.2;
    sc.boxes.push_back(b);
    World w(r, sc);
    LidarModel lidar(w, p, 1);
    int n = 0;
    for (const auto& q : lidar.scan(0.0, {0.0, 0.0, 0.0})) n += q.hit && q.z_m > 0.05 && q.x_m > 0.0 && q.x_m < ahead_m + 0.35;
    return n;
  };
  EXPECT_GT(box_hits(2.5), 0);
  EXPECT_EQ(box_hits(1.5), 0);
  Scenario sc;
  World w(r, sc);
  LidarParams wide = p;
  wide.elevations_deg = {-15.0, 0.0};
  EXPECT_THROW(LidarModel(w, wide, 1), std::invalid_argument);
}

TEST(LidarModel, DropoutsThinTheScan) {
  Route r;
  r.boundary = {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}};
  Scenario sc;
  World w(r, sc);
  LidarParams p;
  p.dropout = 0.2;
  LidarModel lidar(w, p, 3);
  const auto n = lidar.scan(0.0, {0, 0, 0}).size();
  EXPECT_GT(n, 1500u);
  EXPECT_LT(n, 1700u);
}

}  // namespace
}  // namespace swath::sim
