#include "planner/perimeter/validate.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace swath::perimeter {
namespace {

int orient(Point2 a, Point2 b, Point2 c) {
  const double v = cross(b - a, c - a);
  const double scale = std::max({norm(b - a), norm(c - a), 1e-12});
  if (std::abs(v) <= 1e-12 * scale * scale) return 0;
  return v > 0 ? 1 : -1;
}

bool on_segment(Point2 a, Point2 b, Point2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

bool segments_intersect(Point2 a, Point2 b, Point2 c, Point2 d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

void dp(const Ring& r, std::size_t a, std::size_t b, double tol, std::vector<char>& keep) {
  // Ring indices between a and b (exclusive), walking forward modulo n.
  const std::size_t n = r.size();
  double best = -1.0;
  std::size_t best_i = a;
  const Point2 pa = r[a], pb = r[b % n];
  const double len = distance(pa, pb);
  for (std::size_t i = (a + 1) % n; i != b % n; i = (i + 1) % n) {
    const double d = len < 1e-12 ? distance(r[i], pa) : std::abs(cross(pb - pa, r[i] - pa)) / len;
    if (d > best) {
      best = d;
      best_i = i;
    }
  }
  if (best > tol) {
    keep[best_i] = 1;
    dp(r, a, best_i, tol, keep);
    dp(r, best_i, b, tol, keep);
  }
}

}  // namespace

std::pair<long, long> first_self_intersection(const Ring& ring) {
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = ring[i], b = ring[(i + 1) % n];
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbours share a vertex
      const Point2 c = ring[j], d = ring[(j + 1) % n];
      // Cheap bounding-box rejection first: the O(n^2) loop stays fast for thousands.
      if (std::max(a.x, b.x) < std::min(c.x, d.x) || std::max(c.x, d.x) < std::min(a.x, b.x) ||
          std::max(a.y, b.y) < std::min(c.y, d.y) || std::max(c.y, d.y) < std::min(a.y, b.y)) {
        continue;
      }
      if (segments_intersect(a, b, c, d)) return {static_cast<long>(i), static_cast<long>(j)};
    }
  }
  return {-1, -1};
}

std::vector<std::size_t> simplify_ring_indices(const Ring& ring, double tolerance_m) {
  const std::size_t n = ring.size();
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  if (n <= 3) return all;
  std::size_t far = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (distance(ring[i], ring[0]) > distance(ring[far], ring[0])) far = i;
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  dp(ring, 0, far, tolerance_m, keep);
  dp(ring, far, n, tolerance_m, keep);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(i);
  }
  return out;
}

Ring validate_boundary(const Ring& input, const std::vector<std::string>& input_ids,
                       const std::string& what, std::vector<std::string>& warnings,
                       double max_extent_m) {
  auto id_of = [&](std::size_t i) {
    return input_ids.size() == input.size() ? input_ids[i] : std::to_string(i + 1);
  };
  Ring ring;
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < input.size(); ++i) {
    if (!ring.empty() && distance(ring.back(), input[i]) < 1e-3) continue;
    ring.push_back(input[i]);
    ids.push_back(id_of(i));
  }
  while (ring.size() > 1 && distance(ring.front(), ring.back()) < 1e-3) {
    ring.pop_back();
    ids.pop_back();
  }
  if (ring.size() < 3) {
    throw std::runtime_error(what + ": a boundary needs at least 3 distinct vertices, got " +
                             std::to_string(ring.size()));
  }
  double min_x = ring[0].x, max_x = ring[0].x, min_y = ring[0].y, max_y = ring[0].y;
  std::size_t far = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    min_x = std::min(min_x, ring[i].x);
    max_x = std::max(max_x, ring[i].x);
    min_y = std::min(min_y, ring[i].y);
    max_y = std::max(max_y, ring[i].y);
    if (distance(ring[i], ring[0]) > distance(ring[far], ring[0])) far = i;
  }
  if (std::hypot(max_x - min_x, max_y - min_y) > max_extent_m) {
    std::ostringstream m;
    m << what << ": vertex " << ids[far] << " is " << std::lround(distance(ring[far], ring[0]))
      << " m from vertex " << ids[0] << "; a site spans at most " << max_extent_m
      << " m (lat/lon swapped or a wrong vertex?)";
    throw std::runtime_error(m.str());
  }
  const auto [i, j] = first_self_intersection(ring);
  if (i >= 0) {
    const std::size_t n = ring.size();
    throw std::runtime_error(what + ": boundary is self-intersecting: edge " + ids[i] + "-" +
                             ids[(i + 1) % n] + " crosses edge " + ids[j] + "-" +
                             ids[(j + 1) % n]);
  }
  const double area = signed_area_m2(ring);
  if (std::abs(area) < 1e-6) throw std::runtime_error(what + ": boundary has zero area");
  if (area < 0) {
    std::reverse(ring.begin(), ring.end());
    warnings.push_back(what + ": boundary was clockwise; reversed to counter-clockwise");
  }
  return ring;
}

}  // namespace swath::perimeter
