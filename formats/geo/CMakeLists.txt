swath_library(swath_geo LAYER formats SOURCES local_frame.cpp text.cpp)
swath_test(geo_test SOURCES local_frame_test.cpp text_test.cpp LINKS swath_geo LABELS unit)
