// Two-stage smoothing of a planned path: a curvature-minimising gradient pass (Nav2's simple
// smoother: data term plus second-difference term, a move into a cell the robot centre may not
// occupy is undone) followed by Savitzky-Golay (window 7, order 3, endpoints fixed). Also the
// helpers that prepare a path for the controller: resampling and truncation ahead of the robot.
// Operates in place on caller-owned buffers; no allocation once they have capacity.
#pragma once

#include <span>
#include <vector>

#include "executor/costmap/costmap.hpp"
#include "formats/geo/geometry.hpp"

namespace swath::nav {

struct PathSmootherParams {
  double w_data = 0.2;
  double w_smooth = 0.3;
  int max_iterations = 200;
  double tolerance_m = 1e-6;  // stop when the summed point change per iteration is below
  int savitzky_golay_passes = 2;
};

class PathSmoother {
 public:
  explicit PathSmoother(int max_points, const PathSmootherParams& params = {});
  // Smooths `path` in place; the first and last points never move; no point is moved onto a
  // cell with cost ≥ 253 (or unknown), nor onto an inflated cell costlier than where the
  // planner put it.
  void smooth(std::vector<Point2>& path, const Costmap2D& costmap);

 private:
  PathSmootherParams params_;
  std::vector<Point2> original_;
  std::vector<Point2> scratch_;
};

// Points every `spacing_m` along `in` (first and last kept) into `out` (cleared first),
// at most out.capacity() points.
void resample(std::span<const Point2> in, double spacing_m, std::vector<Point2>& out);

// The part of `in` from the point nearest to `from` up to `length_m` of arc length ahead
// (the end interpolated) into `out`. Returns true if the whole rest of `in` fitted.
bool truncate_ahead(std::span<const Point2> in, Point2 from, double length_m,
                    std::vector<Point2>& out);

}  // namespace swath::nav
