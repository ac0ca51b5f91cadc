swath_library(swath_sim_scenario LAYER sim SOURCES scenario.cpp LINKS tomlplusplus::tomlplusplus)
swath_test(sim_scenario_test SOURCES scenario_test.cpp LINKS swath_sim_scenario LABELS unit)
