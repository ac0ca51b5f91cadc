if(TARGET swath_sim_runner)
  swath_executable(swath-sim LAYER sim SOURCES main.cpp
    LINKS swath_sim_runner swath_robot_config swath_dock_marker swath_route CLI11::CLI11)
endif()
