swath_library(swath_georef LAYER planner SOURCES georef.cpp
  LINKS PUBLIC swath_geo PRIVATE swath_perimeter Eigen3::Eigen opencv_core opencv_imgcodecs)
swath_test(georef_test SOURCES georef_test.cpp LINKS swath_georef swath_geo opencv_core opencv_imgproc opencv_imgcodecs
  LABELS planner TIMEOUT 60)
