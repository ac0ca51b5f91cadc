#include "planner/serve/site_edit.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "formats/geo/local_frame.hpp"
#include "planner/perimeter/sources.hpp"
#include "planner/serve/site_folder.hpp"
#include "planner/serve/site_view.hpp"

namespace swath::serve {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kMaxVertices = 200000;

Ring parse_ring(const json& v, const std::string& what, std::size_t min_vertices) {
  if (!v.is_array()) throw BadRequest(what + ": expected an array of [x, y] points in metres");
  if (v.size() < min_vertices || v.size() > kMaxVertices) {
    throw BadRequest(what + ": " + std::to_string(v.size()) + " vertices (needs " + std::to_string(min_vertices) +
                     " to " + std::to_string(kMaxVertices) + ")");
  }
  Ring r;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const json& p = v[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
      throw BadRequest(what + " vertex " + std::to_string(i + 1) + ": expected [x, y] numbers, got " + p.dump());
    }
    const double x = p[0].get<double>(), y = p[1].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1e6 || std::abs(y) > 1e6) {
      throw BadRequest(what + " vertex " + std::to_string(i + 1) + ": " + p.dump() + " is not a position within 1000 km");
    }
    r.push_back({x, y});
  }
  return r;
}

bool same_ring(const Ring& a, const Ring& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (distance(a[i], b[i]) > 1e-4) return false;
  }
  return true;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// [[lon, lat], ...] closed, 1e-10 degree (about 0.01 mm).
std::string geo_ring(const Ring& r, const LocalFrame& frame) {
  std::string s = "[";
  for (std::size_t i = 0; i <= r.size(); ++i) {
    const GeoPoint g = frame.to_geo(r[i % r.size()]);
    s += (i ? ", [" : "[") + fmt("%.10f", g.lon_deg) + ", " + fmt("%.10f", g.lat_deg) + "]";
  }
  return s + "]";
}

std::string polygon_feature(const Ring& r, const LocalFrame& frame, const std::string& properties,
                            const std::vector<Ring>& holes = {}) {
  std::string rings = geo_ring(r, frame);
  for (const Ring& h : holes) rings += ", " + geo_ring(h, frame);
  return R"({"type": "Feature", "properties": )" + properties +
         R"(, "geometry": {"type": "Polygon", "coordinates": [)" + rings + "]}}";
}

// The holes of the boundary polygon in a GeoJSON or GML perimeter (the largest polygon, as
// prepare picks it), local metres: a rewritten boundary keeps them.
std::vector<Ring> boundary_holes(const SiteConfig& site, const LocalFrame& frame) {
  std::vector<perimeter::SourcePolygon> polys;
  if (site.perimeter_geojson) polys = perimeter::read_geojson_polygons(*site.perimeter_geojson, site.perimeter_crs);
  if (site.perimeter_gml) polys = perimeter::read_gml_polygons(*site.perimeter_gml, site.perimeter_crs);
  if (polys.empty()) return {};
  auto area = [](const perimeter::SourcePolygon& p) {
    double twice = 0;
    const auto& v = p.outer.xy;
    for (std::size_t i = 0; i < v.size(); ++i) twice += v[i][0] * v[(i + 1) % v.size()][1] - v[(i + 1) % v.size()][0] * v[i][1];
    return std::abs(twice);
  };
  std::size_t best = 0;
  for (std::size_t i = 1; i < polys.size(); ++i) best = area(polys[i]) > area(polys[best]) ? i : best;
  std::vector<Ring> holes;
  for (const auto& h : polys[best].holes) holes.push_back(perimeter::to_local(h, site.perimeter_crs, frame, polys[best].label));
  return holes;
}

struct Edit {
  const PreparedSite& current;
  fs::path site_dir;
  toml::table config;
  EditPlan plan;
  LocalFrame frame;
};

// The file an edited part goes to: the one site.toml names there if it is GeoJSON, else `fallback`.
std::string target_name(const std::optional<fs::path>& existing, const std::string& fallback) {
  return existing ? existing->filename().string() : fallback;
}

toml::array rule_point(const Edit& e, Point2 p, bool wgs84) {
  if (!wgs84) return toml::array{p.x, p.y};
  const GeoPoint g = e.frame.to_geo(p);
  return toml::array{g.lat_deg, g.lon_deg};
}

void write_edges(Edit& e, const Ring& boundary, const std::vector<EdgeKind>& kinds, bool wgs84) {
  toml::table& per = *e.config["perimeter"].as_table();
  const auto hard = static_cast<std::size_t>(std::count(kinds.begin(), kinds.end(), EdgeKind::hard));
  const EdgeKind common = 2 * hard > kinds.size() ? EdgeKind::hard : EdgeKind::soft;
  per.insert_or_assign("edges", to_string(common));
  per.erase("edge");
  toml::array rules;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    if (kinds[i] == common) continue;
    rules.push_back(toml::table{{"kind", to_string(kinds[i])},
                                {"from", rule_point(e, boundary[i], wgs84)},
                                {"to", rule_point(e, boundary[(i + 1) % boundary.size()], wgs84)},
                                {"tolerance_m", 0.01}});
  }
  if (!rules.empty()) per.insert("edge", std::move(rules));
}

std::vector<EdgeKind> parse_edges(const json& v, std::size_t n) {
  if (!v.is_array() || v.size() != n) {
    throw BadRequest("edges: expected " + std::to_string(n) + " kinds, one per boundary edge, got " +
                     (v.is_array() ? std::to_string(v.size()) : v.type_name()));
  }
  std::vector<EdgeKind> k;
  for (std::size_t i = 0; i < n; ++i) {
    if (v[i] == "hard") k.push_back(EdgeKind::hard);
    else if (v[i] == "soft") k.push_back(EdgeKind::soft);
    else throw BadRequest("edges[" + std::to_string(i) + "]: " + v[i].dump() + " is not \"hard\" or \"soft\"");
  }
  return k;
}

void edit_boundary(Edit& e, const json& edit) {
  const Ring& old_b = e.current.boundary;
  const Ring boundary = edit.contains("boundary") ? parse_ring(edit["boundary"], "boundary", 3) : old_b;
  const std::vector<EdgeKind> kinds =
      edit.contains("edges") ? parse_edges(edit["edges"], boundary.size()) : e.current.boundary_edges;
  if (kinds.size() != boundary.size()) throw BadRequest("edges: the boundary changed; send one kind per edge");
  const bool moved = !same_ring(boundary, old_b);
  if (!moved && kinds == e.current.boundary_edges) return;
  const SiteConfig& site = e.current.site;
  bool wgs84 = edge_rule_crs(site) == SiteCrs::wgs84;
  if (moved) {
    const std::string name = target_name(site.perimeter_geojson, "boundary.geojson");
    e.plan.files[name] = R"({"type": "FeatureCollection", "features": [)" "\n" +
                         polygon_feature(boundary, e.frame, R"({"kind": "boundary"})", boundary_holes(site, e.frame)) +
                         "\n]}\n";
    e.config.insert_or_assign("perimeter", toml::table{{"geojson", name}});
    const GeoPoint& o = e.current.origin;
    e.config.insert_or_assign("origin", toml::table{{"lat", o.lat_deg}, {"lon", o.lon_deg}, {"alt_m", o.alt_m}});
    wgs84 = true;
  }
  write_edges(e, boundary, kinds, wgs84);
}

json parse_obstacles(const json& v) {
  if (!v.is_array()) throw BadRequest("obstacles: expected an array of {kind, ring}");
  json out = json::array();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string what = "obstacles[" + std::to_string(i) + "]";
    if (!v[i].is_object()) throw BadRequest(what + ": expected {kind, ring}");
    const std::string kind = v[i].value("kind", "obstacle");
    if (kind != "obstacle" && kind != "no_go") throw BadRequest(what + ".kind: '" + kind + "' is not obstacle or no_go");
    parse_ring(v[i].value("ring", json()), what + ".ring", 3);
    out.push_back({{"kind", kind}, {"ring", v[i]["ring"]}});
  }
  return out;
}

bool same_obstacles(const json& a, const json& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i]["kind"] != b[i]["kind"]) return false;
    if (!same_ring(parse_ring(a[i]["ring"], "", 0), parse_ring(b[i]["ring"], "", 0))) return false;
  }
  return true;
}

void edit_obstacles(Edit& e, const json& edit) {
  if (!edit.contains("obstacles")) return;
  const json obstacles = parse_obstacles(edit["obstacles"]);
  if (same_obstacles(obstacles, editable_obstacles(e.current))) return;
  const SiteConfig& site = e.current.site;
  if (obstacles.empty()) {
    e.config.erase("obstacles");
    return;
  }
  const std::string name = target_name(site.obstacle_geojson, "obstacles.geojson");
  std::string text = R"({"type": "FeatureCollection",)";
  if (const auto src = plan_image_source(site)) {
    text += R"( "swath_plan_image": {"map_image": )" + json(src->image.filename().string()).dump() +
            R"(, "control_points": )" + json(src->control_points.filename().string()).dump() + "},";
  }
  text += R"( "features": [)";
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const json props = {{"kind", obstacles[i]["kind"]}, {"id", i + 1}};
    text += (i ? ",\n" : "\n") + polygon_feature(parse_ring(obstacles[i]["ring"], "", 0), e.frame, props.dump());
  }
  e.plan.files[name] = text + "\n]}\n";
  e.config.insert_or_assign("obstacles", toml::table{{"geojson", name}});
}

void edit_dock(Edit& e, const json& edit) {
  if (!edit.contains("dock")) return;
  const json& d = edit["dock"];
  if (!d.is_object() || !d.value("x", json()).is_number() || !d.value("y", json()).is_number() ||
      !d.value("heading_deg", json()).is_number()) {
    throw BadRequest("dock: expected {x, y, heading_deg} numbers (metres, degrees clockwise from north)");
  }
  const Point2 p{d["x"].get<double>(), d["y"].get<double>()};
  double heading = d["heading_deg"].get<double>();
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(heading)) throw BadRequest("dock: non-finite value");
  heading = std::fmod(std::fmod(heading, 360.0) + 360.0, 360.0);
  const Pose2& old = e.current.dock;
  const double old_heading = heading_deg_from_yaw(old.yaw_rad);
  const double turn = std::abs(std::remainder(heading - old_heading, 360.0));
  if (distance(p, old.position()) <= 1e-4 && turn <= 1e-3) return;
  const GeoPoint g = e.frame.to_geo(p);
  e.config.insert_or_assign("dock", toml::table{{"lat", g.lat_deg}, {"lon", g.lon_deg}, {"heading_deg", heading}});
}

// Runs the candidate through parse_site and prepare_site in a staging folder holding links to
// the site's files and the new ones; messages are rewritten to name the site's own folder.
PreparedSite validate(const Edit& e, const std::string& toml_text) {
  std::string tmpl = (e.site_dir / ".swath-edit-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error(e.site_dir.string() + ": cannot create a staging folder");
  const fs::path stage(tmpl);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{stage};
  for (const auto& f : fs::directory_iterator(e.site_dir)) {
    const std::string name = f.path().filename().string();
    if (f.is_regular_file() && name != "site.toml" && !e.plan.files.count(name)) fs::create_symlink(f.path(), stage / name);
  }
  for (const auto& [name, text] : e.plan.files) {
    if (name != "site.toml") write_file_atomically(stage / name, text);
  }
  auto real = [&](std::string m) {
    const std::string from = stage.string(), to = e.site_dir.string();
    for (std::size_t at = m.find(from); at != std::string::npos; at = m.find(from, at + to.size())) m.replace(at, from.size(), to);
    return m;
  };
  auto site = parse_site(toml_text, stage, (e.site_dir / "site.toml").string());
  if (!site) throw InvalidSite(real(site.error()));
  try {
    return prepare_site(*site);
  } catch (const std::exception& ex) {
    throw InvalidSite(real(ex.what()));
  }
}

json figures(const PrepareReport& r) {
  return {{"field_area_m2", r.field_area_m2}, {"obstacle_area_m2", r.obstacle_area_m2},
          {"admissible_area_m2", r.admissible_area_m2}};
}


std::string table_text(const std::string& name, const toml::node* node) {
  if (node == nullptr) return "";
  std::ostringstream s;
  s << toml::table{{name, *node}};
  return s.str();
}

// The top-level table a header line opens ("[perimeter]", "[[perimeter.edge]]": perimeter), or "".
std::string header_table(const std::string& line) {
  std::size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos || line[i] != '[') return "";
  while (i < line.size() && (line[i] == '[' || line[i] == ' ')) ++i;
  const std::size_t end = line.find_first_of(".] \t", i);
  return end == std::string::npos ? "" : line.substr(i, end - i);
}

// site.toml with only the top-level tables the edit changed rewritten (toml++'s formatting);
// every other line, comments included, stays as the crew wrote it.
std::string rewrite_tables(const std::string& text, const toml::table& before, const toml::table& after) {
  std::set<std::string> changed;
  for (const auto* t : {&before, &after}) {
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      if (v.is_table() && table_text(name, before.get(name)) != table_text(name, after.get(name))) changed.insert(name);
    }
  }
  std::string out, current;
  std::set<std::string> written;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::string opened = header_table(line);
    if (!opened.empty()) current = opened;
    if (!changed.count(current)) {
      out += line + "\n";
      continue;
    }
    if (!written.insert(current).second) continue;
    if (!out.empty() && out.size() > 1 && out.substr(out.size() - 2) != "\n\n") out += "\n";
    out += table_text(current, after.get(current)) + "\n";
  }
  for (const std::string& name : changed) {
    if (written.count(name) || !after.get(name)) continue;
    out += "\n" + table_text(name, after.get(name)) + "\n";
  }
  return out;
}

}  // namespace

EditPlan plan_edit(const PreparedSite& current, const fs::path& site_dir, const json& edit) {
  if (!edit.is_object()) throw BadRequest("expected a JSON object {hash, boundary, edges, obstacles, dock}");
  const std::string toml_text = read_text_file(site_dir / "site.toml");
  Edit e{current, site_dir, {}, {}, LocalFrame(current.origin)};
  try {
    e.config = toml::parse(toml_text, (site_dir / "site.toml").string());
  } catch (const toml::parse_error& ex) {
    throw InvalidSite((site_dir / "site.toml").string() + ": " + std::string(ex.description()));
  }
  const toml::table original = e.config;
  edit_boundary(e, edit);
  edit_obstacles(e, edit);
  edit_dock(e, edit);
  const std::string new_toml = rewrite_tables(toml_text, original, e.config);
  if (new_toml != toml_text) e.plan.files["site.toml"] = new_toml;
  if (e.plan.files.empty()) throw BadRequest("nothing to save: the edit matches the site on disk");
  const PreparedSite after = validate(e, new_toml);
  for (const auto& [name, text] : e.plan.files) {
    std::error_code ec;
    const fs::path p = site_dir / name;
    e.plan.diff += unified_diff(name, fs::is_regular_file(p, ec) ? read_text_file(p) : "", text);
  }
  e.plan.figures = {{"before", figures(current.report)}, {"after", figures(after.report)}};
  e.plan.warnings = after.report.warnings;
  return e.plan;
}

void commit_edit(const EditPlan& plan, const fs::path& site_dir) {
  for (const auto& [name, text] : plan.files) {
    if (name != "site.toml") write_file_atomically(site_dir / name, text);
  }
  if (auto it = plan.files.find("site.toml"); it != plan.files.end()) write_file_atomically(site_dir / "site.toml", it->second);
}

}  // namespace swath::serve
