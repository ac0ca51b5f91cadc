swath_library(swath_sim_timing LAYER sim SOURCES time_optimal.cpp LINKS swath_geo)
swath_test(sim_time_optimal_test SOURCES time_optimal_test.cpp LINKS swath_sim_timing LABELS unit)
