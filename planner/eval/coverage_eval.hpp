// Coverage efficiency (paper Eq. 3) of an executed trajectory against its route:
//   eta_c = |S(exec) ∩ S(plan) ∩ A| / |S(plan) ∩ A|
// both sweeps at the route's working width, ground swept twice counted once, on the row-span
// raster of planner/metrics (error bound reported with the numbers).
#pragma once

#include <span>

#include "formats/route/route.hpp"
#include "planner/eval/mission_log.hpp"
#include "planner/metrics/sweep.hpp"

namespace swath::eval {

struct CoverageResult {
  double eta_c = 0.0;
  double planned_area_m2 = 0.0;        // |S(plan) ∩ A|
  double executed_area_m2 = 0.0;       // |S(exec) ∩ A|
  double covered_planned_m2 = 0.0;     // |S(exec) ∩ S(plan) ∩ A|
  double error_bound_m2 = 0.0;         // estimated error of the areas above (not yet a strict bound)
  double cell_m = 0.0;
  double executed_length_m = 0.0;      // path length with the tool on
  double excluded_m2 = 0.0;            // planned ground left out as blocked (Blocked below)
};

// Ground a scenario took out of reach (obstacles that were not on the site plan), left out of
// A before anything is measured: convex footprints, each grown by grow_m.
struct Blocked {
  std::span<const Ring> convex;
  double grow_m = 0.0;
};

// The ground a simulated scenario took out of reach, from sim_raw.json's text
// ("blocked_regions": rings of [x, y]; grow them by its "blocked_grow_m"). Throws
// std::invalid_argument on text that is not such JSON.
std::vector<Ring> blocked_regions(std::string_view sim_raw_json);

// A pose gap over `max_gap_s` (an outage of the log) breaks the sweep rather than bridging it.
CoverageResult coverage_efficiency(const Route& route, std::span<const TrajPoint> trajectory,
                                   double cell_m = 0.02, double max_gap_s = 1.0, Blocked blocked = {});

// The three sets behind the numbers, on one grid (for pictures).
struct CoverageSets {
  metrics::SpanSet region;    // A
  metrics::SpanSet plan;      // S(plan) ∩ A
  metrics::SpanSet executed;  // S(exec) ∩ A
  double executed_length_m = 0.0;
  double excluded_m2 = 0.0;   // |S(plan) ∩ A ∩ blocked|, left out of A above
};
CoverageSets coverage_sets(const Route& route, std::span<const TrajPoint> trajectory, double cell_m,
                           double max_gap_s = 1.0, Blocked blocked = {});

// Writes a picture like the paper's Fig. 4 (right): the planned sweep in light grey, the
// executed sweep over it in green, planned ground left unswept in red, obstacles striped, the
// boundary and the true path. Throws std::runtime_error if the file cannot be written.
void write_coverage_png(const std::filesystem::path& file, const Route& route,
                        std::span<const TrajPoint> trajectory, int max_side_px = 2000);

// Position RMSE of `a` against `truth`, each pose matched to the truth sample nearest in time
// (within max_dt_s; unmatched poses are skipped). NaN when nothing matches.
double pose_rmse_m(std::span<const TrajPoint> a, std::span<const TrajPoint> truth, double max_dt_s = 0.06);

// The swath direction the raster rows follow (the longest swath segment's heading).
double dominant_swath_angle_rad(const Route& route);

}  // namespace swath::eval
