// Raster helpers of the coverage planner: headland pass loops (a contour of the distance
// transform of A, OpenCV inside the .cpp only) and a grid router that measures and finds
// shortest paths through A (8-connected Dijkstra, then string-pulled with exact segment
// checks, so the result is a feasible path in A no longer than the grid path).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "formats/geo/geometry.hpp"
#include "planner/coverage/region_index.hpp"

namespace swath::coverage {

struct Loop {
  Ring ring;       // closed implicitly, counter-clockwise
  bool around_hole = false;
};

// Closed curves at distance offset_m inside A (around the outer boundary and around every
// hole), traced on a raster of cell_m and simplified within cell_m; loops shorter than
// min_length_m are dropped.
std::vector<Loop> offset_loops(const std::vector<PolygonWithHoles>& region, double offset_m,
                               double cell_m, double min_length_m = 2.0);

class GridRouter {
 public:
  GridRouter(const RegionIndex& index, double cell_m);
  // Length of a feasible near-shortest path a -> b in A: the straight distance when the segment
  // stays in A; nullopt when no path exists on the grid.
  std::optional<double> cost(Point2 a, Point2 b) const;
  std::optional<std::vector<Point2>> path(Point2 a, Point2 b) const;
  double cell_m() const { return cell_m_; }

 private:
  int cell_of(Point2 p) const;  // nearest free cell within 2 cells, -1 if none
  Point2 centre(int c) const;
  const RegionIndex& index_;
  double cell_m_;
  Point2 origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> free_;
  mutable std::vector<float> dist_;
  mutable std::vector<int> parent_;
};

}  // namespace swath::coverage
