swath_library(swath_route LAYER formats SOURCES route.cpp crc32c.cpp route_codec.cpp
              LINKS swath_geo sodium)
# Deterministic sample routes for tests and benchmarks of any folder.
swath_library(swath_route_testing LAYER formats SOURCES route_test_util.cpp LINKS swath_route)
swath_test(route_codec_test SOURCES crc32c_test.cpp route_codec_test.cpp
           LINKS swath_route swath_route_testing sodium LABELS unit TIMEOUT 60)
swath_fuzz(route_fuzz SOURCES route_fuzz.cpp LINKS swath_route)
