swath_library(swath_sim_scenario LAYER sim SOURCES scenario.cpp scenario_draw.cpp LINKS tomlplusplus::tomlplusplus)
swath_test(sim_scenario_test SOURCES scenario_test.cpp LINKS swath_sim_scenario LABELS unit)
swath_test(sim_scenario_draw_test SOURCES scenario_draw_test.cpp LINKS swath_sim_scenario LABELS unit)
# One campaign run's scenario, drawn for `swath campaign` (planner/cli/campaign.cpp).
swath_executable(swath-draw-scenario LAYER sim SOURCES draw_main.cpp
  LINKS swath_sim_scenario swath_route CLI11::CLI11 nlohmann_json::nlohmann_json)
