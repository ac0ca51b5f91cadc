// Where the dock, its marker and the rear camera are, shared by the docking controller, the
// marker detector and the simulator's camera renderer, so all three agree on one geometry.
//
// Dock frame D: origin at the contact plate centre on the ground, x along the dock's facing
// (Route::dock.yaw_rad, away from the back wall), y to the left, z up. The robot reverses onto
// the plate; docked, its reference point sits `docked_offset_m` in front of the plate centre
// with its heading along +x (rear to the wall). The ArUco marker is on the back wall,
// `marker_behind_plate_m` behind the plate centre, facing +x, centre `marker_height_m` up.
#pragma once

#include <cmath>

#include "formats/geo/geometry.hpp"

namespace swath::exec {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx_px = 320.0;  // a 90° horizontal field of view at 640 px
  double fy_px = 320.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  // OpenCV's distortion model
};

// The rear camera looks straight backwards, level.
struct RearCamera {
  CameraIntrinsics intrinsics;
  double x_m = -0.45;  // optical centre in the body frame (x forward of the reference point)
  double y_m = 0.0;
  double z_m = 0.30;
};

struct DockGeometry {
  int marker_dictionary = 0;  // cv::aruco::DICT_4X4_50
  int marker_id = 7;
  double marker_size_m = 0.16;
  double marker_height_m = 0.30;
  double marker_behind_plate_m = 0.30;
  double docked_offset_m = 0.35;
  // The dock's body behind the plate, what the LiDAR sees of the dock: the back wall carrying
  // the marker (its face marker_behind_plate_m behind the plate centre) and the housing behind
  // it. Measure them on the dock; the stop zone leaves out exactly this box.
  double wall_width_m = 0.60;
  double wall_depth_m = 0.15;
};

// a ⊕ b: b expressed in a's frame, composed.
inline Pose2 pose_compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return {a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m,
          wrap_angle_rad(a.yaw_rad + b.yaw_rad)};
}
inline Pose2 pose_inverse(const Pose2& a) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return {-c * a.x_m - s * a.y_m, s * a.x_m - c * a.y_m, wrap_angle_rad(-a.yaw_rad)};
}
// b in a's frame: pose_inverse(a) ⊕ b.
inline Pose2 pose_relative(const Pose2& a, const Pose2& b) { return pose_compose(pose_inverse(a), b); }

// The robot's reference pose when docked, in the world frame of `dock`.
inline Pose2 docked_pose(const Pose2& dock, const DockGeometry& g) {
  return pose_compose(dock, {g.docked_offset_m, 0.0, 0.0});
}

}  // namespace swath::exec
