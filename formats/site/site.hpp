// site.toml: what a site crew's survey folder holds and how to read it. Parsed with
// toml++; every error names the file, the key and the problem. Keys: formats/README.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "formats/geo/result.hpp"
#include "formats/route/route.hpp"

namespace swath {

// How a survey file's coordinates are to be read.
enum class SiteCrs : std::uint8_t {
  wgs84,  // latitude/longitude (GeoJSON: lon, lat), degrees
  local,  // metres in the site's local ENU plane around [origin]
};
const char* to_string(SiteCrs crs);

// [dock] lat/lon/heading_deg given inline instead of a CSV file.
struct DockFix {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double heading_deg = 0.0;  // true heading the dock faces, clockwise from north
};

struct SiteConfig {
  std::filesystem::path dir;   // the folder holding site.toml; file paths below are absolute
  std::string name;
  std::string description;
  RobotParams robot;           // [robot], defaults = the paper's platform
  // [robot] GNSS antenna placement in the robot frame (x forward of the reference point).
  double gnss_master_x_m = -0.30;
  double gnss_slave_x_m = 0.30;
  double gnss_height_m = 0.45;
  // [perimeter]: exactly one source
  std::optional<std::filesystem::path> perimeter_nmea;
  std::optional<std::filesystem::path> perimeter_waypoints;  // id,lat,lon CSV
  std::optional<std::filesystem::path> perimeter_geojson;    // Polygon / MultiPolygon
  std::optional<std::filesystem::path> perimeter_gml;        // gml:Polygon (Fields2Cover parcels)
  SiteCrs perimeter_crs = SiteCrs::wgs84;                    // never local for nmea
  // [origin]: optional; required when any source is local
  std::optional<GeoPoint> origin;
  // [obstacles]: optional; either an image with control points, or GeoJSON
  std::optional<std::filesystem::path> obstacle_map_image;
  std::optional<std::filesystem::path> obstacle_control_points;
  std::optional<std::filesystem::path> obstacle_geojson;
  SiteCrs obstacles_crs = SiteCrs::wgs84;                    // applies to geojson
  // [dock]: exactly one of csv or inline
  std::optional<std::filesystem::path> dock_csv;
  std::optional<DockFix> dock_fix;
};

// Reads SITE_DIR/site.toml (or the file itself if given one).
Result<SiteConfig> load_site(const std::filesystem::path& dir_or_file);
// Parses TOML text; `origin` names the source in error messages, `dir` resolves relative paths.
// Referenced files must exist.
Result<SiteConfig> parse_site(std::string_view toml_text, const std::filesystem::path& dir,
                              const std::string& origin);

}  // namespace swath
