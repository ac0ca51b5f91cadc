// The simulator's rear camera: an 8-bit grey image of the dock (back wall, printed ArUco marker
// on a white plate, ground) seen from the robot's true pose, with blur and sensor noise, for the
// real marker detector. The marker is OpenCV's own drawing (cv::aruco::drawMarker) warped into
// the view by a homography; wall, ground and sky are flat shades (the wall a clipped polygon). Pinhole model without
// distortion.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "executor/dock_marker/dock_geometry.hpp"

namespace swath::sim {

struct CameraNoise {
  double noise_sigma = 4.0;     // grey levels, Gaussian per pixel
  double blur_sigma_px = 0.9;   // Gaussian blur (optics, motion)
  std::uint64_t seed = 1;
};

class RearCameraRenderer {
 public:
  RearCameraRenderer(const exec::RearCamera& camera, const exec::DockGeometry& dock,
                     const Pose2& dock_world, const CameraNoise& noise = {});
  ~RearCameraRenderer();
  // Renders from the robot's true reference pose (world frame); the returned buffer is reused.
  const std::vector<std::uint8_t>& render(const Pose2& robot_true);
  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swath::sim
