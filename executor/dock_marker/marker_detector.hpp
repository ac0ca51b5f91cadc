// The docking controller's view of the rear-camera marker detector. The detector itself
// (OpenCV aruco + solvePnP) lives in executor/dock_marker/, the only OpenCV on the robot; the
// executor reaches it through this interface and a factory the program installs at start-up
// (swath-exec and the simulator call dock::install_aruco_detector()).
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "executor/dock_marker/dock_geometry.hpp"

namespace swath::exec {

struct MarkerObservation {
  double t_s = 0.0;
  Pose2 robot_in_dock;  // the robot's reference pose in the dock frame D, from the full PnP pose
  double range_m = 0.0;  // camera to marker centre
  // The marker centre in the camera frame (x right, y down, z along the optical axis). Bearing
  // and range are well determined; the marker's own tilt about the vertical is not (a distant
  // square), so the controller fuses its heading with odometry (docking_controller.cpp).
  double marker_x_m = 0.0, marker_y_m = 0.0, marker_z_m = 0.0;
};

class MarkerDetector {
 public:
  virtual ~MarkerDetector() = default;
  // An 8-bit grey image, row-major without padding. True when the dock's marker was found.
  // `yaw_prior_rad`: the robot's heading in the dock frame as odometry/localization believe it
  // (NaN if unknown); it picks between the two poses a distant square marker allows.
  virtual bool detect(double t_s, int width, int height, std::span<const std::uint8_t> pixels,
                      MarkerObservation& out, double yaw_prior_rad) = 0;
};

using MarkerDetectorFactory = std::unique_ptr<MarkerDetector> (*)(const RearCamera&, const DockGeometry&);
// Process-wide; nullptr (the default) means no detector: docking then fails with a clear state.
void set_marker_detector_factory(MarkerDetectorFactory factory);
MarkerDetectorFactory marker_detector_factory();

}  // namespace swath::exec
