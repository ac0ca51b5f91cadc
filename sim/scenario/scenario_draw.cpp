#include "sim/scenario/scenario_draw.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <cstdio>
#include <vector>

namespace swath::sim {
namespace {

// splitmix64: a small, fully specified generator, so a seed draws the same scenario with every
// standard library (std::uniform_real_distribution is not specified bit for bit).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }

 private:
  std::uint64_t state_;
};

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

// The fault kinds a campaign draws and their ranges (sim/README.md, "Campaign draws").
enum class Drawn { gnss_float, gnss_outage, gnss_multipath, heading_loss, lidar_dropout, can_frame_loss,
                   can_delay, executor_reboot, estop };
constexpr int kDrawnKinds = 9;

struct FaultDraw {
  std::string toml;
  std::string summary;
};

FaultDraw draw_fault(Rng& rng, double mission_s) {
  const auto kind = static_cast<Drawn>(rng.integer(0, kDrawnKinds - 1));
  const double start_s = rng.uniform(0.0, mission_s);
  auto window = [&](const char* name, double lo_s, double hi_s, const char* value_fmt = nullptr, double value = 0.0) {
    const double length_s = rng.uniform(lo_s, hi_s);
    FaultDraw d;
    d.toml = std::string("[[fault]]\nkind = \"") + name + "\"\n" +
             fmt("start_s = %.1f\nend_s = %.1f\n", start_s, start_s + length_s);
    if (value_fmt != nullptr) d.toml += fmt(value_fmt, value);
    d.summary = std::string(name) + fmt("@%.0fs+%.0fs", start_s, length_s);
    return d;
  };
  switch (kind) {
    case Drawn::gnss_float: return window("gnss_float", 30.0, 300.0);
    case Drawn::gnss_outage: return window("gnss_outage", 5.0, 30.0);
    case Drawn::gnss_multipath: {
      const double jump_m = rng.uniform(0.3, 3.0);
      return window("gnss_multipath", 2.0, 5.0, "value = %.2f\n", jump_m);
    }
    case Drawn::heading_loss: return window("heading_loss", 10.0, 120.0);
    case Drawn::lidar_dropout: return window("lidar_dropout", 1.0, 5.0);
    case Drawn::can_frame_loss: {
      const double p = rng.uniform(0.02, 0.1);
      return window("can_frame_loss", 10.0, 30.0, "value = %.3f\n", p);
    }
    case Drawn::can_delay: {
      const double delay_s = rng.uniform(0.01, 0.1);
      return window("can_delay", 10.0, 60.0, "value = %.3f\n", delay_s);
    }
    case Drawn::executor_reboot: {
      FaultDraw d;
      d.toml = fmt("[[fault]]\nkind = \"executor_reboot\"\nstart_s = %.1f\nend_s = %.1f\n", start_s, start_s);
      d.summary = fmt("executor_reboot@%.0fs", start_s);
      return d;
    }
    case Drawn::estop: {
      const double press_s = rng.uniform(1.0, 5.0);
      const double reset_after_s = rng.uniform(5.0, 30.0);
      FaultDraw d;
      d.toml = fmt("[[fault]]\nkind = \"estop\"\nstart_s = %.1f\nend_s = %.1f\nreset_s = %.1f\n", start_s,
                   start_s + press_s, start_s + press_s + reset_after_s) +
               "reset_via = \"host\"\n";
      d.summary = fmt("estop@%.0fs+%.0fs,reset+%.0fs", start_s, press_s, reset_after_s);
      return d;
    }
  }
  return {};
}

FaultDraw draw_box(Rng& rng) {
  const double at = rng.uniform(0.05, 0.95);
  const double size_m = rng.uniform(0.3, 1.0);
  FaultDraw d;
  d.toml = fmt("[[box]]\nat_route = %.4f\nlength_m = %.2f\nwidth_m = %.2f\nheight_m = 0.8\n", at, size_m, size_m);
  d.summary = fmt("box@%.2f(%.1fm)", at, size_m);
  return d;
}

// The point `fraction` of the way along the polyline and the unit direction of its segment there.
std::pair<Point2, Point2> along_route(const std::vector<Point2>& route, double fraction) {
  double total_m = 0.0;
  for (std::size_t i = 1; i < route.size(); ++i) total_m += std::hypot(route[i].x - route[i - 1].x, route[i].y - route[i - 1].y);
  double left_m = fraction * total_m;
  for (std::size_t i = 1; i < route.size(); ++i) {
    const double dx = route[i].x - route[i - 1].x, dy = route[i].y - route[i - 1].y;
    const double seg_m = std::hypot(dx, dy);
    if (seg_m <= 1e-9) continue;
    if (left_m <= seg_m || i + 1 == route.size()) {
      const double t = std::min(left_m / seg_m, 1.0);
      return {{route[i - 1].x + t * dx, route[i - 1].y + t * dy}, {dx / seg_m, dy / seg_m}};
    }
    left_m -= seg_m;
  }
  return {route.front(), {1.0, 0.0}};
}

// From p along dir until outside the boundary, then a little further (at most 500 m).
Point2 walk_out(const Ring& boundary, Point2 p, Point2 dir) {
  constexpr double kStep_m = 0.25, kBeyond_m = 1.5, kMax_m = 500.0;
  double s_m = 0.0;
  while (s_m < kMax_m && point_in_ring(boundary, {p.x + s_m * dir.x, p.y + s_m * dir.y})) s_m += kStep_m;
  s_m += kBeyond_m;
  return {p.x + s_m * dir.x, p.y + s_m * dir.y};
}

// A walker across the route at right angles at a drawn point, from outside the boundary to
// outside on the other side, in a drawn direction.
FaultDraw draw_pedestrian(Rng& rng, const DrawRequest& req, double mission_s) {
  const double at = rng.uniform(0.05, 0.95);
  const double speed_mps = rng.uniform(0.8, 1.6);
  const double start_s = rng.uniform(0.0, mission_s);
  const bool leftwards = rng.integer(0, 1) == 1;
  const auto [p, d] = along_route(req.route, at);
  Point2 n{-d.y, d.x};
  if (!leftwards) n = {-n.x, -n.y};
  const Point2 from = walk_out(req.boundary, p, {-n.x, -n.y});
  const Point2 to = walk_out(req.boundary, p, n);
  FaultDraw out;
  out.toml = fmt("[[pedestrian]]\npath = [[%.2f, %.2f], [%.2f, %.2f]]\n", from.x, from.y, to.x, to.y) +
             fmt("speed_mps = %.2f\nstart_s = %.1f\nloop = false\n", speed_mps, start_s);
  out.summary = fmt("pedestrian@%.2f(%.1fm/s,%.0fs)", at, speed_mps, start_s);
  return out;
}

}  // namespace

const char* to_string(DrawProfile profile) { return profile == DrawProfile::ideal ? "ideal" : "field"; }

std::optional<DrawProfile> draw_profile_from_string(std::string_view name) {
  if (name == "ideal") return DrawProfile::ideal;
  if (name == "field") return DrawProfile::field;
  return std::nullopt;
}

DrawnScenario draw_scenario(const DrawRequest& request) {
  Rng rng(request.seed);
  const double mission_s = std::max(request.mission_duration_s, 1.0);
  DrawnScenario out;
  std::vector<std::string> parts;
  std::string body;
  if (request.profile == DrawProfile::field) {
    if (request.route.size() < 2 || request.boundary.size() < 3)
      throw std::invalid_argument("a field draw needs the route (" + std::to_string(request.route.size()) +
                                  " points) and the boundary (" + std::to_string(request.boundary.size()) + " points)");
    out.faults = rng.integer(0, 3);
    out.boxes = rng.integer(0, 2);
    out.pedestrians = rng.integer(0, 2);
    for (int i = 0; i < out.faults; ++i) {
      FaultDraw d = draw_fault(rng, mission_s);
      body += d.toml;
      parts.push_back(d.summary);
    }
    for (int i = 0; i < out.boxes; ++i) {
      FaultDraw d = draw_box(rng);
      body += d.toml;
      parts.push_back(d.summary);
    }
    for (int i = 0; i < out.pedestrians; ++i) {
      FaultDraw d = draw_pedestrian(rng, request, mission_s);
      body += d.toml;
      parts.push_back(d.summary);
    }
  }
  for (const std::string& p : parts) out.summary += (out.summary.empty() ? "" : ", ") + p;
  if (out.summary.empty()) out.summary = "nominal";
  out.toml = "# Drawn by swath campaign (profile " + std::string(to_string(request.profile)) +
             "): " + out.summary + "\nname = \"campaign draw " + std::to_string(request.seed) +
             "\"\nseed = " + std::to_string(request.seed) + "\n" + body;
  return out;
}

double expected_mission_s(const std::vector<Point2>& route, double nominal_speed_mps) {
  double length_m = 0.0;
  for (std::size_t i = 1; i < route.size(); ++i) length_m += std::hypot(route[i].x - route[i - 1].x, route[i].y - route[i - 1].y);
  return length_m / std::max(nominal_speed_mps, 0.05);
}

std::uint64_t campaign_run_seed(std::uint64_t campaign_seed, std::string_view site, int run_index) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](std::uint64_t byte) { h = (h ^ byte) * 0x100000001b3ULL; };
  for (int i = 0; i < 8; ++i) mix((campaign_seed >> (8 * i)) & 0xFF);
  for (char c : site) mix(static_cast<unsigned char>(c));
  mix(0);
  for (int i = 0; i < 4; ++i) mix((static_cast<std::uint32_t>(run_index) >> (8 * i)) & 0xFF);
  Rng rng(h);
  return rng.next() >> 2;
}

}  // namespace swath::sim
