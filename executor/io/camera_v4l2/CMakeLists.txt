swath_library(swath_camera_v4l2 LAYER executor SOURCES camera_v4l2.cpp)
swath_test(camera_v4l2_test SOURCES camera_v4l2_test.cpp LINKS swath_camera_v4l2 LABELS unit TIMEOUT 30)
