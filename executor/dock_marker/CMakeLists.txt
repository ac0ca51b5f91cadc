# swath_dock_marker_api: the dock geometry, the detector interface and the module loader (no
# OpenCV), for the executor. swath_dock_marker: the detector itself, the only OpenCV on the
# robot, linked by the simulator and tests. swath_dock_marker_module: the same detector as a
# loadable module for swath-exec, which (layer executor) may not link OpenCV.
swath_library(swath_dock_marker_api LAYER executor SOURCES marker_detector.cpp detector_module.cpp)
swath_library(swath_dock_marker LAYER dock_marker SOURCES aruco_detector.cpp aruco_install.cpp
  LINKS PUBLIC swath_dock_marker_api PRIVATE opencv_core opencv_aruco opencv_calib3d)
add_library(swath_dock_marker_module MODULE aruco_detector.cpp module_entry.cpp)
target_include_directories(swath_dock_marker_module PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(swath_dock_marker_module PRIVATE opencv_core opencv_aruco opencv_calib3d)
target_compile_options(swath_dock_marker_module PRIVATE ${SWATH_WARNINGS})
set_target_properties(swath_dock_marker_module PROPERTIES SWATH_LAYER dock_marker
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin CXX_VISIBILITY_PRESET hidden)
