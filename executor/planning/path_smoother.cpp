#include "executor/planning/path_smoother.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

PathSmoother::PathSmoother(int max_points, const PathSmootherParams& params) : params_(params) {
  original_.reserve(static_cast<std::size_t>(max_points));
  scratch_.reserve(static_cast<std::size_t>(max_points));
}

namespace {
// A smoothing move may not take a point nearer to an obstacle than the planner put it: into an
// impassable cell, or into an inflated cell costlier than the point's planned one. The planner
// weighs clearance against length; a smoother that ignores the cost gradient pulls the path
// onto the inscribed zone's rim, where the least tracking error makes the arc ahead collide.
bool refused(const Costmap2D& map, Point2 to, Point2 planned) {
  const std::uint8_t c = map.cost_at(to);
  return impassable(c) || (c != kCostFree && c > map.cost_at(planned));
}
}  // namespace

void PathSmoother::smooth(std::vector<Point2>& path, const Costmap2D& costmap) {
  const std::size_t n = path.size();
  if (n < 3 || n > original_.capacity()) return;
  original_.assign(path.begin(), path.end());

  // Stage 1: curvature-minimising gradient steps (Nav2 simple smoother), in place
  // (Gauss-Seidel order like Nav2), endpoints fixed.
  for (int it = 0; it < params_.max_iterations; ++it) {
    double change = 0.0;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const Point2 y = path[i];
      const Point2 moved = y + params_.w_data * (original_[i] - y) +
                           params_.w_smooth * (path[i + 1] + path[i - 1] - 2.0 * y);
      if (refused(costmap, moved, original_[i]) && !impassable(costmap.cost_at(y))) continue;
      path[i] = moved;
      change += std::abs(moved.x - y.x) + std::abs(moved.y - y.y);
    }
    if (change < params_.tolerance_m) break;
  }

  // Stage 2: Savitzky-Golay, window 7, order 3; points within 3 of an end keep their value.
  static constexpr double kC[7] = {-2.0, 3.0, 6.0, 7.0, 6.0, 3.0, -2.0};
  if (n < 7) return;
  for (int pass = 0; pass < params_.savitzky_golay_passes; ++pass) {
    scratch_.assign(path.begin(), path.end());
    for (std::size_t i = 3; i + 3 < n; ++i) {
      Point2 s{};
      for (int k = 0; k < 7; ++k) s = s + kC[k] * scratch_[i + static_cast<std::size_t>(k) - 3];
      const Point2 filtered = (1.0 / 21.0) * s;
      if (refused(costmap, filtered, original_[i]) && !impassable(costmap.cost_at(path[i]))) continue;
      path[i] = filtered;
    }
  }
}

void resample(std::span<const Point2> in, double spacing_m, std::vector<Point2>& out) {
  out.clear();
  if (in.empty()) return;
  const std::size_t cap = out.capacity();
  out.push_back(in[0]);
  double carry = 0.0;  // arc length since the last emitted point
  for (std::size_t i = 0; i + 1 < in.size(); ++i) {
    const Point2 a = in[i], b = in[i + 1];
    const double len = distance(a, b);
    if (len <= 0.0) continue;
    double s = spacing_m - carry;
    while (s < len) {
      if (out.size() + 1 >= cap) break;
      out.push_back(a + (s / len) * (b - a));
      s += spacing_m;
    }
    carry = len - (s - spacing_m);
  }
  const Point2 last = in.back();
  if (distance(out.back(), last) < 0.3 * spacing_m && out.size() > 1) {
    out.back() = last;  // avoid a tiny last step that would spike the curvature
  } else if (out.size() < cap) {
    out.push_back(last);
  }
}

bool truncate_ahead(std::span<const Point2> in, Point2 from, double length_m, std::vector<Point2>& out) {
  out.clear();
  if (in.empty()) return true;
  // The nearest point on a segment, not just a vertex: vertices of straight legs are sparse.
  std::size_t seg = 0;
  Point2 start = in[0];
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < in.size(); ++i) {
    const Point2 a = in[i], d = in[i + 1] - in[i];
    const double l2 = dot(d, d);
    const double t = l2 > 0.0 ? std::clamp(dot(from - a, d) / l2, 0.0, 1.0) : 0.0;
    const Point2 q = a + t * d;
    const double dist = distance(q, from);
    if (dist < best) {
      best = dist;
      seg = i;
      start = q;
    }
  }
  if (in.size() == 1) {
    out.push_back(in[0]);
    return true;
  }
  const std::size_t cap = out.capacity();
  out.push_back(start);
  double acc = 0.0;
  Point2 prev = start;
  for (std::size_t i = seg + 1; i < in.size(); ++i) {
    const double len = distance(prev, in[i]);
    if (acc + len >= length_m) {
      const double t = len > 0.0 ? (length_m - acc) / len : 0.0;
      if (out.size() < cap) out.push_back(prev + t * (in[i] - prev));
      return i + 1 == in.size() && t >= 1.0;
    }
    if (out.size() >= cap) return false;
    out.push_back(in[i]);
    acc += len;
    prev = in[i];
  }
  return true;
}

}  // namespace swath::nav
