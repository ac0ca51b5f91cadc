// What the page draws of one site, in the site's local ENU metres (x east, y north; the page's
// map uses these directly, so its scale bar and coordinates are metres): the prepared geometry
// (boundary with edge kinds, obstacles as editable sources, clusters, admissible region, dock,
// staging), the control points with residuals and outliers, the plan image placed by the
// georeferencing fit, and the planned route by segment kind. Everything comes from the same
// code `swath prepare` runs, so a site the CLI refuses is refused here with its message.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/prepare/prepare.hpp"

namespace swath::serve {

// The plan image and control points a site shows: [obstacles] map_image + control_points, or,
// once its obstacles were edited into GeoJSON, the `swath_plan_image` member that file keeps.
struct PlanImageSource {
  std::filesystem::path image;
  std::filesystem::path control_points;
};
std::optional<PlanImageSource> plan_image_source(const SiteConfig& site);

// The editable sources of the obstacles: the GeoJSON file's polygons (with their `kind`,
// obstacle or no_go) when the site has one, else the prepared obstacles. Local metres.
nlohmann::json editable_obstacles(const PreparedSite& prepared);

// The model the page draws and edits; `hash` is folder_hash of the site folder it came from.
nlohmann::json site_model(const PreparedSite& prepared, const std::string& hash);

// Control points with their residuals against the fit (the fit prepare runs), as JSON.
nlohmann::json control_points(const PreparedSite& prepared, const PlanImageSource& src);

// The plan image resampled onto the local frame, north up, as PNG bytes, and where it lies:
// bounds [[min_y, min_x], [max_y, max_x]] in metres.
struct PlacedImage {
  std::string png;
  nlohmann::json bounds;
};
PlacedImage placed_plan_image(const PreparedSite& prepared, const PlanImageSource& src, int max_side_px = 2048);

// The planned route of OUT/route.swr as runs of equal segment kind: {segments: [{kind, tool_on,
// needs_routing, points}], length_m}. Null when there is no route.
nlohmann::json route_layer(const std::filesystem::path& route_file);

}  // namespace swath::serve
