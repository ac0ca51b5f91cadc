# swath_dock_marker_api: the dock geometry and the detector interface (no OpenCV), for the
# executor. swath_dock_marker: the detector itself, the only OpenCV on the robot.
swath_library(swath_dock_marker_api LAYER executor SOURCES marker_detector.cpp)
swath_library(swath_dock_marker LAYER dock_marker SOURCES aruco_detector.cpp
  LINKS PUBLIC swath_dock_marker_api PRIVATE opencv_core opencv_aruco opencv_calib3d)
