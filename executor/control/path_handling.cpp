#include "executor/control/path_handling.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

PathProjection project_onto_path(std::span<const Point2> points, Point2 position) {
  PathProjection at;
  at.point = points[0];
  double best_m = 1e300;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Point2 q = closest_point_on_segment(position, points[i], points[i + 1]);
    const double dist_m = distance(q, position);
    if (dist_m < best_m) {
      best_m = dist_m;
      at.segment = i;
      at.point = q;
    }
  }
  at.remaining_m = distance(at.point, points[at.segment + 1]);
  for (std::size_t i = at.segment + 1; i + 1 < points.size(); ++i) {
    at.remaining_m += distance(points[i], points[i + 1]);
  }
  return at;
}

bool path_has_vertex(std::span<const Point2> points, Point2 vertex) {
  return std::any_of(points.begin(), points.end(),
                     [&](Point2 q) { return distance(q, vertex) <= kSameVertexTolerance_m; });
}

namespace {

// The signed heading change at points[i] (0 < i < size − 1), or nothing for a vertex with a
// zero-length segment on either side.
bool heading_change_at(std::span<const Point2> points, std::size_t i, double& turn_rad) {
  const Point2 din = points[i] - points[i - 1], dout = points[i + 1] - points[i];
  if (norm(din) <= 1e-9 || norm(dout) <= 1e-9) return false;
  turn_rad = std::atan2(cross(din, dout), dot(din, dout));
  return true;
}

}  // namespace

CornerAhead find_corner_ahead(std::span<const Point2> points, const PathProjection& at,
                              Point2 turned_vertex, double corner_angle_rad, double reach_m) {
  std::size_t first = 1;  // the first vertex that may be a corner
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    if (distance(points[i], turned_vertex) <= kSameVertexTolerance_m) first = i + 1;
  }
  CornerAhead corner;
  auto is_corner = [&](std::size_t i) {
    return i >= first && heading_change_at(points, i, corner.turn_rad) &&
           std::abs(corner.turn_rad) > corner_angle_rad;
  };
  const std::size_t seg = at.segment;
  if (seg >= 1 && distance(at.point, points[seg]) <= reach_m && is_corner(seg)) {
    corner.vertex = seg;
    corner.distance_m = 0.0;
    return corner;
  }
  double along_m = distance(at.point, points[seg + 1]);
  for (std::size_t i = seg + 1; i + 1 < points.size(); ++i) {
    if (is_corner(i)) {
      corner.vertex = i;
      corner.distance_m = along_m;
      return corner;
    }
    along_m += distance(points[i], points[i + 1]);
  }
  return CornerAhead{};
}

double curve_limited_lookahead(std::span<const Point2> points, const PathProjection& at,
                               double lookahead_m, std::size_t corner_vertex,
                               double max_corner_cut_m, double min_lookahead_m) {
  double along_m = 0.0;
  for (std::size_t i = at.segment + 1;
       i + 1 < points.size() && along_m < lookahead_m && (corner_vertex == 0 || i < corner_vertex); ++i) {
    const Point2 a = points[i - 1], b = points[i], c = points[i + 1];
    // Curvature of the circle through a, b, c: 4·area / (|ab|·|bc|·|ac|).
    const double den = distance(a, b) * distance(b, c) * distance(a, c);
    if (den > 1e-12) {
      const double kappa_1pm = 2.0 * std::abs(cross(b - a, c - a)) / den;
      if (kappa_1pm > 1e-9) lookahead_m = std::min(lookahead_m, std::sqrt(2.0 * max_corner_cut_m / kappa_1pm));
    }
    along_m += distance(b, c);
  }
  return std::max(lookahead_m, min_lookahead_m);
}

Point2 carrot_at(std::span<const Point2> points, const PathProjection& at, const CornerAhead& corner,
                 double lookahead_m) {
  if (corner.vertex != 0 && lookahead_m >= corner.distance_m) {
    const Point2 d = points[corner.vertex] - points[corner.vertex - 1];
    return points[corner.vertex] + ((lookahead_m - corner.distance_m) / norm(d)) * d;
  }
  double remaining_m = lookahead_m;
  Point2 prev = at.point;
  for (std::size_t i = at.segment + 1; i < points.size(); ++i) {
    const double len_m = distance(prev, points[i]);
    if (len_m >= remaining_m && len_m > 0.0) return prev + (remaining_m / len_m) * (points[i] - prev);
    remaining_m -= len_m;
    prev = points[i];
  }
  const Point2 d = points.back() - points[points.size() - 2];
  const double l_m = norm(d);
  return l_m > 0.0 ? points.back() + (remaining_m / l_m) * d : points.back();
}

Point2 to_robot_frame(const Pose2& pose, Point2 point) {
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const Point2 rel = point - pose.position();
  return {c * rel.x + s * rel.y, -s * rel.x + c * rel.y};
}

double pursuit_curvature_1pm(Point2 carrot) {
  const double d2 = carrot.x * carrot.x + carrot.y * carrot.y;
  return d2 > 1e-9 ? 2.0 * carrot.y / d2 : 0.0;
}

}  // namespace swath::nav
