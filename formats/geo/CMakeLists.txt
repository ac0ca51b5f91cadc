swath_library(swath_geo LAYER formats SOURCES local_frame.cpp)
swath_test(geo_test SOURCES local_frame_test.cpp LINKS swath_geo LABELS unit)
