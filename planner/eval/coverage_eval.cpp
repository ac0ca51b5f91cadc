#include "planner/eval/coverage_eval.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "planner/metrics/sweep.hpp"

namespace swath::eval {

std::vector<Ring> blocked_regions(std::string_view sim_raw_json) {
  const auto j = nlohmann::json::parse(sim_raw_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument("sim_raw.json is not a JSON object");
  std::vector<Ring> out;
  for (const auto& ring : j.value("blocked_regions", nlohmann::json::array())) {
    Ring r;
    for (const auto& p : ring) r.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
    if (r.size() >= 3) out.push_back(std::move(r));
  }
  return out;
}

double dominant_swath_angle_rad(const Route& route) {
  double best_len = 0.0, angle = 0.0;
  const auto& w = route.waypoints;
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i].kind != SegmentKind::swath) continue;
    const Point2 d = w[i].p - w[i - 1].p;
    if (norm(d) > best_len) {
      best_len = norm(d);
      angle = std::atan2(d.y, d.x);
    }
  }
  return angle;
}

CoverageSets coverage_sets(const Route& route, std::span<const TrajPoint> trajectory, double cell_m,
                           double max_gap_s, Blocked blocked) {
  if (route.admissible.empty())
    throw std::invalid_argument("route has no admissible region: cannot evaluate coverage");
  const double width = route.robot.working_width_m;
  const metrics::RowGrid grid =
      metrics::grid_for(route.admissible, dominant_swath_angle_rad(route), cell_m, width + 1.0);
  CoverageSets out;
  out.region = metrics::rasterize_region(route.admissible, grid);
  const metrics::SpanSet planned_sweep = metrics::sweep_route(route.waypoints, width, grid);
  if (!blocked.convex.empty()) {
    metrics::SpanSet cut(grid);
    for (const Ring& r : blocked.convex) cut.add_grown_convex(r, blocked.grow_m);
    out.excluded_m2 = planned_sweep.intersect(out.region).intersect(cut).area_m2();
    out.region = out.region.subtract(cut);
  }
  out.plan = planned_sweep.intersect(out.region);
  metrics::SweepAccumulator exec(grid, width);
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const TrajPoint& p = trajectory[i];
    if (i > 0) {
      const TrajPoint& q = trajectory[i - 1];
      if (p.t_s - q.t_s > max_gap_s) exec.break_path();
      else if (p.tool_on && q.tool_on) out.executed_length_m += distance(p.pose.position(), q.pose.position());
    }
    exec.add_pose(p.pose, p.tool_on);
  }
  out.executed = exec.sweep().intersect(out.region);
  return out;
}

CoverageResult coverage_efficiency(const Route& route, std::span<const TrajPoint> trajectory,
                                   double cell_m, double max_gap_s, Blocked blocked) {
  const CoverageSets sets = coverage_sets(route, trajectory, cell_m, max_gap_s, blocked);
  const metrics::SpanSet& plan = sets.plan;
  const metrics::SpanSet& executed = sets.executed;
  const metrics::SpanSet both = executed.intersect(plan);
  const double width = route.robot.working_width_m;
  const metrics::RowGrid& grid = plan.grid();
  CoverageResult r;
  r.executed_length_m = sets.executed_length_m;
  r.excluded_m2 = sets.excluded_m2;
  r.cell_m = cell_m;
  r.planned_area_m2 = plan.area_m2();
  r.executed_area_m2 = executed.area_m2();
  r.covered_planned_m2 = both.area_m2();
  r.eta_c = r.planned_area_m2 > 0.0 ? r.covered_planned_m2 / r.planned_area_m2 : 0.0;
  // cell_m times ∂A's length, plus for each planned band segment both sides projected on the row
  // normal and two end caps. metrics/sweep.hpp's bound needs the sides projected on the row axis
  // instead: with rows along the swaths this figure under-counts them, and it does not count the
  // executed sweep's boundary at all, so it is an estimate, not a bound.
  const double angle = grid.angle_rad;
  double band_m = 0.0;
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    if (!route.waypoints[i].tool_on) continue;
    const Point2 d = route.waypoints[i].p - route.waypoints[i - 1].p;
    band_m += 2.0 * std::abs(d.y * std::cos(angle) - d.x * std::sin(angle)) + 2.0 * width;
  }
  r.error_bound_m2 = metrics::error_bound_m2(route.admissible, cell_m) + cell_m * band_m;
  return r;
}

double pose_rmse_m(std::span<const TrajPoint> a, std::span<const TrajPoint> truth, double max_dt_s) {
  double sum = 0.0;
  std::size_t j = 0, n = 0;
  for (const TrajPoint& p : a) {
    if (truth.empty()) break;
    while (j + 1 < truth.size() && std::abs(truth[j + 1].t_s - p.t_s) <= std::abs(truth[j].t_s - p.t_s)) ++j;
    if (std::abs(truth[j].t_s - p.t_s) > max_dt_s) continue;
    const double e = distance(p.pose.position(), truth[j].pose.position());
    sum += e * e;
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : NAN;
}

}  // namespace swath::eval
