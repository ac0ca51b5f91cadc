#include "planner/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace swath::render {
namespace {

struct Rgb {
  int r, g, b;
};

// One palette for SVG and PNG so both pictures read the same.
constexpr Rgb kAdmissible{200, 235, 200};
constexpr Rgb kBoundary{20, 20, 20};
constexpr Rgb kObstacle{150, 60, 40};
constexpr Rgb kCluster{230, 140, 30};
constexpr Rgb kDock{30, 90, 200};
constexpr Rgb kStaging{140, 60, 200};

Rgb kind_colour(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::swath: return {40, 110, 220};
    case SegmentKind::link: return {230, 70, 160};
    case SegmentKind::headland: return {0, 150, 140};
    case SegmentKind::transit: return {120, 120, 120};
  }
  return {0, 0, 0};
}

// Local names: the route library's to_string lives in swath_route, which render need not link.
const char* kind_name(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::swath: return "swath";
    case SegmentKind::link: return "link";
    case SegmentKind::headland: return "headland";
    case SegmentKind::transit: return "transit";
  }
  return "?";
}

std::string hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

cv::Scalar bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

// A round scale-bar length (1, 2 or 5 times a power of ten) near a fifth of the width.
double nice_length_m(double width_m) {
  const double target = std::max(width_m / 5.0, 1e-3);
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

std::string fmt_length(double m) {
  char buf[32];
  if (m >= 1000.0) {
    std::snprintf(buf, sizeof buf, "%g km", m / 1000.0);
  } else {
    std::snprintf(buf, sizeof buf, "%g m", m);
  }
  return buf;
}

// Maps local metres to picture pixels (y down), keeping the aspect ratio.
struct View {
  double min_x, max_y, scale_px_per_m, margin_px;
  double px(Point2 p) const { return margin_px + (p.x - min_x) * scale_px_per_m; }
  double py(Point2 p) const { return margin_px + (max_y - p.y) * scale_px_per_m; }
};

}  // namespace

void Scene::add_obstacles(const std::vector<Ring>& obstacles) {
  obstacles_.insert(obstacles_.end(), obstacles.begin(), obstacles.end());
}
void Scene::add_clusters(const std::vector<Ring>& clusters) {
  clusters_.insert(clusters_.end(), clusters.begin(), clusters.end());
}
void Scene::add_admissible(const std::vector<PolygonWithHoles>& admissible) {
  admissible_.insert(admissible_.end(), admissible.begin(), admissible.end());
}
void Scene::add_polyline(const std::vector<Point2>& points, SegmentKind kind) {
  if (points.size() >= 2) polylines_.push_back({points, kind});
}
void Scene::add_route(const std::vector<Waypoint>& waypoints) {
  std::size_t i = 0;
  while (i + 1 < waypoints.size()) {
    // A run of kind k starts at the waypoint before the first one of kind k, so runs join up.
    const SegmentKind kind = waypoints[i + 1].kind;
    std::vector<Point2> run{waypoints[i].p};
    while (i + 1 < waypoints.size() && waypoints[i + 1].kind == kind) {
      run.push_back(waypoints[++i].p);
    }
    add_polyline(run, kind);
  }
}
void Scene::set_dock(const Pose2& dock, const Pose2& staging) {
  has_dock_ = true;
  dock_ = dock;
  staging_ = staging;
}

Scene::Bounds Scene::bounds() const {
  Bounds b{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
           std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
  auto take = [&b](Point2 p) {
    b.min_x = std::min(b.min_x, p.x);
    b.min_y = std::min(b.min_y, p.y);
    b.max_x = std::max(b.max_x, p.x);
    b.max_y = std::max(b.max_y, p.y);
  };
  for (const Point2& p : boundary_) take(p);
  for (const auto& r : obstacles_) for (const Point2& p : r) take(p);
  for (const auto& r : clusters_) for (const Point2& p : r) take(p);
  for (const auto& a : admissible_) for (const Point2& p : a.outer) take(p);
  for (const auto& l : polylines_) for (const Point2& p : l.points) take(p);
  if (has_dock_) {
    take(dock_.position());
    take(staging_.position());
  }
  if (b.min_x > b.max_x) throw std::invalid_argument("render: the scene is empty");
  // A degenerate extent (a single point) still gets a 1 m frame.
  if (b.max_x - b.min_x < 1.0) b.max_x = b.min_x + 1.0;
  if (b.max_y - b.min_y < 1.0) b.max_y = b.min_y + 1.0;
  return b;
}

namespace {

std::string svg_ring_path(const Ring& ring, const View& v) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    s << (i == 0 ? "M" : "L") << v.px(ring[i]) << ',' << v.py(ring[i]) << ' ';
  }
  s << "Z ";
  return s.str();
}

void svg_pose(std::ostringstream& s, const Pose2& pose, const View& v, Rgb c, double len_m) {
  const Point2 p = pose.position();
  const Point2 tip{p.x + len_m * std::cos(pose.yaw_rad), p.y + len_m * std::sin(pose.yaw_rad)};
  s << "<circle cx='" << v.px(p) << "' cy='" << v.py(p) << "' r='4' fill='" << hex(c) << "'/>\n";
  s << "<line x1='" << v.px(p) << "' y1='" << v.py(p) << "' x2='" << v.px(tip) << "' y2='"
    << v.py(tip) << "' stroke='" << hex(c) << "' stroke-width='2'/>\n";
}

}  // namespace

namespace {

// Legend: only the layers present, in drawing order.
template <typename Polylines>
std::vector<std::pair<std::string, Rgb>> legend_entries(const std::vector<PolygonWithHoles>& admissible,
                                                        const Ring& boundary, const std::vector<Ring>& obstacles,
                                                        const std::vector<Ring>& clusters, const Polylines& polylines,
                                                        bool has_dock) {
  std::vector<std::pair<std::string, Rgb>> legend;
  if (!admissible.empty()) legend.emplace_back("admissible", kAdmissible);
  if (!boundary.empty()) legend.emplace_back("boundary", kBoundary);
  if (!obstacles.empty()) legend.emplace_back("obstacle", kObstacle);
  if (!clusters.empty()) legend.emplace_back("cluster", kCluster);
  for (SegmentKind k : {SegmentKind::swath, SegmentKind::link, SegmentKind::headland, SegmentKind::transit}) {
    if (std::any_of(polylines.begin(), polylines.end(), [k](const auto& l) { return l.kind == k; })) {
      legend.emplace_back(kind_name(k), kind_colour(k));
    }
  }
  if (has_dock) {
    legend.emplace_back("dock", kDock);
    legend.emplace_back("staging", kStaging);
  }
  return legend;
}

}  // namespace

std::string Scene::to_svg() const {
  const Bounds b = bounds();
  const double width_m = b.max_x - b.min_x;
  const double height_m = b.max_y - b.min_y;
  const double scale = 1000.0 / std::max(width_m, height_m);
  const View v{b.min_x, b.max_y, scale, 40.0};
  const double w_px = width_m * scale + 2 * v.margin_px;
  const double h_px = height_m * scale + 2 * v.margin_px + 60.0;  // room for the legend
  const double line_px = 1.5;

  std::ostringstream s;
  s.precision(2);
  s << std::fixed;
  s << "<?xml version='1.0' encoding='UTF-8'?>\n"
    << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w_px << "' height='" << h_px
    << "' viewBox='0 0 " << w_px << ' ' << h_px << "'>\n"
    << "<defs><pattern id='stripes' width='6' height='6' patternUnits='userSpaceOnUse' "
       "patternTransform='rotate(45)'><rect width='6' height='6' fill='#ffffff'/>"
       "<line x1='0' y1='0' x2='0' y2='6' stroke='"
    << hex(kObstacle) << "' stroke-width='3'/></pattern></defs>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n";
  if (!title_.empty()) {
    s << "<text x='" << v.margin_px << "' y='24' font-family='sans-serif' font-size='16'>"
      << title_ << "</text>\n";
  }
  for (const auto& a : admissible_) {
    std::string d = svg_ring_path(a.outer, v);
    for (const auto& h : a.holes) d += svg_ring_path(h, v);
    s << "<path d='" << d << "' fill='" << hex(kAdmissible) << "' fill-rule='evenodd'/>\n";
  }
  if (!boundary_.empty()) {
    s << "<path d='" << svg_ring_path(boundary_, v) << "' fill='none' stroke='" << hex(kBoundary)
      << "' stroke-width='" << 2 * line_px << "'/>\n";
  }
  for (const auto& c : clusters_) {
    s << "<path d='" << svg_ring_path(c, v) << "' fill='none' stroke='" << hex(kCluster)
      << "' stroke-width='" << line_px << "' stroke-dasharray='4,2'/>\n";
  }
  for (const auto& o : obstacles_) {
    s << "<path d='" << svg_ring_path(o, v) << "' fill='url(#stripes)' stroke='"
      << hex(kObstacle) << "' stroke-width='0.8'/>\n";
  }
  for (const auto& l : polylines_) {
    s << "<polyline fill='none' stroke='" << hex(kind_colour(l.kind)) << "' stroke-width='"
      << line_px << "' points='";
    for (const Point2& p : l.points) s << v.px(p) << ',' << v.py(p) << ' ';
    s << "'/>\n";
  }
  if (has_dock_) {
    svg_pose(s, dock_, v, kDock, 1.0);
    svg_pose(s, staging_, v, kStaging, 1.0);
  }
  // Scale bar (bottom left) and north arrow (top right).
  const double bar_m = nice_length_m(width_m);
  const double bar_y = h_px - 50.0;
  s << "<line x1='" << v.margin_px << "' y1='" << bar_y << "' x2='" << v.margin_px + bar_m * scale
    << "' y2='" << bar_y << "' stroke='black' stroke-width='3'/>\n"
    << "<text x='" << v.margin_px << "' y='" << bar_y - 6
    << "' font-family='sans-serif' font-size='12'>" << fmt_length(bar_m) << "</text>\n";
  const double nx = w_px - 25.0;
  s << "<path d='M" << nx << ",10 L" << nx - 7 << ",32 L" << nx + 7
    << ",32 Z' fill='black'/><text x='" << nx - 5
    << "' y='46' font-family='sans-serif' font-size='12'>N</text>\n";
  const auto legend = legend_entries(admissible_, boundary_, obstacles_, clusters_, polylines_, has_dock_);
  double lx = v.margin_px + bar_m * scale + 30.0;
  for (const auto& [name, colour] : legend) {
    s << "<rect x='" << lx << "' y='" << bar_y - 10 << "' width='12' height='12' fill='"
      << hex(colour) << "'/><text x='" << lx + 16 << "' y='" << bar_y
      << "' font-family='sans-serif' font-size='12'>" << name << "</text>\n";
    lx += 24.0 + 7.0 * static_cast<double>(name.size());
  }
  s << "</svg>\n";
  return s.str();
}

void Scene::write_svg(const std::filesystem::path& file) const {
  const std::string svg = to_svg();
  std::ofstream out(file, std::ios::binary);
  out << svg;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

namespace {

std::vector<cv::Point> cv_ring(const Ring& ring, const View& v) {
  std::vector<cv::Point> out;
  out.reserve(ring.size());
  // 3 fractional bits (shift below) keep sub-pixel positions in anti-aliased drawing.
  for (const Point2& p : ring) {
    out.emplace_back(static_cast<int>(std::lround(v.px(p) * 8.0)),
                     static_cast<int>(std::lround(v.py(p) * 8.0)));
  }
  return out;
}

void png_pose(cv::Mat& img, const Pose2& pose, const View& v, Rgb c) {
  const Point2 p = pose.position();
  const Point2 tip{p.x + std::cos(pose.yaw_rad), p.y + std::sin(pose.yaw_rad)};
  const cv::Point a(static_cast<int>(v.px(p)), static_cast<int>(v.py(p)));
  const cv::Point t(static_cast<int>(v.px(tip)), static_cast<int>(v.py(tip)));
  cv::circle(img, a, 5, bgr(c), cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(img, a, t, bgr(c), 2, cv::LINE_AA, 0, 0.3);
}

}  // namespace

void Scene::write_png(const std::filesystem::path& file, int max_side_px) const {
  const Bounds b = bounds();
  const double width_m = b.max_x - b.min_x;
  const double height_m = b.max_y - b.min_y;
  const double margin = 40.0;
  const double scale = (max_side_px - 2 * margin) / std::max(width_m, height_m);
  const View v{b.min_x, b.max_y, scale, margin};
  const int w = static_cast<int>(std::ceil(width_m * scale + 2 * margin));
  const int h = static_cast<int>(std::ceil(height_m * scale + 2 * margin + 40));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  constexpr int kShift = 3;

  for (const auto& a : admissible_) {
    std::vector<std::vector<cv::Point>> rings{cv_ring(a.outer, v)};
    for (const auto& hole : a.holes) rings.push_back(cv_ring(hole, v));
    cv::fillPoly(img, rings, bgr(kAdmissible), cv::LINE_AA, kShift);
  }
  if (!boundary_.empty()) {
    cv::polylines(img, std::vector<std::vector<cv::Point>>{cv_ring(boundary_, v)}, true,
                  bgr(kBoundary), 2, cv::LINE_AA, kShift);
  }
  for (const auto& c : clusters_) {
    cv::polylines(img, std::vector<std::vector<cv::Point>>{cv_ring(c, v)}, true, bgr(kCluster), 1,
                  cv::LINE_AA, kShift);
  }
  if (!obstacles_.empty()) {
    // Stripes: a diagonal hatch copied through the obstacle mask.
    cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
    std::vector<std::vector<cv::Point>> rings;
    for (const auto& o : obstacles_) rings.push_back(cv_ring(o, v));
    cv::fillPoly(mask, rings, cv::Scalar(255), cv::LINE_8, kShift);
    cv::Mat hatch(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    for (int d = -h; d < w; d += 6) {
      cv::line(hatch, {d, h}, {d + h, 0}, bgr(kObstacle), 2);
    }
    hatch.copyTo(img, mask);
    cv::polylines(img, rings, true, bgr(kObstacle), 1, cv::LINE_AA, kShift);
  }
  for (const auto& l : polylines_) {
    cv::polylines(img, std::vector<std::vector<cv::Point>>{cv_ring(l.points, v)}, false,
                  bgr(kind_colour(l.kind)), 1, cv::LINE_AA, kShift);
  }
  if (has_dock_) {
    png_pose(img, dock_, v, kDock);
    png_pose(img, staging_, v, kStaging);
  }
  const double bar_m = nice_length_m(width_m);
  const int bar_y = h - 20;
  cv::line(img, {static_cast<int>(margin), bar_y},
           {static_cast<int>(margin + bar_m * scale), bar_y}, cv::Scalar(0, 0, 0), 3);
  cv::putText(img, fmt_length(bar_m), {static_cast<int>(margin), bar_y - 8},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int lx = static_cast<int>(margin + bar_m * scale) + 30;
  for (const auto& [name, colour] : legend_entries(admissible_, boundary_, obstacles_, clusters_, polylines_, has_dock_)) {
    cv::rectangle(img, cv::Rect(lx, bar_y - 11, 12, 12), bgr(colour), cv::FILLED);
    cv::putText(img, name, {lx + 16, bar_y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    lx += 28 + 9 * static_cast<int>(name.size());
  }
  const int nx = w - 25;
  std::vector<cv::Point> arrow{{nx, 10}, {nx - 7, 32}, {nx + 7, 32}};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{arrow}, cv::Scalar(0, 0, 0), cv::LINE_AA);
  cv::putText(img, "N", {nx - 6, 50}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  if (!title_.empty()) {
    cv::putText(img, title_, {static_cast<int>(margin), 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(file.string(), img)) throw std::runtime_error("cannot write " + file.string());
}

nlohmann::json GeoJsonWriter::position(Point2 p) const {
  const GeoPoint g = frame_.to_geo(p);
  return nlohmann::json::array({std::round(g.lon_deg * 1e9) / 1e9,
                                std::round(g.lat_deg * 1e9) / 1e9});
}

nlohmann::json GeoJsonWriter::ring_coordinates(const Ring& ring, bool ccw) const {
  nlohmann::json coords = nlohmann::json::array();
  if (ring.empty()) return coords;
  Ring r = ring;
  // Orientation in the local ENU plane equals orientation in lon/lat (both right-handed).
  if ((signed_area_m2(r) > 0.0) != ccw) std::reverse(r.begin(), r.end());
  for (const Point2& p : r) coords.push_back(position(p));
  coords.push_back(position(r.front()));
  return coords;
}

void GeoJsonWriter::add_polygon(const Ring& outer, const std::vector<Ring>& holes,
                                nlohmann::json properties) {
  nlohmann::json rings = nlohmann::json::array({ring_coordinates(outer, true)});
  for (const Ring& h : holes) rings.push_back(ring_coordinates(h, false));
  features_.push_back({{"type", "Feature"},
                       {"properties", std::move(properties)},
                       {"geometry", {{"type", "Polygon"}, {"coordinates", std::move(rings)}}}});
}

void GeoJsonWriter::add_linestring(const std::vector<Point2>& points, nlohmann::json properties) {
  nlohmann::json coords = nlohmann::json::array();
  for (const Point2& p : points) coords.push_back(position(p));
  features_.push_back({{"type", "Feature"},
                       {"properties", std::move(properties)},
                       {"geometry", {{"type", "LineString"}, {"coordinates", std::move(coords)}}}});
}

void GeoJsonWriter::add_point(Point2 p, nlohmann::json properties) {
  features_.push_back({{"type", "Feature"},
                       {"properties", std::move(properties)},
                       {"geometry", {{"type", "Point"}, {"coordinates", position(p)}}}});
}

nlohmann::json GeoJsonWriter::to_json() const {
  return {{"type", "FeatureCollection"}, {"features", features_}};
}

void GeoJsonWriter::write(const std::filesystem::path& file) const {
  std::ofstream out(file, std::ios::binary);
  out << to_json().dump() << '\n';
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace swath::render
