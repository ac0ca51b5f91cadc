swath_library(swath_sim_timing LAYER sim SOURCES time_optimal.cpp LINKS swath_geo)
swath_test(sim_time_optimal_test SOURCES time_optimal_test.cpp LINKS swath_sim_timing LABELS unit)

# The lockstep runner needs the composed executor.
if(TARGET swath_executor)
  swath_library(swath_sim_runner LAYER sim SOURCES lockstep.cpp
    LINKS swath_sim_timing swath_sim_sensors swath_sim_vehicle swath_sim_world swath_sim_scenario
          swath_sim_camera swath_executor swath_robot_config swath_firmware_bridge swath_route
          swath_mcap swath_gnss swath_geo nlohmann_json::nlohmann_json)
endif()
