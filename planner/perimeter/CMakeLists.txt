swath_library(swath_perimeter LAYER planner SOURCES sources.cpp validate.cpp
  LINKS PUBLIC swath_geo PRIVATE nlohmann_json::nlohmann_json)
swath_test(perimeter_sources_test SOURCES sources_test.cpp LINKS swath_perimeter LABELS planner TIMEOUT 60)
