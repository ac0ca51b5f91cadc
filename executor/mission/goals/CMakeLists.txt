swath_library(swath_goals LAYER executor SOURCES goal_manager.cpp)
swath_library(swath_navigator LAYER executor SOURCES navigator.cpp
              LINKS swath_goals swath_planning swath_control swath_costmap)
swath_test(goal_manager_test SOURCES goal_manager_test.cpp LINKS swath_goals LABELS unit TIMEOUT 60)
#swath_test(navigator_loop_test SOURCES navigator_loop_test.cpp kinematic_world.cpp
#           LINKS swath_navigator LABELS slow TIMEOUT 900)
