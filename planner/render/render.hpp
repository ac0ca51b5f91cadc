// Pictures and GeoJSON of planner outputs. A Scene collects layers in local ENU metres and
// writes them as SVG (vector, for reports) or PNG (OpenCV, for quick looks); GeoJsonWriter
// turns local geometry into RFC 7946 features (WGS84 lon/lat) through the site's LocalFrame.
// No OpenCV or CGAL types in this header.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/geo/geometry.hpp"
#include "formats/geo/local_frame.hpp"
#include "formats/route/route.hpp"

namespace swath::render {

// Layers are drawn bottom to top in this order: admissible, boundary, clusters, obstacles,
// polylines (by kind), dock/staging; then scale bar, north arrow (ENU: +y is north) and a
// legend listing only the layers present.
class Scene {
 public:
  void set_title(std::string title) { title_ = std::move(title); }
  void set_boundary(const Ring& boundary) { boundary_ = boundary; }
  void add_obstacles(const std::vector<Ring>& obstacles);        // true geometry, striped
  void add_clusters(const std::vector<Ring>& clusters);          // merged obstacles, outlined
  void add_admissible(const std::vector<PolygonWithHoles>& admissible);
  void add_polyline(const std::vector<Point2>& points, SegmentKind kind);
  // Split a waypoint list into runs of equal kind and add each as a polyline.
  void add_route(const std::vector<Waypoint>& waypoints);
  void set_dock(const Pose2& dock, const Pose2& staging);

  // Throws std::invalid_argument if the scene is empty (nothing to frame).
  std::string to_svg() const;
  void write_svg(const std::filesystem::path& file) const;
  // The longer image side is max_side_px; throws std::runtime_error if the file cannot be written.
  void write_png(const std::filesystem::path& file, int max_side_px = 2000) const;

 private:
  struct Polyline {
    std::vector<Point2> points;
    SegmentKind kind;
  };
  struct Bounds {
    double min_x, min_y, max_x, max_y;
  };
  Bounds bounds() const;

  std::string title_;
  Ring boundary_;
  std::vector<Ring> obstacles_;
  std::vector<Ring> clusters_;
  std::vector<PolygonWithHoles> admissible_;
  std::vector<Polyline> polylines_;
  bool has_dock_ = false;
  Pose2 dock_;
  Pose2 staging_;
};

// Collects features and writes a FeatureCollection. Rings are written closed, outer rings
// counter-clockwise and holes clockwise (RFC 7946 §3.1.6), coordinates [lon, lat] in degrees
// rounded to 1e-9 deg (0.1 mm).
class GeoJsonWriter {
 public:
  explicit GeoJsonWriter(const LocalFrame& frame) : frame_(frame) {}
  void add_polygon(const Ring& outer, const std::vector<Ring>& holes, nlohmann::json properties);
  void add_polygon(const PolygonWithHoles& polygon, nlohmann::json properties) {
    add_polygon(polygon.outer, polygon.holes, std::move(properties));
  }
  void add_linestring(const std::vector<Point2>& points, nlohmann::json properties);
  void add_point(Point2 p, nlohmann::json properties);
  const nlohmann::json& features() const { return features_; }
  nlohmann::json to_json() const;
  void write(const std::filesystem::path& file) const;

 private:
  nlohmann::json ring_coordinates(const Ring& ring, bool ccw) const;
  nlohmann::json position(Point2 p) const;
  LocalFrame frame_;
  nlohmann::json features_ = nlohmann::json::array();
};

}  // namespace swath::render
