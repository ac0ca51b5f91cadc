// `swath eval ROUTE LOG`: coverage efficiency (Eq. 3) and the executed sweep of a mission log,
// as JSON on stdout. With ground truth in the log (a simulated mission) eta_c is computed on
// it; without (a real robot's log), or with --smooth, the trajectory is first re-estimated by
// the batch smoother. When truth is present the estimate's and the smoother's errors against it
// are reported too.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "formats/route/route_codec.hpp"
#include "planner/cli/commands.hpp"
#include "planner/eval/batch_smoother.hpp"
#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"

namespace swath::cli {
namespace {

nlohmann::json coverage_json(const eval::CoverageResult& c) {
  return {{"eta_c", c.eta_c},
          {"planned_area_m2", c.planned_area_m2},
          {"executed_area_m2", c.executed_area_m2},
          {"covered_planned_m2", c.covered_planned_m2},
          {"area_error_bound_m2", c.error_bound_m2},
          {"cell_m", c.cell_m},
          {"executed_length_m", c.executed_length_m}};
}

}  // namespace

void add_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Coverage efficiency and executed sweep of a mission log (JSON)");
  static std::string route_path, log_path;
  static bool smooth = false;
  static double track_m = 0.60, master_x_m = -0.30;
  cmd->add_option("ROUTE", route_path, "the route.swr the mission drove")->required();
  cmd->add_option("LOG", log_path, "the mission log (mission.mcap)")->required();
  cmd->add_flag("--smooth", smooth, "re-estimate the trajectory with the batch smoother even if the log has ground truth");
  cmd->add_option("--track-m", track_m, "track width the odometry was computed with")->capture_default_str();
  cmd->add_option("--master-x-m", master_x_m, "GNSS master antenna x in the body frame")->capture_default_str();
  cmd->callback([] {
    auto route = read_route_file(route_path);
    if (!route) throw std::runtime_error(route.error());
    const eval::MissionLog log = eval::read_mission_log(log_path);
    nlohmann::json out;
    out["route"] = route_path;
    out["log"] = log_path;
    const bool have_truth = !log.truth.empty();
    if (have_truth) {
      out["truth"] = coverage_json(eval::coverage_efficiency(route->route, log.truth));
    }
    if (!log.estimate.empty()) {
      out["estimate"] = coverage_json(eval::coverage_efficiency(route->route, log.estimate));
      if (have_truth) out["estimate"]["pose_rmse_m"] = eval::pose_rmse_m(log.estimate, log.truth);
    }
    if (!have_truth || smooth) {
      eval::SmootherOptions o;
      o.track_m = track_m;
      o.master_x_m = master_x_m;
      const eval::SmootherResult s = eval::smooth_trajectory(log, o);
      out["smoothed"] = coverage_json(eval::coverage_efficiency(route->route, s.trajectory));
      out["smoothed"]["distance_scale"] = s.distance_scale;
      out["smoothed"]["rotation_scale"] = s.rotation_scale;
      out["smoothed"]["iterations"] = s.iterations;
      if (have_truth) out["smoothed"]["pose_rmse_m"] = eval::pose_rmse_m(s.trajectory, log.truth);
    }
    // The headline: truth when there is truth, otherwise the smoother's.
    const nlohmann::json& main = have_truth ? out["truth"] : out["smoothed"];
    out["eta_c"] = main["eta_c"];
    out["executed_area_m2"] = main["executed_area_m2"];
    out["trajectory_source"] = have_truth ? "truth" : "smoother";
    std::printf("%s\n", out.dump(2).c_str());
  });
}

}  // namespace swath::cli
