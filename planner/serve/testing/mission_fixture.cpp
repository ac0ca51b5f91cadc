// serve_mission_fixture ROUTE OUT.mcap [SKIP_SWATH]: a mission log for the serve tests, written
// with the project's MCAP writer in the topics `swath sim` logs (/truth/pose, /sim/estimate,
// /mission/state), so the page's replay and unswept ground can be checked without running a
// whole simulated mission. The robot drives the route's waypoints at 0.4 m/s (10 Hz samples) with
// the tool as planned, except along swath SKIP_SWATH (default: the first swath), where the tool
// is off, so that swath's ground is planned but not swept; the estimate lies 3 cm east of the
// truth; one safety stop (faults "localization") of 2 s at the start of that swath.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formats/mcap/mcap.hpp"
#include "formats/route/route_codec.hpp"

namespace {

std::string pose(double x, double y, double yaw, bool tool) {
  char buf[160];
  std::snprintf(buf, sizeof buf, R"({"x":%.4f,"y":%.4f,"yaw":%.5f,"tool":%s})", x, y, yaw, tool ? "true" : "false");
  return buf;
}

std::string state(const char* s, const char* faults) {
  return std::string(R"({"state":")") + s + R"(","faults":")" + faults + R"("})";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: serve_mission_fixture ROUTE OUT.mcap [SKIP_SWATH]\n");
    return 2;
  }
  auto route = swath::read_route_file(argv[1]);
  if (!route) {
    std::fprintf(stderr, "serve_mission_fixture: %s\n", route.error().c_str());
    return 1;
  }
  const auto& w = route->route.waypoints;
  std::uint32_t skip = argc > 3 ? static_cast<std::uint32_t>(std::atoi(argv[3])) : 0;
  for (std::size_t i = 0; i < w.size() && skip == 0; ++i) skip = w[i].swath_id;
  swath::mcap::Writer log;
  if (!log.open(argv[2])) {
    std::fprintf(stderr, "serve_mission_fixture: %s: %s\n", argv[2], log.error().c_str());
    return 1;
  }
  const double speed_mps = 0.4, dt_s = 0.1;
  double t = 0.0;
  bool stopped_once = false;
  log.write_json("/mission/state", t, state("navigating", ""));
  for (std::size_t i = 1; i < w.size(); ++i) {
    const bool tool = w[i].tool_on && !(w[i].kind == swath::SegmentKind::swath && w[i].swath_id == skip);
    const double dx = w[i].p.x - w[i - 1].p.x, dy = w[i].p.y - w[i - 1].p.y;
    const double len = std::hypot(dx, dy), yaw = std::atan2(dy, dx);
    if (!stopped_once && w[i].swath_id == skip) {
      stopped_once = true;
      log.write_json("/mission/state", t, state("safety_stop", "localization"));
      for (int k = 0; k < 20; ++k, t += dt_s) log.write_json("/truth/pose", t, pose(w[i - 1].p.x, w[i - 1].p.y, yaw, false));
      log.write_json("/mission/state", t, state("navigating", ""));
    }
    const int steps = std::max(1, static_cast<int>(std::ceil(len / (speed_mps * dt_s))));
    for (int k = 1; k <= steps; ++k, t += dt_s) {
      const double f = static_cast<double>(k) / steps;
      const double x = w[i - 1].p.x + f * dx, y = w[i - 1].p.y + f * dy;
      log.write_json("/truth/pose", t, pose(x, y, yaw, tool));
      log.write_json("/sim/estimate", t, pose(x + 0.03, y, yaw, tool));
    }
  }
  log.write_json("/mission/state", t, state("docked", ""));
  if (!log.close()) {
    std::fprintf(stderr, "serve_mission_fixture: %s: %s\n", argv[2], log.error().c_str());
    return 1;
  }
  return 0;
}
