# The robot's end of `swath flash` (the protocol is formats/flash).
swath_library(swath_route_receiver LAYER executor SOURCES route_receiver.cpp
              LINKS swath_route_store swath_flash_protocol swath_route swath_geo)
swath_test(route_receiver_test SOURCES route_receiver_test.cpp
           LINKS swath_route_receiver swath_route_testing Threads::Threads LABELS unit TIMEOUT 60)
