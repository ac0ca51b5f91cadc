// Swept-area metrics (paper Eq. 2 and 3): the ground a tool of width w covers along a path,
// clipped to the admissible region A, with ground swept twice counted once.
//
// Representation: a row-span raster. The plane is cut into rows of height cell_m in a frame
// rotated by grid.angle_rad (choose the swath direction: a swath then touches only w/cell_m
// rows); in each row the covered set is kept as exact x-intervals sampled on the row's centre
// line. Areas are sums of interval lengths times cell_m.
//
// Error bound: for a set X the computed area differs from |X| by at most
// cell_m * V(X), where V(X) is the total variation of X's row length, bounded by the length of
// X's boundary projected on the row axis (the u direction; <= its perimeter): an edge along a
// row changes the row length by its whole length where it is crossed. For S ∩ A that boundary
// lies in ∂S ∪ ∂A. error_bound_m2() reports cell_m * perimeter for polygons. Tests check
// rectangles, rotated squares, disks and polygons with holes against exact areas.
#pragma once

#include <cstddef>
#include <vector>

#include "formats/geo/geometry.hpp"
#include "formats/route/route.hpp"

namespace swath::metrics {

inline constexpr double kDefaultCellM = 0.02;

// Row r spans v in [v0_m + r*cell_m, v0_m + (r+1)*cell_m) of the rotated frame
// (u, v) = R(-angle_rad) * (x, y); it is sampled at its centre.
struct RowGrid {
  double angle_rad = 0.0;
  double v0_m = 0.0;
  double cell_m = kDefaultCellM;
  int rows = 0;
};

// A grid covering the region (padded by pad_m) in the frame rotated by angle_rad.
RowGrid grid_for(const std::vector<PolygonWithHoles>& region, double angle_rad,
                 double cell_m = kDefaultCellM, double pad_m = 1.0);

struct Span {
  double u0 = 0.0;
  double u1 = 0.0;
};

// A set of points as per-row disjoint sorted spans. Sets combined by intersect() must share
// one grid (throws std::invalid_argument otherwise).
class SpanSet {
 public:
  SpanSet() = default;
  explicit SpanSet(const RowGrid& grid);
  const RowGrid& grid() const { return grid_; }
  // Adds [u0, u1) to row r (rows outside the grid are ignored). Cheap; call normalize() or any
  // query afterwards.
  void add(int row, double u0, double u1);
  // Adds a convex polygon (in world x, y coordinates), and a disk.
  void add_convex(const std::vector<Point2>& convex_world);
  void add_disk(Point2 centre_world, double radius_m);
  void normalize();
  double area_m2() const;
  SpanSet intersect(const SpanSet& other) const;
  SpanSet subtract(const SpanSet& other) const;  // this minus other
  // A convex polygon grown by grow_m (its Minkowski sum with a disk): the polygon, a band
  // outside each edge and a disk at each vertex.
  void add_grown_convex(const std::vector<Point2>& convex_world, double grow_m);
  const std::vector<Span>& row(int r) const { return rows_[static_cast<std::size_t>(r)]; }
  std::size_t span_count() const;

 private:
  void compact_row(std::size_t r);
  RowGrid grid_;
  std::vector<std::vector<Span>> rows_;
  std::vector<std::size_t> clean_size_;  // spans already sorted and merged at the row front
};

// Even-odd rasterisation of polygons with holes (all rings of all polygons).
SpanSet rasterize_region(const std::vector<PolygonWithHoles>& region, const RowGrid& grid);
double error_bound_m2(const std::vector<PolygonWithHoles>& region, double cell_m);

// Accumulates the band a tool of width_m (orthogonal to the heading, centred on the pose)
// sweeps along a pose sequence. A pair of consecutive tool-on poses sweeps the convex hull of
// the two tool segments; a pure rotation sweeps a disk of radius width_m / 2.
class SweepAccumulator {
 public:
  SweepAccumulator(const RowGrid& grid, double width_m);
  void add_pose(const Pose2& pose, bool tool_on);
  // Forget the previous pose (a gap in the trajectory: nothing is swept across it).
  void break_path() { has_last_ = false; }
  SpanSet& sweep() { return set_; }

 private:
  SpanSet set_;
  double half_width_m_;
  bool has_last_ = false;
  Pose2 last_{};
  bool last_on_ = false;
};

// The planned sweep of a route at working width: segment i-1 -> i is swept when waypoint i has
// tool_on and is not flagged needs_routing (the executor drives a different path there);
// heading follows each segment, and a turn at a tool-on vertex sweeps a disk (turn in place).
SpanSet sweep_route(const std::vector<Waypoint>& waypoints, double width_m, const RowGrid& grid);

}  // namespace swath::metrics
