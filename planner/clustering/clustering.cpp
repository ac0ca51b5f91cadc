#include "planner/clustering/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "planner/georef/georef.hpp"

namespace swath::clustering {
namespace {

Point2 rotate(Point2 p, double c, double s) { return {c * p.x - s * p.y, s * p.x + c * p.y}; }


}  // namespace

ClusterOptions options_from_robot(double safety_margin_m, double working_width_m, double driving_yaw_rad) {
  ClusterOptions o;
  o.driving_yaw_rad = driving_yaw_rad;
  o.along_m = 2 * safety_margin_m;
  o.across_m = 2 * safety_margin_m + working_width_m;
  return o;
}

double dominant_direction_rad(const Ring& boundary) {
  double best_area = std::numeric_limits<double>::max();
  double best_yaw = 0.0;
  const std::size_t n = boundary.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 e = boundary[(i + 1) % n] - boundary[i];
    if (norm(e) < 1e-9) continue;
    const double yaw = std::atan2(e.y, e.x);
    const double c = std::cos(-yaw), s = std::sin(-yaw);
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Point2& p : boundary) {
      const Point2 q = rotate(p, c, s);
      x0 = std::min(x0, q.x);
      x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y);
      y1 = std::max(y1, q.y);
    }
    const double area = (x1 - x0) * (y1 - y0);
    if (area < best_area - 1e-9) {
      best_area = area;
      best_yaw = (x1 - x0) >= (y1 - y0) ? yaw : yaw + M_PI / 2;
    }
  }
  // Directions are unsigned: fold into (-pi/2, pi/2].
  best_yaw = std::remainder(best_yaw, M_PI);
  return best_yaw <= -M_PI / 2 ? best_yaw + M_PI : best_yaw;
}

ClusterResult cluster_obstacles(const std::vector<Ring>& obstacles, const ClusterOptions& opt) {
  ClusterResult out;
  if (opt.along_m < 0 || opt.across_m < 0 || opt.cell_m <= 0) {
    throw std::invalid_argument("cluster_obstacles: negative kernel or cell size");
  }
  if (obstacles.empty()) return out;
  // Work in a frame whose x axis is the driving direction, so the rectangle is axis-aligned.
  const double c = std::cos(-opt.driving_yaw_rad), s = std::sin(-opt.driving_yaw_rad);
  std::vector<Ring> rot(obstacles.size());
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    for (const Point2& p : obstacles[i]) {
      const Point2 q = rotate(p, c, s);
      rot[i].push_back(q);
      x0 = std::min(x0, q.x);
      x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y);
      y1 = std::max(y1, q.y);
    }
  }
  const double pad = std::max(opt.along_m, opt.across_m) + 1.0;
  x0 -= pad; y0 -= pad; x1 += pad; y1 += pad;
  double cell = opt.cell_m;
  while ((x1 - x0) * (y1 - y0) / (cell * cell) > 25e6) cell *= 1.5;
  out.cell_m = cell;
  const int w = static_cast<int>(std::ceil((x1 - x0) / cell));
  const int h = static_cast<int>(std::ceil((y1 - y0) / cell));
  // Raster rows grow with y here (no flip needed: only topology and areas matter).
  auto to_px = [&](Point2 q) { return cv::Point2d((q.x - x0) / cell - 0.5, (q.y - y0) / cell - 0.5); };
  constexpr int kShift = 4;
  cv::Mat occ(h, w, CV_8U, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> polys;
  for (const Ring& r : rot) {
    std::vector<cv::Point> pts;
    for (const Point2& q : r) {
      const cv::Point2d p = to_px(q);
      pts.emplace_back(static_cast<int>(std::lround(p.x * (1 << kShift))),
                       static_cast<int>(std::lround(p.y * (1 << kShift))));
    }
    polys.push_back(std::move(pts));
  }
  for (const auto& p : polys) cv::fillPoly(occ, std::vector<std::vector<cv::Point>>{p}, cv::Scalar(255), cv::LINE_8, kShift);
  const int kx = std::max(1, static_cast<int>(std::lround(opt.along_m / cell)));
  const int ky = std::max(1, static_cast<int>(std::lround(opt.across_m / cell)));
  cv::Mat closed;
  cv::morphologyEx(occ, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {kx, ky}));
  // Two more cells all round keep each merged outline around its members despite
  // rasterisation (a cell is set when its centre is inside: up to 0.71 cell missed) and
  // simplification (up to 0.5 cell); clustering_test checks the containment.
  cv::dilate(closed, closed, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  // Outlines of the closed occupancy (crack outlines, no half-cell shrink) via georef.
  georef::GreyImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = closed.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) img.pixels[static_cast<std::size_t>(y) * w + x] = row[x] ? 0 : 255;
  }
  const auto outlines = georef::extract_obstacles(img, 128, 0.5);
  // Pixel outline -> rotated metres. Outlines have positive shoelace in (u, v), and v = y here,
  // so they are already counter-clockwise.
  std::vector<Ring> outline_m;
  for (const auto& o : outlines) {
    Ring r;
    for (const Point2& p : o.outer) r.push_back({x0 + (p.x + 0.5) * cell, y0 + (p.y + 0.5) * cell});
    outline_m.push_back(std::move(r));
  }
  // Each obstacle belongs to the outline containing its vertex centroid.
  std::vector<std::vector<std::size_t>> members(outline_m.size());
  std::vector<std::size_t> lone;
  for (std::size_t i = 0; i < rot.size(); ++i) {
    Point2 m{0, 0};
    for (const Point2& q : rot[i]) m = m + q;
    m = (1.0 / static_cast<double>(rot[i].size())) * m;
    bool found = false;
    for (std::size_t k = 0; k < outline_m.size() && !found; ++k) {
      if (point_in_ring(outline_m[k], m)) {
        members[k].push_back(i);
        found = true;
      }
    }
    if (!found) lone.push_back(i);  // thinner than a cell: stays as it is
  }
  const double ci = std::cos(opt.driving_yaw_rad), si = std::sin(opt.driving_yaw_rad);
  for (std::size_t k = 0; k < outline_m.size(); ++k) {
    if (members[k].empty()) continue;
    if (members[k].size() == 1) {
      lone.push_back(members[k][0]);
      continue;
    }
    Ring r;
    for (const Point2& p : outline_m[k]) r.push_back(rotate(p, ci, si));
    double member_area = 0;
    for (std::size_t i : members[k]) member_area += std::abs(signed_area_m2(obstacles[i]));
    out.filled_area_m2 += std::max(0.0, signed_area_m2(r) - member_area);
    out.clusters.push_back(std::move(r));
    out.members.push_back(members[k]);
    ++out.merged;
  }
  std::sort(lone.begin(), lone.end());
  for (std::size_t i : lone) {
    const Ring& o = obstacles[i];
    out.clusters.push_back(signed_area_m2(o) > 0 ? o : Ring(o.rbegin(), o.rend()));
    out.members.push_back({i});
  }
  return out;
}

}  // namespace swath::clustering
