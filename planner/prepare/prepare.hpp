// Site preparation (paper Sect. 4.1 and the clustering of Sect. 4.2): a site folder's survey
// in, the geometry coverage planning works on out. Composes perimeter -> georef -> region ->
// clustering; every stage validates its input and throws std::runtime_error /
// std::invalid_argument with a message naming the file, key, vertex, epoch or point.
//
// Conventions:
// - Site origin (the local ENU frame): `[origin] lat lon alt_m` from site.toml when given
//   (required for perimeter sources in local metres); otherwise the first boundary vertex as
//   read from the source (first waypoint / first GeoJSON/GML vertex / first RTK-fixed epoch's
//   reference point), at that point's height (0 m when the source has none).
// - Dock: contact-plate centre, yaw = the dock's facing (ENU). Staging: 0.7 m in front of the
//   dock along its facing, robot yaw = the dock's facing (the robot reverses onto the plate,
//   rear camera towards the marker on the dock's back wall).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/geo/geometry.hpp"
#include "formats/geo/local_frame.hpp"
#include "formats/site/site.hpp"

namespace swath {

struct PrepareOptions {
  // Driving direction for layout-aware clustering (ENU yaw, rad). NaN: the direction of the
  // boundary's minimum-area bounding rectangle's longer side, the usual swath direction.
  double driving_yaw_rad = std::numeric_limits<double>::quiet_NaN();
  bool cluster = true;             // layout-aware clustering on/off
  double staging_distance_m = 0.7;
};

struct PerimeterReport {
  std::size_t epochs_read = 0;   // NMEA: GGA epochs in the log; other sources: vertices read
  std::size_t epochs_used = 0;   // NMEA: RTK-fixed epochs kept; other sources: vertices kept
  std::size_t vertices = 0;      // vertices of the final boundary
  double closure_gap_m = 0.0;    // NMEA: gap between the first and last kept point
  std::string source;            // "nmea", "waypoints", "geojson", "gml"
};

struct GeorefReport {
  bool present = false;          // false when obstacles come from GeoJSON or are absent
  double scale_m_per_px = 0.0;
  double rotation_deg = 0.0;     // rotation of (u, -v) onto (east, north), counter-clockwise
  double rms_residual_m = 0.0;   // over inliers
  std::vector<std::string> inliers;
  std::vector<std::string> outliers;
  std::vector<std::pair<std::string, double>> residuals_m;  // every point, by id
};

struct PrepareReport {
  PerimeterReport perimeter;
  GeorefReport georef;
  double field_area_m2 = 0.0;
  double obstacle_area_m2 = 0.0;     // mapped obstacles clipped to the boundary, unbuffered
  double admissible_area_m2 = 0.0;
  // Ground the clusters take beyond the obstacles they replace (the merged gaps plus the
  // clusters' conservative raster margin of about 2 cells): area(U clusters) - area(U obstacles).
  double absorbed_area_m2 = 0.0;
  double cluster_cell_m = 0.0;       // clustering raster cell
  double cluster_kernel_across_m = 0.0;
  double cluster_kernel_along_m = 0.0;
  double driving_yaw_rad = 0.0;
  std::size_t obstacles_mapped = 0;  // before clipping
  std::size_t clusters_merged = 0;   // clusters made of two or more obstacles
  std::size_t components = 0;        // connected components of A
  std::vector<std::string> warnings;
};

struct PreparedSite {
  SiteConfig site;
  GeoPoint origin;
  Ring boundary;                            // B, counter-clockwise, local ENU metres
  // Kind of each edge of B (edge i: boundary[i] to boundary[i + 1]): site.toml's [perimeter]
  // edges and [[perimeter.edge]] rules over the source's default.
  std::vector<EdgeKind> boundary_edges;
  std::vector<Ring> obstacles;              // mapped, inside B (clipped), true geometry
  std::vector<Ring> clusters;               // layout-aware merged obstacles (replace obstacles)
  // A = int(B) \ U(cluster (+) delta) \ U(hard edge (+) hard_edge_clearance_m)
  std::vector<PolygonWithHoles> admissible;
  Pose2 dock;
  Pose2 staging;
  PrepareReport report;
};

// How far the reference point keeps from a hard boundary edge: the safety margin delta, the
// same as from a mapped obstacle. delta is measured from the robot's centre and is at least the
// footprint radius (site validation), so the whole footprint plus delta - rho stays inside.
double hard_edge_clearance_m(const RobotParams& robot);

// The kind of each edge of `boundary` (local ENU, the frame of `frame`): the rules in file order
// over default_edge_kind. A rule that names no edge is an error naming the file, its key and
// its values.
std::vector<EdgeKind> resolve_edge_kinds(const SiteConfig& site, const Ring& boundary, const LocalFrame& frame);

PreparedSite prepare_site(const SiteConfig& site, const PrepareOptions& options = {});
// The prepare.json document (ARCHITECTURE.md keys plus clusters, absorbed_area_m2,
// components, warnings, ...).
nlohmann::json prepare_report(const PreparedSite& site);
// OUT/prepare.json, OUT/site.geojson (kinds boundary, obstacle, cluster, admissible, dock,
// staging), OUT/prepare.png. Creates out_dir.
void write_prepare_outputs(const PreparedSite& site, const std::filesystem::path& out_dir);

}  // namespace swath
