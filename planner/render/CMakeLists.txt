swath_library(swath_render LAYER planner SOURCES render.cpp
  LINKS PUBLIC swath_geo nlohmann_json::nlohmann_json PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
swath_test(render_test SOURCES render_test.cpp LINKS swath_render opencv_core opencv_imgcodecs
  LABELS planner TIMEOUT 60)
