swath_library(swath_route_store LAYER executor SOURCES route_store.cpp store_lock.cpp LINKS swath_route)
swath_test(route_store_test SOURCES route_store_test.cpp
           LINKS swath_route_store swath_route_testing LABELS unit TIMEOUT 60)
# Kills the real `swath-exec install` at random points; needs the binary.
swath_test(route_store_powercut_test SOURCES route_store_powercut_test.cpp
           LINKS swath_route_store swath_route_testing LABELS slow TIMEOUT 300)
if(TARGET route_store_powercut_test)
  add_dependencies(route_store_powercut_test swath-exec)
endif()
