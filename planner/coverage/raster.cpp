#include "planner/coverage/raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace swath::coverage {

std::vector<Loop> offset_loops(const std::vector<PolygonWithHoles>& region, double offset_m,
                               double cell_m, double min_length_m) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& p : region) {
    for (Point2 q : p.outer) {
      x0 = std::min(x0, q.x);
      y0 = std::min(y0, q.y);
      x1 = std::max(x1, q.x);
      y1 = std::max(y1, q.y);
    }
  }
  if (!(x0 < x1)) return {};
  x0 -= 3 * cell_m;
  y0 -= 3 * cell_m;
  const int nx = static_cast<int>(std::ceil((x1 - x0) / cell_m)) + 3;
  const int ny = static_cast<int>(std::ceil((y1 - y0) / cell_m)) + 3;
  if (static_cast<double>(nx) * ny > 4.0e7) {
    throw std::invalid_argument("coverage: headland raster too large (" + std::to_string(nx) + " x " +
                                std::to_string(ny) + " cells); raise the headland cell size");
  }
  constexpr int kShift = 8;
  auto px = [&](Point2 q) {
    return cv::Point(static_cast<int>(std::lround(((q.x - x0) / cell_m - 0.5) * (1 << kShift))),
                     static_cast<int>(std::lround(((q.y - y0) / cell_m - 0.5) * (1 << kShift))));
  };
  cv::Mat mask(ny, nx, CV_8U, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> rings;
  for (const auto& p : region) {
    rings.emplace_back();
    for (Point2 q : p.outer) rings.back().push_back(px(q));
    for (const auto& h : p.holes) {
      rings.emplace_back();
      for (Point2 q : h) rings.back().push_back(px(q));
    }
  }
  cv::fillPoly(mask, rings, cv::Scalar(255), cv::LINE_8, kShift);
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // A pixel centre's distance to the region boundary is about (d - 0.5) cells.
  cv::Mat keep = dist >= static_cast<float>(offset_m / cell_m + 0.5);
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(keep, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  std::vector<Loop> loops;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    std::vector<cv::Point> approx;
    cv::approxPolyDP(contours[i], approx, 1.0, true);
    Loop loop;
    loop.around_hole = hierarchy[i][3] >= 0;
    for (const cv::Point& c : approx) loop.ring.push_back({x0 + (c.x + 0.5) * cell_m, y0 + (c.y + 0.5) * cell_m});
    if (loop.ring.size() < 3) continue;
    if (signed_area_m2(loop.ring) < 0.0) std::reverse(loop.ring.begin(), loop.ring.end());
    double len = 0.0;
    for (std::size_t k = 0; k < loop.ring.size(); ++k) len += distance(loop.ring[k], loop.ring[(k + 1) % loop.ring.size()]);
    if (len >= min_length_m) loops.push_back(std::move(loop));
  }
  return loops;
}

GridRouter::GridRouter(const RegionIndex& index, double cell_m) : index_(index), cell_m_(cell_m) {
  const Point2 lo = index.min_corner(), hi = index.max_corner();
  origin_ = {lo.x - cell_m, lo.y - cell_m};
  nx_ = static_cast<int>(std::ceil((hi.x - origin_.x) / cell_m)) + 2;
  ny_ = static_cast<int>(std::ceil((hi.y - origin_.y) / cell_m)) + 2;
  if (static_cast<double>(nx_) * ny_ > 2.0e7) throw std::invalid_argument("coverage: router grid too large");
  free_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  // Scanline fill at cell centres (even-odd over all rings).
  std::vector<std::vector<double>> xs(static_cast<std::size_t>(ny_));
  for (const Edge& e : index.edges()) {
    const double ylo = std::min(e.a.y, e.b.y), yhi = std::max(e.a.y, e.b.y);
    const int r0 = std::max(0, static_cast<int>(std::ceil((ylo - origin_.y) / cell_m - 0.5)));
    const int r1 = std::min(ny_ - 1, static_cast<int>(std::floor((yhi - origin_.y) / cell_m - 0.5)));
    for (int r = r0; r <= r1; ++r) {
      const double yc = origin_.y + (r + 0.5) * cell_m;
      if ((e.a.y <= yc) == (e.b.y <= yc)) continue;
      xs[static_cast<std::size_t>(r)].push_back(e.a.x + (e.b.x - e.a.x) * (yc - e.a.y) / (e.b.y - e.a.y));
    }
  }
  for (int r = 0; r < ny_; ++r) {
    auto& v = xs[static_cast<std::size_t>(r)];
    std::sort(v.begin(), v.end());
    for (std::size_t i = 0; i + 1 < v.size(); i += 2) {
      const int c0 = std::max(0, static_cast<int>(std::ceil((v[i] - origin_.x) / cell_m - 0.5)));
      const int c1 = std::min(nx_ - 1, static_cast<int>(std::floor((v[i + 1] - origin_.x) / cell_m - 0.5)));
      for (int c = c0; c <= c1; ++c) free_[static_cast<std::size_t>(r) * nx_ + c] = 1;
    }
  }
  dist_.assign(free_.size(), std::numeric_limits<float>::infinity());
  parent_.assign(free_.size(), -1);
}

Point2 GridRouter::centre(int c) const {
  return {origin_.x + (c % nx_ + 0.5) * cell_m_, origin_.y + (c / nx_ + 0.5) * cell_m_};
}

int GridRouter::cell_of(Point2 p) const {
  const int cx = static_cast<int>(std::floor((p.x - origin_.x) / cell_m_));
  const int cy = static_cast<int>(std::floor((p.y - origin_.y) / cell_m_));
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
      const int c = y * nx_ + x;
      if (!free_[static_cast<std::size_t>(c)]) continue;
      const double d = distance(centre(c), p);
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
  }
  return best;
}

std::optional<std::vector<Point2>> GridRouter::path(Point2 a, Point2 b) const {
  if (index_.segment_inside(a, b)) return std::vector<Point2>{a, b};
  const int s = cell_of(a), t = cell_of(b);
  if (s < 0 || t < 0) return std::nullopt;
  // A* with the Euclidean heuristic; touched cells are reset afterwards.
  std::vector<int> touched;
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const Point2 goal = centre(t);
  auto h = [&](int c) { return static_cast<float>(distance(centre(c), goal)); };
  dist_[static_cast<std::size_t>(s)] = 0.0f;
  touched.push_back(s);
  open.push({h(s), s});
  const float diag = static_cast<float>(cell_m_ * std::sqrt(2.0)), straight = static_cast<float>(cell_m_);
  bool found = false;
  while (!open.empty()) {
    const auto [f, c] = open.top();
    open.pop();
    if (c == t) {
      found = true;
      break;
    }
    const float dc = dist_[static_cast<std::size_t>(c)];
    if (f - h(c) > dc + 1e-4f) continue;
    const int cx = c % nx_, cy = c / nx_;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
        const int n = y * nx_ + x;
        if (!free_[static_cast<std::size_t>(n)]) continue;
        const float nd = dc + ((dx != 0 && dy != 0) ? diag : straight);
        if (nd < dist_[static_cast<std::size_t>(n)]) {
          if (std::isinf(dist_[static_cast<std::size_t>(n)])) touched.push_back(n);
          dist_[static_cast<std::size_t>(n)] = nd;
          parent_[static_cast<std::size_t>(n)] = c;
          open.push({nd + h(n), n});
        }
      }
    }
  }
  std::vector<Point2> cells;
  if (found) {
    for (int c = t; c >= 0; c = (c == s) ? -1 : parent_[static_cast<std::size_t>(c)]) cells.push_back(centre(c));
    std::reverse(cells.begin(), cells.end());
  }
  for (int c : touched) {
    dist_[static_cast<std::size_t>(c)] = std::numeric_limits<float>::infinity();
    parent_[static_cast<std::size_t>(c)] = -1;
  }
  if (!found) return std::nullopt;
  cells.front() = a;
  cells.back() = b;
  // String pulling: from each kept point jump to the farthest grid point still visible.
  std::vector<Point2> out{a};
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    // Gallop then bisect for the farthest visible grid point (visibility is nearly monotone
    // along a grid path; any miss only makes the path a little longer, never infeasible).
    std::size_t j = i + 1, step = 1;
    while (j + step < cells.size() && index_.segment_inside(cells[i], cells[j + step])) {
      j += step;
      step *= 2;
    }
    for (step /= 2; step >= 1; step /= 2) {
      if (j + step < cells.size() && index_.segment_inside(cells[i], cells[j + step])) j += step;
    }
    out.push_back(cells[j]);
    i = j;
  }
  return out;
}

std::optional<double> GridRouter::cost(Point2 a, Point2 b) const {
  const auto p = path(a, b);
  if (!p) return std::nullopt;
  double len = 0.0;
  for (std::size_t i = 1; i < p->size(); ++i) len += distance((*p)[i - 1], (*p)[i]);
  return len;
}

}  // namespace swath::coverage
