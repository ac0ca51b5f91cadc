// Where a coverage route's length goes: per segment kind its length and the ground it sweeps
// that the other kinds do not (a pass whose sweep others already cover is wasted length), the
// transits, and how far the first / last coverage points are from the staging pose.
//
// usage: plan_breakdown SITE_DIR [--angle DEG] [--per-cell-angles] [--no-headland-passes] [--runs] [--unswept] [--dump FILE] [--png FILE]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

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

// Ground of A the route does not sweep, as blobs of 8-connected 0.1 m cells (in the grid's
// frame), each with its area, world bounding box and cells; the largest first.
struct Blob {
  double area_m2 = 0.0;
  Point2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  std::vector<Ring> bins;  // its 0.1 m cells, in world coordinates
};

std::vector<Blob> unswept_blobs(const metrics::SpanSet& a, const metrics::SpanSet& swept) {
  const metrics::RowGrid& g = a.grid();
  constexpr double kBin = 0.1;
  // Area of A minus the sweep per 0.1 m bin.
  std::map<std::pair<long, long>, double> bins;
  auto add_gap = [&](long bv, double u0, double u1) {
    if (!(u1 > u0)) return;
    for (long bu = static_cast<long>(std::floor(u0 / kBin)); bu <= static_cast<long>(std::floor(u1 / kBin)); ++bu) {
      const double len = std::min(u1, (bu + 1) * kBin) - std::max(u0, bu * kBin);
      if (len > 0.0) bins[{bv, bu}] += len * g.cell_m;
    }
  };
  for (int r = 0; r < g.rows; ++r) {
    const long bv = static_cast<long>(std::floor((g.v0_m + (r + 0.5) * g.cell_m) / kBin));
    const auto& cov = swept.row(r);
    for (const metrics::Span& s : a.row(r)) {
      double u = s.u0;
      for (const metrics::Span& c : cov) {
        if (c.u1 <= u) continue;
        if (c.u0 >= s.u1) break;
        add_gap(bv, u, std::min(c.u0, s.u1));
        u = std::max(u, c.u1);
      }
      add_gap(bv, u, s.u1);
    }
  }
  const double c = std::cos(g.angle_rad), sn = std::sin(g.angle_rad);
  std::map<std::pair<long, long>, bool> seen;
  std::vector<Blob> blobs;
  for (const auto& [key, area] : bins) {
    if (area < 1e-4 || seen[key]) continue;
    Blob b;
    std::vector<std::pair<long, long>> stack{key};
    seen[key] = true;
    while (!stack.empty()) {
      const auto [bv, bu] = stack.back();
      stack.pop_back();
      b.area_m2 += bins[{bv, bu}];
      const double u = (bu + 0.5) * kBin, v = (bv + 0.5) * kBin;
      const Point2 p{u * c - v * sn, u * sn + v * c};
      b.lo = {std::min(b.lo.x, p.x), std::min(b.lo.y, p.y)};
      b.hi = {std::max(b.hi.x, p.x), std::max(b.hi.y, p.y)};
      Ring cell;
      for (const auto& [du, dv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const double cu = u + 0.5 * kBin * du, cv = v + 0.5 * kBin * dv;
        cell.push_back({cu * c - cv * sn, cu * sn + cv * c});
      }
      b.bins.push_back(std::move(cell));
      for (long dv = -1; dv <= 1; ++dv) {
        for (long du = -1; du <= 1; ++du) {
          const std::pair<long, long> n{bv + dv, bu + du};
          const auto it = bins.find(n);
          if (it == bins.end() || it->second < 1e-4 || seen[n]) continue;
          seen[n] = true;
          stack.push_back(n);
        }
      }
    }
    blobs.push_back(b);
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& x, const Blob& y) { return x.area_m2 > y.area_m2; });
  return blobs;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: plan_breakdown SITE_DIR [--angle DEG] [--per-cell-angles] [--no-headland-passes] [--runs] [--unswept] [--dump FILE] [--png FILE]\n");
    return 2;
  }
  auto site = load_site(argv[1]);
  if (!site.ok()) {
    std::fprintf(stderr, "plan_breakdown: %s\n", site.error().c_str());
    return 1;
  }
  coverage::CoverageParams params;
  std::string png, dump;
  bool runs = false, unswept = false;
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
    } else if (std::strcmp(argv[i], "--dump") == 0 && i + 1 < argc) {
      dump = argv[++i];
    } else if (std::strcmp(argv[i], "--unswept") == 0) {
      unswept = true;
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
  const metrics::SpanSet swept = metrics::sweep_route(w, width, grid);
  const double planned = swept.intersect(a).area_m2();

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
        if (runs) std::printf("  headland over swept ground: (%.2f, %.2f) -> (%.2f, %.2f)\n", w[i - 1].p.x, w[i - 1].p.y, w[i].p.x, w[i].p.y);
      }
    }
    std::printf("  headland over swept ground (>= 80 %% of its bar): %.1f m\n", wasted);
  }
  // Unswept ground of A: blobs of at least 0.05 m², their cells outlined in the picture.
  std::vector<Ring> holes_left;
  if (unswept) {
    double small = 0.0;
    for (const Blob& b : unswept_blobs(a, swept)) {
      if (b.area_m2 < 0.05) {
        small += b.area_m2;
        continue;
      }
      std::printf("  unswept %5.2f m2 in (%.1f, %.1f) - (%.1f, %.1f)\n", b.area_m2, b.lo.x, b.lo.y, b.hi.x, b.hi.y);
      holes_left.insert(holes_left.end(), b.bins.begin(), b.bins.end());
    }
    std::printf("  unswept in blobs under 0.05 m2: %.2f m2\n", small);
  }
  if (!dump.empty()) {
    FILE* f = std::fopen(dump.c_str(), "w");
    if (f == nullptr) throw std::runtime_error("plan_breakdown: cannot write " + dump);
    auto ring = [&](const Ring& r) {
      std::fprintf(f, "[");
      for (std::size_t k = 0; k < r.size(); ++k) std::fprintf(f, "%s[%.4f,%.4f]", k ? "," : "", r[k].x, r[k].y);
      std::fprintf(f, "]");
    };
    std::fprintf(f, "{\"admissible\":[");
    for (std::size_t k = 0; k < prepared.admissible.size(); ++k) {
      std::fprintf(f, "%s{\"outer\":", k ? "," : "");
      ring(prepared.admissible[k].outer);
      std::fprintf(f, ",\"holes\":[");
      for (std::size_t h = 0; h < prepared.admissible[k].holes.size(); ++h) {
        if (h) std::fprintf(f, ",");
        ring(prepared.admissible[k].holes[h]);
      }
      std::fprintf(f, "]}");
    }
    std::fprintf(f, "],\"waypoints\":[");
    for (std::size_t i = 0; i < w.size(); ++i) {
      std::fprintf(f, "%s[%.4f,%.4f,%d,%d,%d,%u]", i ? "," : "", w[i].p.x, w[i].p.y, static_cast<int>(w[i].kind),
                   w[i].tool_on ? 1 : 0, w[i].needs_routing ? 1 : 0, w[i].swath_id);
    }
    std::fprintf(f, "]}\n");
    std::fclose(f);
  }
  if (!png.empty()) {
    render::Scene scene;
    scene.add_clusters(holes_left);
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
