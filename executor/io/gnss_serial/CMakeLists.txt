swath_library(swath_gnss_serial LAYER executor SOURCES gnss_serial.cpp)
swath_test(gnss_serial_test SOURCES gnss_serial_test.cpp
  LINKS swath_gnss_serial swath_gnss LABELS unit TIMEOUT 60)
