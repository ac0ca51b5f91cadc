swath_library(swath_perimeter LAYER planner SOURCES sources.cpp validate.cpp nmea_perimeter.cpp smoothing.cpp
  LINKS PUBLIC swath_geo PRIVATE swath_gnss cholmod nlohmann_json::nlohmann_json)
swath_test(perimeter_sources_test SOURCES sources_test.cpp LINKS swath_perimeter LABELS planner TIMEOUT 60)
swath_test(nmea_perimeter_test SOURCES nmea_perimeter_test.cpp LINKS swath_perimeter swath_gnss swath_geo
  LABELS planner TIMEOUT 60)
