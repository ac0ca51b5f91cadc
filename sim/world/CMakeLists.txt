swath_library(swath_sim_world LAYER sim SOURCES world.cpp LINKS swath_sim_scenario)
swath_test(sim_world_test SOURCES world_test.cpp LINKS swath_sim_world LABELS unit)
