// Where a coverage route's length goes: per segment kind its length and the ground it sweeps
// that the other kinds do not (a pass whose sweep others already cover is wasted length), the
// transits, and how far the first / last coverage points are from the staging pose.
//
// usage: plan_breakdown SITE_DIR [--angle DEG] [--per-cell-angles] [--no-headland-passes] [--runs] [--png FILE]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "formats/site/site.hpp"
#include "planner/coverage/coverage.hpp"
#include "planner/metrics/sweep.hpp"
#include "planner/prepare/prepare.hpp"
#include "planner/render/render.hpp"

namespace {

using namespace swath;

// The sweep of the tool-on segments into waypoints that `pick` accepts.
template <typename Pick>
metrics::SpanSet sweep_of(const std::vector<Waypoint>& w, double width_m, const metrics::RowGrid& grid, Pick pick) {
  metrics::SweepAccumulator acc(grid, width_m);
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (!pick(w[i]) || !w[i].tool_on || w[i].needs_routing) {
      acc.break_path();
      continue;
    }
    acc.break_path();
    const Point2 d = w[i].p - w[i - 1].p;
    const double yaw = std::atan2(d.y, d.x);
    acc.add_pose({w[i - 1].p.x, w[i - 1].p.y, yaw}, true);
    acc.add_pose({w[i].p.x, w[i].p.y, yaw}, true);
  }
  acc.sweep().normalize();
  return acc.sweep();
}

bool covered(const metrics::SpanSet& set, Point2 p) {
  const metrics::RowGrid& g = set.grid();
  const double c = std::cos(g.angle_rad), sn = std::sin(g.angle_rad);
  const double u = p.x * c + p.y * sn, v = -p.x * sn + p.y * c;
  const int r = static_cast<int>(std::floor((v - g.v0_m) / g.cell_m));
  if (r < 0 || r >= g.rows) return false;
  for (const metrics::Span& sp : set.row(r)) {
    if (u >= sp.u0 && u < sp.u1) return true;
  }
  return false;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: plan_breakdown SITE_DIR [--angle DEG] [--per-cell-angles] [--no-headland-passes] [--runs] [--png FILE]\n");
    return 2;
  }
  auto site = load_site(argv[1]);
  if (!site.ok()) {
    std::fprintf(stderr, "plan_breakdown: %s\n", site.error().c_str());
    return 1;
  }
  coverage::CoverageParams params;
  std::string png;
  bool runs = false;
  params.working_width_m = site->robot.working_width_m;
  params.swath_spacing_m = site->robot.swath_spacing_m;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--angle") == 0 && i + 1 < argc) {
      params.angle_rad = std::stod(argv[++i]) * M_PI / 180.0;
    } else if (std::strcmp(argv[i], "--per-cell-angles") == 0) {
      params.per_cell_angles = true;
    } else if (std::strcmp(argv[i], "--png") == 0 && i + 1 < argc) {
      png = argv[++i];
    } else if (std::strcmp(argv[i], "--runs") == 0) {
      runs = true;
    } else if (std::strcmp(argv[i], "--no-headland-passes") == 0) {
      params.headland_passes = false;
    } else {
      std::fprintf(stderr, "plan_breakdown: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  const PreparedSite prepared = prepare_site(*site);
  const coverage::CoverageResult plan = coverage::plan_coverage(prepared.admissible, prepared.staging, params);
  const auto& w = plan.waypoints;
  const double width = params.working_width_m;
  const metrics::RowGrid grid = metrics::grid_for(prepared.admissible, plan.swath_angle_rad);
  const metrics::SpanSet a = metrics::rasterize_region(prepared.admissible, grid);
  const double planned = metrics::sweep_route(w, width, grid).intersect(a).area_m2();

  std::printf("%s: angle %.2f deg, %d swaths, %d cells, %d headland loops, %d flagged links\n", site->name.c_str(),
              plan.swath_angle_rad * 180.0 / M_PI, plan.swaths, plan.cells, plan.headland_loops, plan.flagged_links);
  std::printf("route %.1f m  planned %.1f m2  A %.1f m2  route/planned %.4f  planned/A %.4f  transit %.1f m\n",
              plan.route_length_m, planned, a.area_m2(), plan.route_length_m / planned, planned / a.area_m2(),
              plan.transit_length_m);
  // Segment sweeps without the turn disks, so the kinds' shares add up.
  const double all = sweep_of(w, width, grid, [](const Waypoint&) { return true; }).intersect(a).area_m2();
  for (SegmentKind k : {SegmentKind::swath, SegmentKind::link, SegmentKind::headland}) {
    double len = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (w[i].kind == k) len += distance(w[i - 1].p, w[i].p);
    }
    const metrics::SpanSet own = sweep_of(w, width, grid, [&](const Waypoint& p) { return p.kind == k; }).intersect(a);
    const metrics::SpanSet others = sweep_of(w, width, grid, [&](const Waypoint& p) { return p.kind != k; }).intersect(a);
    const double only = all - others.area_m2();
    std::printf("  %-8s %8.1f m (straight)  sweeps %7.1f m2, %7.1f m2 of it swept by nothing else\n",
                k == SegmentKind::swath ? "swath" : k == SegmentKind::link ? "link" : "headland", len, own.area_m2(), only);
  }
  // Long links (> 3 m): where the cell-to-cell moves go.
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i].kind != SegmentKind::link) continue;
    const double len = distance(w[i - 1].p, w[i].p);
    if (len > 3.0) {
      std::printf("  link %5.1f m (%.1f, %.1f) -> (%.1f, %.1f)%s\n", len, w[i - 1].p.x, w[i - 1].p.y, w[i].p.x, w[i].p.y,
                  w[i].needs_routing ? " flagged" : "");
    }
  }
  // The route in driving order, one line per run of equal kind / swath / flag.
  if (runs) {
    for (std::size_t i = 1; i < w.size();) {
      std::size_t j = i;
      double len = distance(w[i - 1].p, w[i].p);
      while (j + 1 < w.size() && w[j + 1].kind == w[i].kind && w[j + 1].swath_id == w[i].swath_id &&
             w[j + 1].needs_routing == w[i].needs_routing) {
        ++j;
        len += distance(w[j - 1].p, w[j].p);
      }
      std::printf("  run %-8s %3u %6.1f m (%.1f, %.1f) -> (%.1f, %.1f)%s\n", w[i].kind == SegmentKind::swath ? "swath" : w[i].kind == SegmentKind::link ? "link" : w[i].kind == SegmentKind::headland ? "headland" : "transit", w[i].swath_id, len,
                  w[i - 1].p.x, w[i - 1].p.y, w[j].p.x, w[j].p.y, w[i].needs_routing ? " flagged" : "");
      i = j + 1;
    }
  }
  std::size_t first = 0, last = 0;
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    if (w[i].kind == SegmentKind::transit) continue;
    if (first == 0) first = i - 1;
    last = i;
  }
  double nearest = INFINITY;
  for (std::size_t i = first; i <= last; ++i) nearest = std::min(nearest, distance(w[i].p, prepared.staging.position()));
  std::printf("  staging -> first coverage point %.1f m, last -> staging %.1f m, nearest coverage point %.1f m\n",
              distance(prepared.staging.position(), w[first].p), distance(w[last].p, prepared.staging.position()), nearest);
  // Headland segments whose tool bar lies (>= 80 % of its part in A) on ground the swaths and
  // links sweep anyway: drawn as transits in the picture.
  std::vector<Waypoint> marked = w;
  {
    const metrics::SpanSet others = sweep_of(w, width, grid, [](const Waypoint& p) { return p.kind != SegmentKind::headland; });
    double wasted = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (w[i].kind != SegmentKind::headland) continue;
      const Point2 d = w[i].p - w[i - 1].p;
      if (norm(d) < 1e-9) continue;
      const Point2 n{-d.y / norm(d), d.x / norm(d)};
      const Point2 mid = 0.5 * (w[i].p + w[i - 1].p);
      int in_a = 0, cov = 0;
      for (int k = -5; k <= 5; ++k) {
        const Point2 q = mid + (0.1 * k * width) * n;
        if (!covered(a, q)) continue;
        ++in_a;
        if (covered(others, q)) ++cov;
      }
      if (in_a > 0 && cov >= 0.8 * in_a) {
        wasted += norm(d);
        marked[i].kind = SegmentKind::transit;
      }
    }
    std::printf("  headland over swept ground (>= 80 %% of its bar): %.1f m\n", wasted);
  }
  if (!png.empty()) {
    render::Scene scene;
    scene.set_title(site->name);
    scene.set_boundary(prepared.boundary);
    scene.add_admissible(prepared.admissible);
    scene.add_obstacles(prepared.obstacles);
    scene.add_route(marked);
    scene.set_dock(prepared.dock, prepared.staging);
    scene.write_png(png);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_breakdown: %s\n", e.what());
    return 1;
  }
}
