// The rear-camera dock-marker detector: OpenCV aruco (DICT_4X4_50) finds the marker, solvePnP
// (IPPE_SQUARE) gives its pose, and the known dock geometry turns that into the robot's pose
// in the dock frame. The only OpenCV the robot links; no OpenCV type crosses this header.
#pragma once

#include <memory>

#include "executor/dock_marker/marker_detector.hpp"

namespace swath::dock {

class ArucoDockDetector final : public exec::MarkerDetector {
 public:
  ArucoDockDetector(const exec::RearCamera& camera, const exec::DockGeometry& dock);
  ~ArucoDockDetector() override;
  bool detect(double t_s, int width, int height, std::span<const std::uint8_t> pixels,
              exec::MarkerObservation& out, double yaw_prior_rad) override;
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<exec::MarkerDetector> make_aruco_detector(const exec::RearCamera& camera,
                                                         const exec::DockGeometry& dock);
// Makes make_aruco_detector the executor's detector factory.
void install_aruco_detector();

}  // namespace swath::dock
