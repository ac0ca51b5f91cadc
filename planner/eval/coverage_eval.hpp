// Coverage efficiency (paper Eq. 3) of an executed trajectory against its route:
//   eta_c = |S(exec) ∩ S(plan) ∩ A| / |S(plan) ∩ A|
// both sweeps at the route's working width, ground swept twice counted once, on the row-span
// raster of planner/metrics (error bound reported with the numbers).
#pragma once

#include <span>

#include "formats/route/route.hpp"
#include "planner/eval/mission_log.hpp"

namespace swath::eval {

struct CoverageResult {
  double eta_c = 0.0;
  double planned_area_m2 = 0.0;        // |S(plan) ∩ A|
  double executed_area_m2 = 0.0;       // |S(exec) ∩ A|
  double covered_planned_m2 = 0.0;     // |S(exec) ∩ S(plan) ∩ A|
  double error_bound_m2 = 0.0;         // bound on the error of each area above
  double cell_m = 0.0;
  double executed_length_m = 0.0;      // path length with the tool on
};

// A pose gap over `max_gap_s` (an outage of the log) breaks the sweep rather than bridging it.
CoverageResult coverage_efficiency(const Route& route, std::span<const TrajPoint> trajectory,
                                   double cell_m = 0.02, double max_gap_s = 1.0);

// The swath direction the raster rows follow (the longest swath segment's heading).
double dominant_swath_angle_rad(const Route& route);

}  // namespace swath::eval
