// site.toml: what a site crew's survey folder holds and how to read it. Parsed with
// toml++; every error names the file, the key and the problem.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "formats/geo/result.hpp"
#include "formats/route/route.hpp"

namespace swath {

struct SiteConfig {
  std::filesystem::path dir;   // the folder holding site.toml; file paths below are absolute
  std::string name;
  std::string description;
  RobotParams robot;           // [robot], defaults = the paper's platform
  // [perimeter]: exactly one source
  std::optional<std::filesystem::path> perimeter_nmea;
  std::optional<std::filesystem::path> perimeter_waypoints;  // id,lat,lon CSV
  std::optional<std::filesystem::path> perimeter_geojson;    // Polygon / MultiPolygon
  std::optional<std::filesystem::path> perimeter_gml;        // gml:Polygon (Fields2Cover parcels)
  // [obstacles]: optional; either an image with control points, or GeoJSON
  std::optional<std::filesystem::path> obstacle_map_image;
  std::optional<std::filesystem::path> obstacle_control_points;
  std::optional<std::filesystem::path> obstacle_geojson;
  // [dock]
  std::optional<std::filesystem::path> dock_csv;
};

// Reads SITE_DIR/site.toml (or the file itself if given one).
Result<SiteConfig> load_site(const std::filesystem::path& dir_or_file);
// Parses TOML text; `origin` names the source in error messages, `dir` resolves relative paths.
Result<SiteConfig> parse_site(std::string_view toml_text, const std::filesystem::path& dir,
                              const std::string& origin);

}  // namespace swath
