swath_library(swath_planning LAYER executor SOURCES grid_planner.cpp path_smoother.cpp
              LINKS swath_costmap)
swath_test(grid_planner_test SOURCES grid_planner_test.cpp LINKS swath_planning LABELS unit TIMEOUT 60)
swath_test(path_smoother_test SOURCES path_smoother_test.cpp LINKS swath_planning LABELS unit TIMEOUT 60)
