swath_library(swath_eval LAYER planner
  SOURCES mission_log.cpp coverage_eval.cpp coverage_picture.cpp batch_smoother.cpp
  LINKS swath_metrics swath_mcap swath_geo cholmod nlohmann_json::nlohmann_json
        opencv_core opencv_imgproc opencv_imgcodecs)
swath_test(eval_test SOURCES eval_test.cpp LINKS swath_eval opencv_imgcodecs LABELS unit TIMEOUT 60)
