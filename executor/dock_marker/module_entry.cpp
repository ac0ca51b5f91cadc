// The C entry point of libswath_dock_marker_module.so (detector_module.hpp).
#include "executor/dock_marker/aruco_detector.hpp"
#include "executor/dock_marker/detector_module.hpp"

extern "C" __attribute__((visibility("default"))) swath::exec::MarkerDetector* swath_make_dock_marker_detector(
    const swath::exec::RearCamera& camera, const swath::exec::DockGeometry& dock) {
  return new swath::dock::ArucoDockDetector(camera, dock);
}
