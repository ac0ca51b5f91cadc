#include "sim/scenario/scenario.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace swath::sim {
namespace {

constexpr std::array<std::pair<FaultKind, std::string_view>, 9> kFaultNames{{
    {FaultKind::gnss_outage, "gnss_outage"},
    {FaultKind::gnss_float, "gnss_float"},
    {FaultKind::gnss_multipath, "gnss_multipath"},
    {FaultKind::heading_loss, "heading_loss"},
    {FaultKind::can_frame_loss, "can_frame_loss"},
    {FaultKind::can_silence, "can_silence"},
    {FaultKind::lidar_dropout, "lidar_dropout"},
    {FaultKind::low_battery, "low_battery"},
    {FaultKind::executor_reboot, "executor_reboot"},
}};

// Collects the first error with its location; readers below check keys they know and
// refuse the rest, so a typo in a scenario never silently does nothing.
struct Reader {
  std::string origin;
  std::string error;

  bool fail(const std::string& where, const std::string& what) {
    if (error.empty()) error = origin + ": " + where + ": " + what;
    return false;
  }
  bool known_keys(const toml::table& t, const std::string& where,
                  std::initializer_list<std::string_view> keys) {
    for (const auto& [k, v] : t) {
      bool found = false;
      for (auto key : keys) found = found || key == k.str();
      if (!found) return fail(where, "unknown key '" + std::string(k.str()) + "'");
    }
    return true;
  }
  bool number(const toml::table& t, const std::string& where, std::string_view key, double& out,
              double lo = -1e9, double hi = 1e9) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return true;
    std::optional<double> v = n->value<double>();
    if (!v || !std::isfinite(*v) || *v < lo || *v > hi) {
      std::ostringstream os;
      os << "'" << key << "' must be a number in [" << lo << ", " << hi << "]";
      return fail(where, os.str());
    }
    out = *v;
    return true;
  }
  bool point(const toml::node& n, const std::string& where, Point2& out) {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>())
      return fail(where, "expected a point [x, y] in metres");
    out = {*(*a)[0].value<double>(), *(*a)[1].value<double>()};
    return true;
  }
  // x/y, or at_route (+ offset).
  bool place(const toml::table& t, const std::string& where, Place& out) {
    double x = NAN, y = NAN, f = NAN;
    if (!number(t, where, "x", x) || !number(t, where, "y", y) ||
        !number(t, where, "at_route", f, 0.0, 1.0))
      return false;
    if (const toml::node* o = t.get("offset"); o != nullptr && !point(*o, where + ".offset", out.offset))
      return false;
    if (!std::isnan(f)) {
      out.route_fraction = f;
    } else if (!std::isnan(x) && !std::isnan(y)) {
      out.p = Point2{x, y};
    } else {
      return fail(where, "needs either x and y, or at_route");
    }
    return true;
  }
};

}  // namespace

const char* to_string(FaultKind kind) {
  for (const auto& [k, name] : kFaultNames)
    if (k == kind) return name.data();
  return "?";
}

std::optional<FaultKind> fault_kind_from_string(std::string_view name) {
  for (const auto& [k, n] : kFaultNames)
    if (n == name) return k;
  return std::nullopt;
}

const Fault* Scenario::active(FaultKind kind, double t_s) const {
  for (const Fault& f : faults)
    if (f.kind == kind && f.active(t_s)) return &f;
  return nullptr;
}

Result<Scenario> parse_scenario(std::string_view toml_text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ":" << e.source().begin.line << ": " << e.description();
    return make_error(os.str());
  }
  Reader r{origin, {}};
  Scenario s;
  r.known_keys(root, "top level",
               {"name", "seed", "time_limit_s", "initial_soc", "battery_capacity_ah", "charge_current_a", "vehicle",
                "gnss", "expect", "box", "pedestrian", "fault"});
  if (auto n = root["name"].value<std::string>()) s.name = *n;
  if (const toml::node* n = root.get("seed")) {
    auto v = n->value<std::int64_t>();
    if (!v || *v < 0) r.fail("seed", "must be a non-negative integer");
    else s.seed = static_cast<std::uint64_t>(*v);
  }
  r.number(root, "top level", "time_limit_s", s.time_limit_s, 0.0, 1e7);
  r.number(root, "top level", "initial_soc", s.initial_soc, 0.0, 1.0);
  r.number(root, "top level", "battery_capacity_ah", s.battery_capacity_ah, 0.0, 1e6);
  r.number(root, "top level", "charge_current_a", s.charge_current_a, 0.0, 1e4);
  if (const toml::table* v = root["vehicle"].as_table()) {
    r.known_keys(*v, "[vehicle]", {"wheel_radius_error", "track_error", "slip"});
    r.number(*v, "[vehicle]", "wheel_radius_error", s.vehicle.wheel_radius_error, -0.2, 0.2);
    r.number(*v, "[vehicle]", "track_error", s.vehicle.track_error, -0.2, 0.2);
    r.number(*v, "[vehicle]", "slip", s.vehicle.slip, 0.0, 0.5);
  }
  if (const toml::table* g = root["gnss"].as_table()) {
    r.known_keys(*g, "[gnss]",
                 {"fixed_sigma_m", "float_sigma_m", "noise_time_constant_s", "mean_fixed_s",
                  "mean_float_s", "multipath_rate_per_h", "multipath_jump_m", "heading_sigma_deg"});
    r.number(*g, "[gnss]", "fixed_sigma_m", s.gnss.fixed_sigma_m, 0.0, 1.0);
    r.number(*g, "[gnss]", "float_sigma_m", s.gnss.float_sigma_m, 0.0, 5.0);
    r.number(*g, "[gnss]", "noise_time_constant_s", s.gnss.noise_time_constant_s, 0.1, 1e5);
    r.number(*g, "[gnss]", "mean_fixed_s", s.gnss.mean_fixed_s, 1.0, 1e9);
    r.number(*g, "[gnss]", "mean_float_s", s.gnss.mean_float_s, 0.1, 1e6);
    r.number(*g, "[gnss]", "multipath_rate_per_h", s.gnss.multipath_rate_per_h, 0.0, 1e4);
    r.number(*g, "[gnss]", "multipath_jump_m", s.gnss.multipath_jump_m, 0.0, 100.0);
    r.number(*g, "[gnss]", "heading_sigma_deg", s.gnss.heading_sigma_deg, 0.0, 90.0);
  }
  if (const toml::table* e = root["expect"].as_table()) {
    r.known_keys(*e, "[expect]", {"complete", "min_eta_c", "max_safety_stop_s", "min_battery_returns"});
    if (const toml::node* n = e->get("complete")) {
      if (auto b = n->value<bool>()) s.expect.complete = *b;
      else r.fail("[expect]", "'complete' must be true or false");
    }
    r.number(*e, "[expect]", "min_eta_c", s.expect.min_eta_c, 0.0, 1.0);
    r.number(*e, "[expect]", "max_safety_stop_s", s.expect.max_safety_stop_s, 0.0, 1e9);
    double returns = s.expect.min_battery_returns;
    r.number(*e, "[expect]", "min_battery_returns", returns, 0.0, 1e6);
    s.expect.min_battery_returns = static_cast<int>(returns);
  }
  auto each_table = [&](std::string_view key, auto&& fn) {
    const toml::node* n = root.get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      r.fail(std::string(key), "must be an array of tables [[" + std::string(key) + "]]");
      return;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string where = "[[" + std::string(key) + "]] #" + std::to_string(i + 1);
      if (const toml::table* t = (*a)[i].as_table()) fn(*t, where);
      else r.fail(where, "must be a table");
    }
  };
  each_table("box", [&](const toml::table& t, const std::string& where) {
    Box b;
    r.known_keys(t, where, {"x", "y", "at_route", "offset", "length_m", "width_m", "yaw_deg",
                            "height_m", "appear_s", "disappear_s"});
    r.place(t, where, b.at);
    double yaw_deg = 0.0;
    r.number(t, where, "length_m", b.length_m, 0.01, 1000.0);
    r.number(t, where, "width_m", b.width_m, 0.01, 1000.0);
    r.number(t, where, "yaw_deg", yaw_deg, -360.0, 360.0);
    r.number(t, where, "height_m", b.height_m, 0.01, 100.0);
    r.number(t, where, "appear_s", b.appear_s, 0.0, 1e9);
    r.number(t, where, "disappear_s", b.disappear_s, 0.0, 1e9);
    b.yaw_rad = yaw_deg * M_PI / 180.0;
    s.boxes.push_back(b);
  });
  each_table("pedestrian", [&](const toml::table& t, const std::string& where) {
    Pedestrian p;
    r.known_keys(t, where, {"path", "path_route", "speed_mps", "radius_m", "start_s", "loop"});
    if (const toml::array* a = t["path"].as_array()) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        Place pl;
        Point2 q;
        if (r.point((*a)[i], where + ".path[" + std::to_string(i) + "]", q)) pl.p = q;
        p.path.push_back(pl);
      }
    } else if (const toml::array* f = t["path_route"].as_array()) {
      for (std::size_t i = 0; i < f->size(); ++i) {
        auto v = (*f)[i].value<double>();
        if (!v || *v < 0.0 || *v > 1.0) {
          r.fail(where + ".path_route[" + std::to_string(i) + "]", "must be a fraction in [0, 1]");
          continue;
        }
        Place pl;
        pl.route_fraction = *v;
        p.path.push_back(pl);
      }
    }
    if (p.path.size() < 2) r.fail(where, "needs a path (or path_route) of at least 2 points");
    r.number(t, where, "speed_mps", p.speed_mps, 0.0, 10.0);
    r.number(t, where, "radius_m", p.radius_m, 0.05, 2.0);
    r.number(t, where, "start_s", p.start_s, 0.0, 1e9);
    if (auto b = t["loop"].value<bool>()) p.loop = *b;
    s.pedestrians.push_back(std::move(p));
  });
  each_table("fault", [&](const toml::table& t, const std::string& where) {
    Fault f;
    r.known_keys(t, where, {"kind", "start_s", "end_s", "value"});
    auto kind = t["kind"].value<std::string>();
    auto k = kind ? fault_kind_from_string(*kind) : std::nullopt;
    if (!k) {
      r.fail(where, "'kind' must be one of gnss_outage, gnss_float, gnss_multipath, "
                    "heading_loss, can_frame_loss, can_silence, lidar_dropout, low_battery, "
                    "executor_reboot (got '" + kind.value_or("") + "')");
      return;
    }
    f.kind = *k;
    r.number(t, where, "start_s", f.start_s, 0.0, 1e9);
    f.end_s = f.start_s;
    r.number(t, where, "end_s", f.end_s, 0.0, 1e9);
    r.number(t, where, "value", f.value, -1e6, 1e6);
    if (f.end_s < f.start_s) r.fail(where, "end_s is before start_s");
    if ((f.kind == FaultKind::can_frame_loss) && (f.value < 0.0 || f.value > 1.0))
      r.fail(where, "can_frame_loss 'value' is a probability in [0, 1]");
    if (f.kind == FaultKind::low_battery && (f.value < 0.0 || f.value > 1.0))
      r.fail(where, "low_battery 'value' is a state of charge in [0, 1]");
    s.faults.push_back(f);
  });
  if (!r.error.empty()) return make_error(r.error);
  return s;
}

Result<Scenario> load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return make_error(path.string() + ": cannot open scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path.string());
}

}  // namespace swath::sim
