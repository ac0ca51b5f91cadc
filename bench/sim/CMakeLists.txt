if(TARGET swath_sim_runner)
  swath_bench(sim_bench SOURCES sim_bench.cpp
    LINKS swath_sim_runner swath_robot_config swath_dock_marker swath_route nlohmann_json::nlohmann_json)
endif()
