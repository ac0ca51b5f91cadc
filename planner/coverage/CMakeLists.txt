swath_library(swath_coverage LAYER planner
  SOURCES region_index.cpp resample.cpp swaths.cpp raster.cpp order.cpp coverage.cpp
  LINKS opencv_core opencv_imgproc)
swath_test(coverage_test SOURCES coverage_test.cpp resample_test.cpp
  LINKS swath_coverage swath_metrics LABELS unit TIMEOUT 120)
