// Shared by the mission tests: a small synthetic site and route (so the fault matrix does not
// depend on the planner), running swath-sim as the user would, and reading its outputs.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "formats/route/route_codec.hpp"

namespace swath::mission_test {

namespace fs = std::filesystem;

// A 30 x 16 m field, dock on the west side facing east, five 23 m east-west swaths 0.9 m apart
// with U-turn links, headland passes over both ends, transits from and back to the staging
// pose (the planner's conventions).
inline Route small_route() {
  Route r;
  r.site_name = "mission-test";
  r.origin = {45.0, 9.0, 100.0};
  r.boundary = {{0, 0}, {30, 0}, {30, 16}, {0, 16}};
  r.admissible = {PolygonWithHoles{{{1.5, 1.5}, {28.5, 1.5}, {28.5, 14.5}, {1.5, 14.5}}, {}}};
  r.dock = {2.0, 8.0, 0.0};
  r.staging = {2.7, 8.0, 0.0};
  auto wp = [&](Point2 p, SegmentKind kind, bool tool, std::uint32_t swath_id) {
    Waypoint w;
    w.p = p;
    w.kind = kind;
    w.tool_on = tool;
    w.swath_id = swath_id;
    if (!r.waypoints.empty()) {
      const Point2 d = p - r.waypoints.back().p;
      w.yaw_rad = std::atan2(d.y, d.x);
    }
    r.waypoints.push_back(w);
  };
  wp(r.staging.position(), SegmentKind::transit, false, 0);
  wp({3.5, 5.0}, SegmentKind::transit, false, 0);
  wp({4.0, 2.3}, SegmentKind::transit, false, 0);
  for (int s = 0; s < 5; ++s) {
    const double y = 2.3 + 0.9 * s;
    const bool east = s % 2 == 0;
    if (s > 0) wp({east ? 4.0 : 27.0, y}, SegmentKind::link, true, 0);
    for (int k = 1; k <= 23; ++k) {
      const double x = east ? 4.0 + k : 27.0 - k;
      wp({x, y}, SegmentKind::swath, true, static_cast<std::uint32_t>(s + 1));
    }
  }
  // Headland passes over the swath ends (where the turns are), as the planner adds them.
  for (int k = 1; k <= 4; ++k) wp({27.0, 5.9 - 0.9 * k}, SegmentKind::headland, true, 0);
  for (int k = 1; k <= 23; ++k) wp({27.0 - k, 2.3}, SegmentKind::transit, false, 0);
  for (int k = 1; k <= 4; ++k) wp({4.0, 2.3 + 0.9 * k}, SegmentKind::headland, true, 0);
  wp({5.0, 8.0}, SegmentKind::transit, false, 0);
  wp(r.staging.position(), SegmentKind::transit, false, 0);
  return r;
}

inline fs::path write_small_route(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path p = dir / "route.swr";
  auto bytes = encode_route(small_route());
  if (!bytes) throw std::runtime_error(bytes.error());
  if (auto err = write_route_file(p, *bytes)) throw std::runtime_error(err->message);
  return p;
}

inline int run(const std::vector<std::string>& argv, const fs::path& log_file = {}) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!log_file.empty()) {
      if (std::FILE* f = std::fopen(log_file.c_str(), "w")) {
        dup2(fileno(f), 2);
        dup2(fileno(f), 1);
      }
    }
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The real swath-sim on a route file and a scenario, its output in `dir`, its console in
// dir/swath-sim.log; returns its exit status.
inline int run_sim(const fs::path& route_path, const fs::path& scenario, const fs::path& dir) {
  return run({std::string(SWATH_BIN_DIR) + "/swath-sim", route_path.string(), "--scenario", scenario.string(), "-o",
              dir.string()},
             dir / "swath-sim.log");
}

inline nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error(p.string() + ": missing");
  return nlohmann::json::parse(in);
}

inline fs::path work_dir(const std::string& name) {
  const fs::path d = fs::path(SWATH_BIN_DIR) / ".." / "mission_test" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace swath::mission_test
