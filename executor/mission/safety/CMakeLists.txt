swath_library(swath_safety LAYER executor SOURCES safety_monitor.cpp hard_edges.cpp LINKS swath_route)
swath_test(safety_test SOURCES safety_monitor_test.cpp hard_edges_test.cpp LINKS swath_safety LABELS unit TIMEOUT 30)
