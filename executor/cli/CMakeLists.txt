# The `swath-exec` robot binary. Libraries are linked as they land.
set(exec_links CLI11::CLI11 swath_geo)
foreach(lib swath_site swath_route swath_route_store swath_gnss swath_mcap swath_executor
            swath_firmware_bridge)
  if(TARGET ${lib})
    list(APPEND exec_links ${lib})
  endif()
endforeach()
swath_executable(swath-exec LAYER executor SOURCES main.cpp install.cpp run.cpp LINKS ${exec_links})
