swath_library(swath_control LAYER executor
              SOURCES regulated_pure_pursuit.cpp path_handling.cpp regulation.cpp rotate_to_heading.cpp
                      collision_checker.cpp
              LINKS swath_costmap)
swath_test(regulated_pure_pursuit_test SOURCES regulated_pure_pursuit_test.cpp
           LINKS swath_control LABELS unit TIMEOUT 60)
swath_test(rpp_path_handling_test SOURCES path_handling_test.cpp LINKS swath_control LABELS unit TIMEOUT 60)
swath_test(rpp_regulation_test SOURCES regulation_test.cpp LINKS swath_control LABELS unit TIMEOUT 60)
swath_test(rpp_rotate_to_heading_test SOURCES rotate_to_heading_test.cpp LINKS swath_control LABELS unit TIMEOUT 60)
swath_test(rpp_collision_checker_test SOURCES collision_checker_test.cpp LINKS swath_control LABELS unit TIMEOUT 60)
