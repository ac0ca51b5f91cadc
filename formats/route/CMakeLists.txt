swath_library(swath_route LAYER formats SOURCES route.cpp crc32c.cpp route_codec.cpp
              LINKS swath_geo sodium)
# Deterministic sample routes for tests and benchmarks of any folder.
swath_library(swath_route_testing LAYER formats SOURCES route_test_util.cpp LINKS swath_route)
swath_test(route_codec_test SOURCES crc32c_test.cpp route_codec_test.cpp
           LINKS swath_route swath_route_testing sodium LABELS unit TIMEOUT 60)
swath_test(route_edges_test SOURCES route_edges_test.cpp
           LINKS swath_route swath_route_testing LABELS unit TIMEOUT 60)
swath_fuzz(route_fuzz SOURCES route_fuzz.cpp LINKS swath_route)
# The command-line contract of `swath inspect`, `swath keygen` and `swath-exec install`.
if(SWATH_BUILD_OFFICE AND NOT SWATH_UNIT_ONLY)
  swath_test(route_cli_test SOURCES route_cli_test.cpp
             LINKS swath_route swath_route_testing nlohmann_json::nlohmann_json
             LABELS slow TIMEOUT 120)
  if(TARGET route_cli_test)
    add_dependencies(route_cli_test swath swath-exec)
  endif()
endif()
