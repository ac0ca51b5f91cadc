swath_library(swath_clustering LAYER planner SOURCES clustering.cpp
  LINKS PUBLIC swath_geo PRIVATE swath_georef opencv_core opencv_imgproc)
swath_test(clustering_test SOURCES clustering_test.cpp LINKS swath_clustering LABELS planner TIMEOUT 60)
