// Layout-aware obstacle clustering (paper Sect. 4.2): rasterise the obstacles, close the
// occupancy image with a rectangle wider across the driving direction than along it, take the
// outer contours. Obstacles closer than the rectangle's extent in a direction merge into one
// polygon that replaces them; lone obstacles are kept exactly as mapped.
#pragma once

#include <cstddef>
#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath::clustering {

struct ClusterOptions {
  double driving_yaw_rad = 0.0;  // swath direction, ENU
  double along_m = 1.3;          // rectangle extent along the driving direction
  double across_m = 2.3;         // ... and across it
  double cell_m = 0.03;          // raster cell; coarsened automatically above ~25 M cells
};

// Sizing from the robot (documented choice): along = 2 delta, across = 2 delta + w.
// A gap narrower than 2 delta is closed by the buffers anyway, merging it only removes the
// sliver between them; a corridor across the driving direction narrower than 2 delta + w
// leaves the reference point less than one working width, where no full swath fits and the
// planner would only make fragile transitions.
ClusterOptions options_from_robot(double safety_margin_m, double working_width_m, double driving_yaw_rad);

struct ClusterResult {
  std::vector<Ring> clusters;                      // CCW; merged outlines and untouched singles
  std::vector<std::vector<std::size_t>> members;   // input obstacle indices per cluster
  std::size_t merged = 0;                          // clusters made of two or more obstacles
  // Area the merged outlines add to their members: the absorbed gaps, plus the two-cell margin
  // that makes each outline contain its members (conservative by about two cells).
  double filled_area_m2 = 0.0;
  double cell_m = 0.0;          // raster cell used (area error ~ cell * perimeter)
};

ClusterResult cluster_obstacles(const std::vector<Ring>& obstacles, const ClusterOptions& options);

// Direction of the longer side of the boundary's minimum-area bounding rectangle, in
// (-pi/2, pi/2]: the usual swath direction of a field.
double dominant_direction_rad(const Ring& boundary);

}  // namespace swath::clustering
