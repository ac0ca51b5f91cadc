#include "executor/costmap/costmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swath::nav {

std::uint8_t inflation_cost(double d_m, const InflationParams& p) {
  if (d_m <= 0.0) return kCostLethal;
  if (d_m <= p.inscribed_radius_m) return kCostInscribed;
  if (d_m > p.inflation_radius_m) return kCostFree;
  // Truncation as in Nav2's computeCost, so cost 10 is reached where Nav2 reaches it.
  const double c = kCostMaxNonObstacle * std::exp(-p.cost_scaling_k * (d_m - p.inscribed_radius_m));
  return static_cast<std::uint8_t>(c);
}

double distance_from_cost(std::uint8_t cost, const InflationParams& p) {
  if (cost == kCostFree) return std::numeric_limits<double>::infinity();
  if (cost >= kCostInscribed) return p.inscribed_radius_m;
  return p.inscribed_radius_m - std::log(static_cast<double>(cost) / kCostMaxNonObstacle) / p.cost_scaling_k;
}

Costmap2D::Costmap2D(int width, int height, double resolution_m, Point2 origin, std::uint8_t fill)
    : width_(width), height_(height), resolution_m_(resolution_m), origin_(origin),
      cells_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill) {}

Cell Costmap2D::world_to_cell(Point2 p) const {
  return {static_cast<int>(std::floor((p.x - origin_.x) / resolution_m_)),
          static_cast<int>(std::floor((p.y - origin_.y) / resolution_m_))};
}

Point2 Costmap2D::cell_centre(Cell c) const {
  return {origin_.x + (c.x + 0.5) * resolution_m_, origin_.y + (c.y + 0.5) * resolution_m_};
}

Inflator::Inflator(double resolution_m, const InflationParams& params) : params_(params) {
  // The inscribed zone is stamped even if someone sets the inflation radius below it.
  const double reach_m = std::max(params.inflation_radius_m, params.inscribed_radius_m);
  const int r = static_cast<int>(std::ceil(reach_m / resolution_m));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const std::uint8_t c = inflation_cost(std::hypot(dx, dy) * resolution_m, params);
      if (c > kCostFree && (dx != 0 || dy != 0)) stamp_.push_back({dx, dy, c});
    }
  }
}

void Inflator::inflate(const Costmap2D& obstacles, Costmap2D& out) const {
  const int w = obstacles.width();
  const int h = obstacles.height();
  const auto in = obstacles.data();
  auto dst = out.data();
  std::fill(dst.begin(), dst.end(), kCostFree);
  auto lethal = [&](int x, int y) { return in[static_cast<std::size_t>(y * w + x)] == kCostLethal; };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!lethal(x, y)) continue;
      dst[static_cast<std::size_t>(y * w + x)] = kCostLethal;
      const bool edge = x == 0 || y == 0 || x == w - 1 || y == h - 1 || !lethal(x - 1, y) ||
                        !lethal(x + 1, y) || !lethal(x, y - 1) || !lethal(x, y + 1);
      if (!edge) continue;
      for (const Offset& o : stamp_) {
        const int cx = x + o.dx;
        const int cy = y + o.dy;
        if (cx < 0 || cy < 0 || cx >= w || cy >= h) continue;
        std::uint8_t& d = dst[static_cast<std::size_t>(cy * w + cx)];
        if (o.cost > d && d != kCostLethal) d = o.cost;
      }
    }
  }
}

namespace {

// Even-odd scanline fill of a ring at cell centres: value written where inside.
void fill_ring(Costmap2D& map, const Ring& ring, std::uint8_t value) {
  const std::size_t n = ring.size();
  if (n < 3) return;
  std::vector<double> crossings;  // construction time only
  for (int y = 0; y < map.height(); ++y) {
    const double wy = map.cell_centre({0, y}).y;
    crossings.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 a = ring[i];
      const Point2 b = ring[(i + 1) % n];
      if ((a.y <= wy) != (b.y <= wy)) {
        crossings.push_back(a.x + (wy - a.y) / (b.y - a.y) * (b.x - a.x));
      }
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t j = 0; j + 1 < crossings.size(); j += 2) {
      const int x0 = static_cast<int>(std::ceil((crossings[j] - map.origin().x) / map.resolution_m() - 0.5));
      const int x1 = static_cast<int>(std::floor((crossings[j + 1] - map.origin().x) / map.resolution_m() - 0.5));
      for (int x = std::max(0, x0); x <= std::min(map.width() - 1, x1); ++x) map.set_cost({x, y}, value);
    }
  }
}

}  // namespace

GlobalCostmap::GlobalCostmap(const Route& route, const GlobalCostmapParams& params) : params_(params) {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
  bool first = true;
  for (const Point2& p : route.boundary) {
    if (first) {
      min_x = max_x = p.x;
      min_y = max_y = p.y;
      first = false;
    }
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const double res = params.resolution_m;
  // Origin on a multiple of the resolution, so the local window (also snapped) shares cells.
  const Point2 origin{std::floor((min_x - params.margin_m) / res) * res,
                      std::floor((min_y - params.margin_m) / res) * res};
  const int w = static_cast<int>(std::ceil((max_x + params.margin_m - origin.x) / res)) + 1;
  const int h = static_cast<int>(std::ceil((max_y + params.margin_m - origin.y) / res)) + 1;
  const bool has_boundary = route.boundary.size() >= 3;
  static_ = Costmap2D(w, h, res, origin, has_boundary ? kCostLethal : kCostFree);
  if (has_boundary) fill_ring(static_, route.boundary, kCostFree);
  Costmap2D obstacles(w, h, res, origin, kCostFree);
  for (const Ring& o : route.obstacles) fill_ring(obstacles, o, kCostLethal);
  if (params.inflate_boundary) {
    for (std::size_t i = 0; i < static_.data().size(); ++i) {
      if (static_.data()[i] == kCostLethal) obstacles.data()[i] = kCostLethal;
    }
  }
  Costmap2D inflated(w, h, res, origin, kCostFree);
  Inflator(res, params.inflation).inflate(obstacles, inflated);
  for (std::size_t i = 0; i < static_.data().size(); ++i) {
    static_.data()[i] = std::max(static_.data()[i], inflated.data()[i]);
  }
  master_ = static_;
}

void GlobalCostmap::clear() {
  std::copy(static_.data().begin(), static_.data().end(), master_.data().begin());
}

LocalCostmap::LocalCostmap(const LocalCostmapParams& params)
    : params_(params), inflator_(params.resolution_m, params.inflation) {
  const int n = static_cast<int>(std::lround(params.size_m / params.resolution_m));
  obstacles_ = Costmap2D(n, n, params.resolution_m, {0.0, 0.0}, kCostUnknown);
  master_ = Costmap2D(n, n, params.resolution_m, {0.0, 0.0}, kCostFree);
  scratch_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), kCostUnknown);
}

void LocalCostmap::recentre(Point2 robot) {
  const double res = params_.resolution_m;
  const int n = obstacles_.width();
  const Point2 new_origin{std::floor(robot.x / res - n / 2) * res, std::floor(robot.y / res - n / 2) * res};
  const Point2 old_origin = obstacles_.origin();
  const int sx = static_cast<int>(std::lround((new_origin.x - old_origin.x) / res));
  const int sy = static_cast<int>(std::lround((new_origin.y - old_origin.y) / res));
  if (sx == 0 && sy == 0) return;
  auto cells = obstacles_.data();
  std::fill(scratch_.begin(), scratch_.end(), kCostUnknown);
  for (int y = 0; y < n; ++y) {
    const int oy = y + sy;
    if (oy < 0 || oy >= n) continue;
    for (int x = 0; x < n; ++x) {
      const int ox = x + sx;
      if (ox < 0 || ox >= n) continue;
      scratch_[static_cast<std::size_t>(y * n + x)] = cells[static_cast<std::size_t>(oy * n + ox)];
    }
  }
  std::copy(scratch_.begin(), scratch_.end(), cells.begin());
  obstacles_.set_origin(new_origin);
  master_.set_origin(new_origin);
}

void LocalCostmap::raytrace_clear(Cell a, Cell b, bool clear_end) {
  // Bresenham from a to b; b itself is cleared only for beams without a return.
  int x = a.x, y = a.y;
  const int dx = std::abs(b.x - a.x), dy = -std::abs(b.y - a.y);
  const int stepx = a.x < b.x ? 1 : -1, stepy = a.y < b.y ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    const bool at_end = x == b.x && y == b.y;
    if (at_end && !clear_end) return;
    const Cell c{x, y};
    if (!obstacles_.in_bounds(c)) return;  // the window is convex: the ray has left it
    obstacles_.set_cost(c, kCostFree);
    if (at_end) return;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += stepx;
    }
    if (e2 <= dx) {
      err += dx;
      y += stepy;
    }
  }
}

void LocalCostmap::update(double t_s, const Pose2& robot, std::span<const exec::LidarPoint> points) {
  recentre(robot.position());
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  auto to_world = [&](double bx, double by) {
    return Point2{robot.x_m + c * bx - s * by, robot.y_m + s * bx + c * by};
  };
  const Point2 sensor = to_world(params_.sensor_offset_m.x, params_.sensor_offset_m.y);
  const Cell sensor_cell = obstacles_.world_to_cell(sensor);
  // Clear first, then mark, so a beam through a cell another beam hit does not erase it.
  for (const exec::LidarPoint& p : points) {
    const double rx = p.x_m - params_.sensor_offset_m.x, ry = p.y_m - params_.sensor_offset_m.y;
    const double range = std::hypot(rx, ry);
    if (!(range > 1e-6)) continue;
    const double clear_range = std::min(range, params_.raytrace_max_range_m);
    const double f = clear_range / range;
    const Point2 end = to_world(params_.sensor_offset_m.x + rx * f, params_.sensor_offset_m.y + ry * f);
    raytrace_clear(sensor_cell, obstacles_.world_to_cell(end), !p.hit || clear_range < range);
  }
  for (const exec::LidarPoint& p : points) {
    if (!p.hit || p.z_m < params_.min_obstacle_z_m || p.z_m > params_.max_obstacle_z_m) continue;
    const double range = std::hypot(p.x_m - params_.sensor_offset_m.x, p.y_m - params_.sensor_offset_m.y);
    if (range > params_.obstacle_max_range_m) continue;
    obstacles_.set_cost(obstacles_.world_to_cell(to_world(p.x_m, p.y_m)), kCostLethal);
  }
  inflator_.inflate(obstacles_, master_);
  last_update_s_ = t_s;
}

void LocalCostmap::move_to(const Pose2& robot) {
  const Point2 before = obstacles_.origin();
  recentre(robot.position());
  if (!(obstacles_.origin() == before)) inflator_.inflate(obstacles_, master_);
}

void LocalCostmap::clear() {
  std::fill(obstacles_.data().begin(), obstacles_.data().end(), kCostUnknown);
  std::fill(master_.data().begin(), master_.data().end(), kCostFree);
}

void combine(const Costmap2D& global, const Costmap2D& local, Costmap2D& dst) {
  const double res = dst.resolution_m();
  const auto on_grid = [res](const Costmap2D& m, Point2 o) {
    const double fx = (o.x - m.origin().x) / res, fy = (o.y - m.origin().y) / res;
    return std::abs(m.resolution_m() - res) < 1e-12 && std::abs(fx - std::round(fx)) < 1e-6 &&
           std::abs(fy - std::round(fy)) < 1e-6;
  };
  auto out = dst.data();
  const int w = dst.width();
  if (on_grid(global, dst.origin()) && on_grid(local, dst.origin())) {
    // Same cell lattice (the usual case: every map snaps its origin to the resolution):
    // walk rows by index instead of converting every cell centre.
    const Cell g0 = global.world_to_cell(dst.cell_centre({0, 0}));
    const Cell l0 = local.world_to_cell(dst.cell_centre({0, 0}));
    const auto gd = global.data();
    const auto ld = local.data();
    for (int y = 0; y < dst.height(); ++y) {
      for (int x = 0; x < w; ++x) {
        const Cell gc{g0.x + x, g0.y + y}, lc{l0.x + x, l0.y + y};
        const std::uint8_t g = global.in_bounds(gc) ? gd[static_cast<std::size_t>(global.index(gc))] : kCostUnknown;
        std::uint8_t c = g;
        if (local.in_bounds(lc)) {
          c = std::max(g == kCostUnknown ? kCostLethal : g, ld[static_cast<std::size_t>(local.index(lc))]);
        }
        out[static_cast<std::size_t>(y * w + x)] = c;
      }
    }
    return;
  }
  for (int y = 0; y < dst.height(); ++y) {
    for (int x = 0; x < w; ++x) {
      out[static_cast<std::size_t>(y * w + x)] = combined_cost_at(global, local, dst.cell_centre({x, y}));
    }
  }
}

std::uint8_t combined_cost_at(const Costmap2D& global, const Costmap2D& local, Point2 p) {
  const std::uint8_t g = global.cost_at(p);
  const Cell lc = local.world_to_cell(p);
  if (!local.in_bounds(lc)) return g;
  return std::max(g == kCostUnknown ? kCostLethal : g, local.cost(lc));
}

}  // namespace swath::nav
