swath_library(swath_lidar_udp LAYER executor SOURCES lidar_udp.cpp)
swath_test(lidar_udp_test SOURCES lidar_udp_test.cpp LINKS swath_lidar_udp LABELS unit TIMEOUT 30)
swath_fuzz(lidar_udp_fuzz SOURCES lidar_udp_fuzz.cpp LINKS swath_lidar_udp)
