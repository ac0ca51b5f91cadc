swath_library(swath_region LAYER planner SOURCES region.cpp LINKS PUBLIC swath_geo PRIVATE CGAL::CGAL)
swath_test(region_test SOURCES region_test.cpp LINKS swath_region LABELS planner TIMEOUT 60)
