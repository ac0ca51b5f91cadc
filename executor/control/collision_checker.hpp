// Collision checking for the Regulated Pure Pursuit controller, on the costmap the path was
// planned on: the first blocked point along the path (what the robot brakes for) and whether
// the commanded arc, projected ahead, runs into an obstacle. Nothing here allocates or throws.
#pragma once

#include <span>

#include "executor/control/path_handling.hpp"
#include "executor/costmap/costmap.hpp"

namespace swath::nav {

struct PathClearance {
  double free_m = 0.0;   // arc length from the projection to the first blocked point (or the end)
  bool blocked = false;  // a blocked point lies ahead
};

// Samples the path ahead of `at` every costmap cell for the first impassable point. When the
// robot's own cell (at `position`) is impassable, the points of the blocked region it is in
// are skipped: the path leads out of it.
PathClearance clearance_along_path(std::span<const Point2> points, const PathProjection& at,
                                   Point2 position, const Costmap2D& costmap);

// Whether driving (v_mps, w_radps) from `pose`, stepped every costmap cell of arc length up
// to max_distance_m, moves the robot's centre onto an impassable cell; once the robot's own
// cell is already impassable (an obstacle came to it), only a lethal cell counts, so it can
// leave. Turning in place (|v| < 1e-6) sweeps nothing new for a circular robot: false.
bool arc_collides(const Costmap2D& costmap, const Pose2& pose, double v_mps, double w_radps,
                  double max_distance_m);

}  // namespace swath::nav
