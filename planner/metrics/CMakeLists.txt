swath_library(swath_metrics LAYER planner SOURCES sweep.cpp)
swath_test(metrics_test SOURCES sweep_test.cpp LINKS swath_metrics LABELS unit TIMEOUT 60)
