swath_library(swath_docking LAYER executor SOURCES docking_controller.cpp LINKS PUBLIC swath_dock_marker_api swath_safety)
swath_test(docking_controller_test SOURCES docking_controller_test.cpp LINKS swath_docking LABELS unit TIMEOUT 30)
