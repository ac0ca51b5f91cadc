// The real detector on rendered images: the pose it recovers is the pose rendered.
#include <gtest/gtest.h>

#include <cmath>

#include "executor/dock_marker/aruco_detector.hpp"
#include "executor/dock_marker/detector_module.hpp"
#include "sim/camera/rear_camera_renderer.hpp"

namespace swath {
namespace {

using exec::DockGeometry;
using exec::MarkerObservation;
using exec::RearCamera;

struct Vec3 {
  double x, y, z;
};

struct Rig {
  RearCamera cam;
  DockGeometry dock;
  Pose2 dock_world{12.0, -3.0, 0.7};
  sim::RearCameraRenderer renderer{cam, dock, dock_world, {}};
  dock::ArucoDockDetector detector{cam, dock};
  // Renders the robot at `in_dock` (dock frame) and detects.
  bool see(const Pose2& in_dock, MarkerObservation& obs, double yaw_prior_rad = NAN) {
    const auto& px = renderer.render(exec::pose_compose(dock_world, in_dock));
    return detector.detect(1.0, renderer.width(), renderer.height(), px, obs, yaw_prior_rad);
  }
};

// The marker centre in the camera frame (x right, y down, z forward) for a robot pose in D.
Vec3 expected_marker(const Rig& rig, const Pose2& r) {
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const double cx = r.x_m + c * rig.cam.x_m - s * rig.cam.y_m, cy = r.y_m + s * rig.cam.x_m + c * rig.cam.y_m;
  const double qx = -rig.dock.marker_behind_plate_m - cx, qy = -cy, qz = rig.dock.marker_height_m - rig.cam.z_m;
  return {qx * -s + qy * c, -qz, qx * -c + qy * -s};
}

TEST(DockMarker, BearingAndRangeAreAccurateAcrossTheApproach) {
  Rig rig;
  const Pose2 cases[] = {{1.05, 0.0, 0.0}, {1.05, 0.30, 0.26}, {1.05, -0.30, -0.26}, {0.8, 0.1, -0.1},
                         {0.5, -0.05, 0.05}, {0.36, 0.01, 0.0}, {1.3, 0.2, 0.1}};
  for (const Pose2& p : cases) {
    MarkerObservation obs;
    ASSERT_TRUE(rig.see(p, obs, p.yaw_rad + 0.05)) << p.x_m << "," << p.y_m << "," << p.yaw_rad;
    const auto e = expected_marker(rig, p);
    const double tol = 0.003 + 0.01 * obs.range_m;
    EXPECT_NEAR(obs.marker_x_m, e.x, tol) << p.x_m << "," << p.y_m;
    EXPECT_NEAR(obs.marker_y_m, e.y, tol) << p.x_m << "," << p.y_m;
    EXPECT_NEAR(obs.marker_z_m, e.z, tol) << p.x_m << "," << p.y_m;
  }
}

TEST(DockMarker, TheFullPoseIsAccurateCloseToThePlate) {
  Rig rig;
  const Pose2 cases[] = {{0.36, 0.01, 0.0}, {0.45, -0.02, 0.05}, {0.55, 0.03, -0.06}};
  for (const Pose2& p : cases) {
    MarkerObservation obs;
    ASSERT_TRUE(rig.see(p, obs, p.yaw_rad + 0.05));
    ASSERT_LT(obs.range_m, 0.45);
    EXPECT_NEAR(obs.robot_in_dock.x_m, p.x_m, 0.01) << p.x_m;
    EXPECT_NEAR(obs.robot_in_dock.y_m, p.y_m, 0.01) << p.x_m;
    EXPECT_NEAR(obs.robot_in_dock.yaw_rad, p.yaw_rad, 0.02) << p.x_m;
  }
}

TEST(DockMarker, NothingFoundWhenTheMarkerIsOutOfView) {
  Rig rig;
  MarkerObservation obs;
  EXPECT_FALSE(rig.see({1.0, 0.0, M_PI}, obs));       // facing the wall: the rear camera sees the field
  EXPECT_FALSE(rig.see({1.0, 0.0, M_PI / 2}, obs));   // sideways
}

TEST(DockMarker, AnotherMarkerIdIsIgnored) {
  Rig rig;
  DockGeometry other = rig.dock;
  other.marker_id = 8;
  dock::ArucoDockDetector wrong(rig.cam, other);
  const auto& px = rig.renderer.render(exec::pose_compose(rig.dock_world, {1.0, 0.0, 0.0}));
  MarkerObservation obs;
  EXPECT_FALSE(wrong.detect(0, rig.renderer.width(), rig.renderer.height(), px, obs, NAN));
  EXPECT_TRUE(rig.detector.detect(0, rig.renderer.width(), rig.renderer.height(), px, obs, NAN));
}

TEST(DockMarker, RejectsABufferOfTheWrongSize) {
  Rig rig;
  std::vector<std::uint8_t> px(100);
  MarkerObservation obs;
  EXPECT_FALSE(rig.detector.detect(0, 640, 480, px, obs, NAN));
  EXPECT_FALSE(rig.detector.detect(0, 0, 0, {}, obs, NAN));
}

}  // namespace
}  // namespace swath

namespace swath {
namespace {

TEST(DockMarkerModule, LoadsAndDetectsLikeTheLinkedDetector) {
  EXPECT_NE(exec::load_detector_module("/nonexistent/module.so").find("/nonexistent/module.so"), std::string::npos);
  ASSERT_EQ(exec::load_detector_module(SWATH_BIN_DIR "/libswath_dock_marker_module.so"), "");
  Rig rig;
  auto detector = exec::marker_detector_factory()(rig.cam, rig.dock);
  ASSERT_TRUE(detector);
  const auto& px = rig.renderer.render(exec::pose_compose(rig.dock_world, {0.45, -0.02, 0.05}));
  MarkerObservation obs;
  ASSERT_TRUE(detector->detect(0, rig.renderer.width(), rig.renderer.height(), px, obs, 0.05));
  EXPECT_NEAR(obs.robot_in_dock.x_m, 0.45, 0.01);
  EXPECT_NEAR(obs.robot_in_dock.y_m, -0.02, 0.01);
  exec::set_marker_detector_factory(nullptr);
}

}  // namespace
}  // namespace swath
