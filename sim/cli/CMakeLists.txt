if(TARGET swath_sim_runner)
  swath_executable(swath-sim LAYER sim SOURCES main.cpp
    LINKS swath_sim_runner swath_robot_config swath_dock_marker swath_route CLI11::CLI11)
  # --two-process runs swath-exec (and its marker-detector module) from beside this binary.
  if(TARGET swath-exec)
    add_dependencies(swath-sim swath-exec swath_dock_marker_module)
  endif()
endif()
