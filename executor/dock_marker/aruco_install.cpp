#include "executor/dock_marker/aruco_detector.hpp"

namespace swath::dock {

void install_aruco_detector() { exec::set_marker_detector_factory(&make_aruco_detector); }

}  // namespace swath::dock
