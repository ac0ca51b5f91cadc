swath_library(swath_safety LAYER executor SOURCES safety_monitor.cpp)
swath_test(safety_test SOURCES safety_monitor_test.cpp LINKS swath_safety LABELS unit TIMEOUT 30)
