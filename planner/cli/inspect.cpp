// `swath inspect ROUTE [--json] [--trusted-key KEY]`: what a .swr file holds. A damaged,
// truncated, foreign or newer-major file prints one line and exits 2.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "formats/route/route_codec.hpp"
#include "planner/cli/commands.hpp"

namespace swath::cli {
namespace {

struct InspectArgs {
  std::string route;
  bool json = false;
  std::string trusted_key;
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "swath inspect: %s\n", message.c_str());
  throw CLI::RuntimeError(2);
}

double ring_length_m(const Ring& ring) {
  double sum = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) sum += distance(ring[i], ring[(i + 1) % ring.size()]);
  return sum;
}

nlohmann::json pose_json(const Pose2& p) {
  return {{"x_m", p.x_m}, {"y_m", p.y_m}, {"yaw_rad", p.yaw_rad}};
}

nlohmann::json summarise(const std::string& path, const DecodedRoute& d) {
  const Route& r = d.route;
  // A segment's length counts for the kind of the waypoint it leads into.
  std::map<std::string, double> length_m = {
      {"swath", 0.0}, {"link", 0.0}, {"headland", 0.0}, {"transit", 0.0}};
  double total_m = 0.0, tool_on_m = 0.0;
  std::set<std::uint32_t> swaths;
  std::size_t needs_routing = 0;
  for (std::size_t i = 0; i < r.waypoints.size(); ++i) {
    const Waypoint& w = r.waypoints[i];
    if (w.swath_id != 0) swaths.insert(w.swath_id);
    if (w.needs_routing) ++needs_routing;
    if (i == 0) continue;
    const double len = distance(r.waypoints[i - 1].p, w.p);
    length_m[to_string(w.kind)] += len;
    total_m += len;
    if (w.tool_on) tool_on_m += len;
  }
  std::size_t holes = 0;
  double admissible_m2 = 0.0;
  for (const auto& poly : r.admissible) {
    holes += poly.holes.size();
    admissible_m2 += std::fabs(signed_area_m2(poly.outer));
    for (const auto& h : poly.holes) admissible_m2 -= std::fabs(signed_area_m2(h));
  }
  nlohmann::json sections = nlohmann::json::array();
  std::size_t waypoint_bytes = 0;
  for (const auto& s : d.sections) {
    sections.push_back({{"id", s.id}, {"name", s.name}, {"bytes", s.bytes}});
    if (s.name == "waypoints") waypoint_bytes = s.bytes;
  }
  return {
      {"file", path},
      {"bytes", d.file_bytes},
      {"version", {{"major", d.major}, {"minor", d.minor}}},
      {"flags", {{"must_understand", d.must_understand_flags}, {"may_ignore", d.may_ignore_flags}}},
      {"site_name", r.site_name},
      {"origin", {{"lat_deg", r.origin.lat_deg}, {"lon_deg", r.origin.lon_deg}, {"alt_m", r.origin.alt_m}}},
      {"robot",
       {{"working_width_m", r.robot.working_width_m},
        {"swath_spacing_m", r.robot.swath_spacing_m},
        {"footprint_radius_m", r.robot.footprint_radius_m},
        {"safety_margin_m", r.robot.safety_margin_m},
        {"nominal_speed_mps", r.robot.nominal_speed_mps}}},
      {"counts",
       {{"boundary_vertices", r.boundary.size()},
        {"obstacles", r.obstacles.size()},
        {"admissible_polygons", r.admissible.size()},
        {"admissible_holes", holes},
        {"waypoints", r.waypoints.size()},
        {"swaths", swaths.size()},
        {"needs_routing", needs_routing}}},
      {"boundary_area_m2", std::fabs(signed_area_m2(r.boundary))},
      {"boundary_length_m", ring_length_m(r.boundary)},
      {"admissible_area_m2", admissible_m2},
      {"route_length_m", total_m},
      {"tool_on_length_m", tool_on_m},
      {"length_m", length_m},
      {"dock", pose_json(r.dock)},
      {"staging", pose_json(r.staging)},
      {"sections", sections},
      {"waypoint_bytes_per_waypoint",
       r.waypoints.empty() ? 0.0 : static_cast<double>(waypoint_bytes) / r.waypoints.size()},
      {"signature", to_string(d.signature)},
      {"plan_hash", plan_hash_hex(d.plan_hash)},
  };
}

void print_text(const nlohmann::json& j) {
  const auto& v = j["version"];
  std::printf("%s: swath route v%d.%d, %zu bytes, plan hash %s\n",
              j["file"].get<std::string>().c_str(), v["major"].get<int>(), v["minor"].get<int>(),
              j["bytes"].get<std::size_t>(), j["plan_hash"].get<std::string>().c_str());
  std::printf("flags:      must-understand 0x%08x, may-ignore 0x%08x\n",
              j["flags"]["must_understand"].get<unsigned>(), j["flags"]["may_ignore"].get<unsigned>());
  std::printf("signature:  %s\n", j["signature"].get<std::string>().c_str());
  const auto& o = j["origin"];
  std::printf("site:       %s, origin %.9f, %.9f, %.3f m\n", j["site_name"].get<std::string>().c_str(),
              o["lat_deg"].get<double>(), o["lon_deg"].get<double>(), o["alt_m"].get<double>());
  const auto& r = j["robot"];
  std::printf("robot:      working width %.3f m, swath spacing %.3f m, footprint radius %.3f m, "
              "safety margin %.3f m, speed %.3f m/s\n",
              r["working_width_m"].get<double>(), r["swath_spacing_m"].get<double>(),
              r["footprint_radius_m"].get<double>(), r["safety_margin_m"].get<double>(),
              r["nominal_speed_mps"].get<double>());
  const auto& c = j["counts"];
  std::printf("boundary:   %zu vertices, %.1f m, %.1f m2\n", c["boundary_vertices"].get<std::size_t>(),
              j["boundary_length_m"].get<double>(), j["boundary_area_m2"].get<double>());
  std::printf("obstacles:  %zu; admissible region: %zu polygons, %zu holes, %.1f m2\n",
              c["obstacles"].get<std::size_t>(), c["admissible_polygons"].get<std::size_t>(),
              c["admissible_holes"].get<std::size_t>(), j["admissible_area_m2"].get<double>());
  for (const char* p : {"dock", "staging"}) {
    std::printf("%-11s x %.3f m, y %.3f m, yaw %.4f rad\n", (std::string(p) + ":").c_str(),
                j[p]["x_m"].get<double>(), j[p]["y_m"].get<double>(), j[p]["yaw_rad"].get<double>());
  }
  const auto& l = j["length_m"];
  std::printf("waypoints:  %zu on %zu swaths (%zu need routing), %.3f B per waypoint\n",
              c["waypoints"].get<std::size_t>(), c["swaths"].get<std::size_t>(),
              c["needs_routing"].get<std::size_t>(), j["waypoint_bytes_per_waypoint"].get<double>());
  std::printf("length:     %.1f m (swath %.1f, link %.1f, headland %.1f, transit %.1f; tool on %.1f)\n",
              j["route_length_m"].get<double>(), l["swath"].get<double>(), l["link"].get<double>(),
              l["headland"].get<double>(), l["transit"].get<double>(),
              j["tool_on_length_m"].get<double>());
  std::printf("sections:  ");
  for (const auto& s : j["sections"]) {
    std::printf(" %s %zu B", s["name"].get<std::string>().c_str(), s["bytes"].get<std::size_t>());
  }
  std::printf("\n");
}

void run_inspect(const InspectArgs& args) {
  DecodeOptions options;
  if (!args.trusted_key.empty()) {
    auto key = load_public_key(args.trusted_key);
    if (!key) fail(key.error());
    options.trusted_keys.push_back(*key);
  }
  auto d = read_route_file(args.route, options);
  if (!d) fail(d.error());
  const nlohmann::json j = summarise(args.route, *d);
  if (args.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_text(j);
  }
}

}  // namespace

void add_inspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* sub = app.add_subcommand("inspect", "Show what a .swr route file holds (exit 2 if damaged)");
  sub->add_option("ROUTE", args->route, "the .swr file")->required();
  sub->add_flag("--json", args->json, "print JSON instead of text");
  sub->add_option("--trusted-key", args->trusted_key, "public key file: verify the signature");
  sub->callback([args] { run_inspect(*args); });
}

}  // namespace swath::cli
