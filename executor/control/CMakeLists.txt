swath_library(swath_control LAYER executor SOURCES regulated_pure_pursuit.cpp LINKS swath_costmap)
swath_test(regulated_pure_pursuit_test SOURCES regulated_pure_pursuit_test.cpp
           LINKS swath_control LABELS unit TIMEOUT 60)
