// `swath table OUT_DIR...`: the paper's Table 2 rows (Field, Planned, Route, Obstacles,
// Duration, eta_c) from each run's plan.json and sim.json, plus the average speed and the
// time-optimal bound the simulator reports, so the gap to the paper and to physics is visible.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planner/cli/commands.hpp"

namespace swath::cli {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open (run `swath sim SITE -o DIR` first)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

double number(const nlohmann::json& j, const std::string& file, const char* key) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(file + ": key '" + key + "' is missing or not a number");
  return j[key].get<double>();
}

std::string mmss(double s) {
  const long total = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld", total / 60, total % 60);
  return buf;
}

// Mean and sample standard deviation.
std::pair<double, double> mean_sd(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0};
}

struct SiteRuns {
  std::string site;
  double field = 0.0, planned = 0.0, route = 0.0, obstacles = 0.0;
  std::vector<double> duration_s, eta, speed;
  int successes = 0;
};

// One row per site over its runs (several seeds): mean ± standard deviation of duration, eta_c
// and average speed, and how many runs succeeded.
void print_by_site(const std::vector<SiteRuns>& sites) {
  std::fputs("| Site | Field [m²] | Planned [m²] | Route [m] | Obstacles [m²] | runs | Duration [min:s] | "
             "η_c [%] | avg speed [m/s] | success |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
             stdout);
  for (const SiteRuns& r : sites) {
    const auto [d, d_sd] = mean_sd(r.duration_s);
    const auto [e, e_sd] = mean_sd(r.eta);
    const auto [v, v_sd] = mean_sd(r.speed);
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %zu | %s ± %.0f s | %.2f ± %.2f | %.3f ± %.3f | %d/%zu |\n",
                r.site.c_str(), r.field, r.planned, r.route, r.obstacles, r.eta.size(), mmss(d).c_str(), d_sd,
                100.0 * e, 100.0 * e_sd, v, v_sd, r.successes, r.eta.size());
  }
}

}  // namespace

void add_table(CLI::App& app) {
  auto* cmd = app.add_subcommand("table", "Print Table 2 rows from swath sim output folders");
  static std::vector<std::string> dirs;
  static bool markdown = false;
  cmd->add_option("OUT_DIR", dirs, "folders written by `swath sim SITE -o DIR`")->required();
  static bool by_site = false;
  cmd->add_flag("--markdown", markdown, "print a Markdown table");
  cmd->add_flag("--by-site", by_site,
                "one Markdown row per site over its runs (seeds): mean ± standard deviation");
  cmd->callback([] {
    std::vector<SiteRuns> sites;
    const char* head = markdown
        ? "| Site | Field [m²] | Planned [m²] | Route [m] | Obstacles [m²] | Duration [min:s] | η_c [%] | avg speed [m/s] | time-optimal [min:s] | success |\n"
          "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n"
        : "site      field_m2  planned_m2  route_m  obstacles_m2  duration  eta_c_%  speed_mps  time_opt  success\n";
    if (!by_site) std::fputs(head, stdout);
    for (const std::string& d : dirs) {
      const std::string plan_path = d + "/plan.json", sim_path = d + "/sim.json";
      const nlohmann::json plan = read_json(plan_path), sim = read_json(sim_path);
      const std::string site = sim.value("site", plan.value("site", d));
      const double field = number(plan, plan_path, "field_area_m2");
      const double planned = number(plan, plan_path, "planned_area_m2");
      const double route = number(plan, plan_path, "route_length_m");
      const double obstacles = number(plan, plan_path, "obstacle_area_m2");
      const double duration = number(sim, sim_path, "duration_s");
      const double eta = number(sim, sim_path, "eta_c");
      const double optimal = sim.value("time_optimal_s", NAN);
      const bool success = sim.value("mission_success", false);
      const double speed = duration > 0 ? route / duration : 0.0;
      if (by_site) {
        auto it = std::find_if(sites.begin(), sites.end(), [&](const SiteRuns& r) { return r.site == site; });
        if (it == sites.end()) {
          sites.push_back({site, field, planned, route, obstacles, {}, {}, {}, 0});
          it = sites.end() - 1;
        }
        it->duration_s.push_back(duration);
        it->eta.push_back(eta);
        it->speed.push_back(speed);
        it->successes += success ? 1 : 0;
        continue;
      }
      if (markdown) {
        std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %s | %.1f | %.3f | %s | %s |\n", site.c_str(),
                    field, planned, route, obstacles, mmss(duration).c_str(), 100.0 * eta, speed,
                    std::isnan(optimal) ? "-" : mmss(optimal).c_str(), success ? "yes" : "no");
      } else {
        std::printf("%-8s %9.1f %11.1f %8.1f %13.1f %9s %8.1f %10.3f %9s  %s\n", site.c_str(), field,
                    planned, route, obstacles, mmss(duration).c_str(), 100.0 * eta, speed,
                    std::isnan(optimal) ? "-" : mmss(optimal).c_str(), success ? "yes" : "no");
      }
    }
    if (by_site) print_by_site(sites);
  });
}

}  // namespace swath::cli
