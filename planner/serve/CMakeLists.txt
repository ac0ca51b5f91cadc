# swath serve: the office review page's server. The robot never links this.
swath_library(swath_serve LAYER planner
  SOURCES server.cpp site_folder.cpp site_view.cpp site_edit.cpp diff.cpp mission_view.cpp jobs.cpp
  LINKS PUBLIC swath_geo swath_site swath_prepare nlohmann_json::nlohmann_json
  PRIVATE swath_route swath_mcap swath_eval swath_metrics swath_georef swath_perimeter httplib
          tomlplusplus::tomlplusplus opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_compile_definitions(swath_serve PUBLIC
  SWATH_SERVE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
  SWATH_LEAFLET_DIR="/usr/share/javascript/leaflet")
