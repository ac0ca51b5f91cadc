#include "planner/serve/mission_view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "formats/mcap/mcap.hpp"
#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"

namespace swath::serve {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json decimated(const std::vector<eval::TrajPoint>& traj, std::size_t max_samples) {
  json out = json::array();
  const std::size_t step = std::max<std::size_t>(1, (traj.size() + max_samples - 1) / std::max<std::size_t>(1, max_samples));
  for (std::size_t i = 0; i < traj.size(); ++i) {
    const bool tool_change = i > 0 && traj[i].tool_on != traj[i - 1].tool_on;
    if (i % step != 0 && !tool_change && i + 1 != traj.size()) continue;
    const auto& p = traj[i];
    out.push_back({std::round(p.t_s * 100) / 100, std::round(p.pose.x_m * 1000) / 1000,
                   std::round(p.pose.y_m * 1000) / 1000, std::round(p.pose.yaw_rad * 1000) / 1000, p.tool_on ? 1 : 0});
  }
  return out;
}

// The true position at time t (the nearest earlier sample).
Point2 position_at(const std::vector<eval::TrajPoint>& traj, double t_s) {
  if (traj.empty()) return {};
  auto it = std::upper_bound(traj.begin(), traj.end(), t_s, [](double t, const eval::TrajPoint& p) { return t < p.t_s; });
  if (it != traj.begin()) --it;
  return it->pose.position();
}

json safety_stops(const fs::path& file, const std::vector<eval::TrajPoint>& where) {
  auto log = mcap::read_file(file, {"/mission/state"});
  if (!log) throw std::runtime_error(file.string() + ": " + log.error());
  json stops = json::array();
  bool stopped = false;
  double t0 = 0;
  std::string faults;
  auto close_stop = [&](double t1) {
    const Point2 p = position_at(where, t0);
    stops.push_back({{"t0_s", t0}, {"t1_s", t1}, {"x", p.x}, {"y", p.y}, {"faults", faults}});
  };
  for (const mcap::Message& m : log->messages) {
    const json j = json::parse(m.data, nullptr, false);
    if (!j.is_object()) continue;
    const bool now = j.value("state", "") == "safety_stop";
    if (now && !stopped) {
      t0 = m.t_s();
      faults = j.value("faults", "");
    }
    if (!now && stopped) close_stop(m.t_s());
    stopped = now;
  }
  if (stopped) close_stop(where.empty() ? t0 : where.back().t_s);
  return stops;
}

}  // namespace

json mission_replay(const fs::path& mcap_file, std::size_t max_samples) {
  const eval::MissionLog log = eval::read_mission_log(mcap_file);
  const std::vector<eval::TrajPoint>& where = log.truth.empty() ? log.estimate : log.truth;
  double t_end = 0.0;
  if (!where.empty()) t_end = where.back().t_s;
  return {{"duration_s", t_end},
          {"truth", decimated(log.truth, max_samples)},
          {"estimate", decimated(log.estimate, max_samples)},
          {"stops", safety_stops(mcap_file, where)}};
}

json unswept_ground(const Route& route, const fs::path& mcap_file, double cell_m) {
  const eval::MissionLog log = eval::read_mission_log(mcap_file);
  const eval::CoverageSets sets = eval::coverage_sets(route, log.truth, cell_m);
  const metrics::RowGrid& g = sets.plan.grid();
  const double c = std::cos(g.angle_rad), s = std::sin(g.angle_rad);
  auto world = [&](double u, double v) { return json::array({c * u - s * v, s * u + c * v}); };
  json polygons = json::array();
  double area_m2 = 0.0;
  struct Open {
    double u0, u1;
    int row0;
  };
  std::vector<Open> open, next;
  auto emit = [&](const Open& o, int row_end) {
    const double v0 = g.v0_m + o.row0 * g.cell_m, v1 = g.v0_m + row_end * g.cell_m;
    polygons.push_back({world(o.u0, v0), world(o.u1, v0), world(o.u1, v1), world(o.u0, v1)});
  };
  for (int r = 0; r <= g.rows; ++r) {
    std::vector<metrics::Span> gaps;
    if (r < g.rows) {
      // plan minus executed within this row
      const auto& ex = sets.executed.row(r);
      for (const metrics::Span& p : sets.plan.row(r)) {
        double u = p.u0;
        for (const metrics::Span& e : ex) {
          if (e.u1 <= u || e.u0 >= p.u1) continue;
          if (e.u0 > u) gaps.push_back({u, e.u0});
          u = std::max(u, e.u1);
        }
        if (u < p.u1) gaps.push_back({u, p.u1});
      }
    }
    next.clear();
    std::vector<bool> used(gaps.size(), false);
    for (const Open& o : open) {
      bool continued = false;
      for (std::size_t k = 0; k < gaps.size() && !continued; ++k) {
        if (!used[k] && std::abs(gaps[k].u0 - o.u0) <= g.cell_m && std::abs(gaps[k].u1 - o.u1) <= g.cell_m) {
          used[k] = continued = true;
          next.push_back(o);
        }
      }
      if (!continued) emit(o, r);
    }
    for (std::size_t k = 0; k < gaps.size(); ++k) {
      area_m2 += (gaps[k].u1 - gaps[k].u0) * g.cell_m;
      if (!used[k] && gaps[k].u1 - gaps[k].u0 >= 1e-6) next.push_back({gaps[k].u0, gaps[k].u1, r});
    }
    open.swap(next);
  }
  return {{"cell_m", g.cell_m}, {"area_m2", area_m2}, {"polygons", polygons}};
}

}  // namespace swath::serve
