#include "planner/coverage/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <stdexcept>
#include <string>

#include "planner/coverage/order.hpp"
#include "planner/coverage/raster.hpp"
#include "planner/coverage/region_index.hpp"

namespace swath::coverage {
namespace {

double bbox_area(const RegionIndex& index) {
  const Point2 d = index.max_corner() - index.min_corner();
  return std::max(d.x * d.y, 1.0);
}

// The visiting order of a cell's n lines for the chosen pattern (F2C's names).
std::vector<int> pattern(Order order, int n) {
  std::vector<int> idx;
  if (order == Order::snake) {
    for (int i = 0; i < n; i += 2) idx.push_back(i);
    for (int i = (n % 2 == 0) ? n - 1 : n - 2; i > 0; i -= 2) idx.push_back(i);
  } else if (order == Order::spiral) {
    for (int lo = 0, hi = n - 1; lo <= hi; ++lo, --hi) {
      idx.push_back(lo);
      if (hi != lo) idx.push_back(hi);
    }
  } else {
    for (int i = 0; i < n; ++i) idx.push_back(i);
  }
  return idx;
}

Item cell_item(const SwathLayout& layout, const Cell& cell, Order order) {
  Item item;
  const int n = static_cast<int>(cell.intervals.size());
  const std::vector<int> seq = pattern(order, n);
  for (bool from_last : {false, true}) {
    for (bool first_left_to_right : {true, false}) {
      std::vector<Piece> pieces;
      for (std::size_t k = 0; k < seq.size(); ++k) {
        const int t = from_last ? n - 1 - seq[k] : seq[k];
        const Interval& in = cell.intervals[static_cast<std::size_t>(t)];
        const double v = layout.lines[static_cast<std::size_t>(cell.first_line + t)].v_m;
        Point2 a = to_world(layout.angle_rad, in.u0, v), b = to_world(layout.angle_rad, in.u1, v);
        if ((k % 2 == 0) != first_left_to_right) std::swap(a, b);
        pieces.push_back({{a, b}, SegmentKind::swath});
      }
      item.variants.push_back(std::move(pieces));
    }
  }
  return item;
}

Item loop_item(const Loop& loop) {
  Item item;
  const std::size_t n = loop.ring.size();
  const std::size_t starts = std::min<std::size_t>(8, n);
  for (std::size_t s = 0; s < starts; ++s) {
    const std::size_t k0 = s * n / starts;
    Piece p{{}, SegmentKind::headland};
    for (std::size_t k = 0; k <= n; ++k) p.points.push_back(loop.ring[(k0 + k) % n]);
    item.variants.push_back({std::move(p)});
  }
  return item;
}

// Memoised obstacle-aware transition cost: straight when the segment stays in A, else the
// grid router's shortest path; unreachable pairs cost a large penalty on top of the distance.
class TransitionCost {
 public:
  TransitionCost(const RegionIndex& index, const GridRouter& router) : index_(index), router_(router) {}
  double operator()(Point2 a, Point2 b) {
    const Key k = a.x < b.x || (a.x == b.x && a.y <= b.y) ? Key{a.x, a.y, b.x, b.y} : Key{b.x, b.y, a.x, a.y};
    const auto it = memo_.find(k);
    if (it != memo_.end()) return it->second;
    double c = distance(a, b);
    if (c > 1e-9 && !index_.segment_inside(a, b)) {
      const auto r = router_.cost(a, b);
      c = r ? std::max(*r, c) : c + 1.0e4;
    }
    memo_.emplace(k, c);
    return c;
  }

 private:
  using Key = std::array<double, 4>;
  const RegionIndex& index_;
  const GridRouter& router_;
  std::map<Key, double> memo_;
};

bool same_run(const Waypoint& a, const Waypoint& b) {
  return a.kind == b.kind && a.swath_id == b.swath_id && a.needs_routing == b.needs_routing &&
         a.tool_on == b.tool_on;
}

void set_yaws(std::vector<Waypoint>& w) {
  for (std::size_t i = 1; i < w.size(); ++i) {
    const Point2 d = w[i].p - w[i - 1].p;
    w[i].yaw_rad = norm(d) > 1e-9 ? std::atan2(d.y, d.x) : w[i - 1].yaw_rad;
  }
}

}  // namespace

std::vector<Waypoint> resample_route(const std::vector<Waypoint>& route, const ResampleParams& params) {
  if (route.empty()) return {};
  std::vector<Waypoint> out{route.front()};
  std::size_t i = 1;
  while (i < route.size()) {
    std::size_t j = i;
    while (j + 1 < route.size() && same_run(route[i], route[j + 1])) ++j;
    const Waypoint attrs = route[i];
    if (attrs.needs_routing) {
      for (std::size_t k = i; k <= j; ++k) out.push_back(route[k]);
    } else {
      std::vector<Point2> pts{out.back().p};
      for (std::size_t k = i; k <= j; ++k) pts.push_back(route[k].p);
      std::vector<Point2> r = resample(pts, params);
      // Algorithm 1 may drop a run's last point when it is within d_min of the previous one;
      // the junction to the next run is kept where it is.
      if (distance(r.back(), pts.back()) > 0.0) {
        if (r.size() > 1) {
          r.back() = pts.back();
        } else {
          r.push_back(pts.back());
        }
      }
      for (std::size_t k = 1; k < r.size(); ++k) {
        Waypoint w = attrs;
        w.p = r[k];
        out.push_back(w);
      }
    }
    i = j + 1;
  }
  set_yaws(out);
  return out;
}

CoverageResult plan_coverage(const std::vector<PolygonWithHoles>& admissible, const Pose2& staging,
                             const CoverageParams& params) {
  const double w = params.working_width_m, ds = params.swath_spacing_m;
  if (!(w > 0.0) || !(ds > 0.0) || ds > w) {
    throw std::invalid_argument("coverage: need 0 < swath_spacing_m <= working_width_m, got spacing " +
                                std::to_string(ds) + " and width " + std::to_string(w));
  }
  const RegionIndex index(admissible);
  const double area = bbox_area(index);
  // With headland passes the band within w of ∂A is cut by them; without, the tool edge runs
  // along ∂A.
  const double inset = params.headland_passes ? w : 0.5 * w;
  // Swath ends may stop short of that by as much as the turn-in-place disks (radius w/2, one
  // every d_s at the swath ends) still close: sqrt((w/2)^2 - (d_s/2)^2).
  const double end_trim = params.headland_passes ? std::sqrt(std::max(0.0, 0.25 * (w * w - ds * ds))) : 0.0;

  CoverageResult result;
  result.swath_angle_rad = params.angle_rad ? *params.angle_rad
                                            : choose_angle(admissible, ds, w, inset, params.objective);
  SwathLayout layout = layout_swaths(admissible, result.swath_angle_rad, ds, w, inset);
  for (SwathLine& line : layout.lines) {
    for (Interval& in : line.intervals) {
      if (in.u1 - in.u0 > 2.0 * end_trim + 0.2) {
        in.u0 += end_trim;
        in.u1 -= end_trim;
      }
    }
  }
  const std::vector<Cell> cells = decompose(layout);
  result.cells = static_cast<int>(cells.size());

  std::vector<Item> items;
  for (const Cell& c : cells) items.push_back(cell_item(layout, c, params.order));

  std::vector<Piece> prefix;  // the outer headland loop nearest the staging pose, driven first
  if (params.headland_passes) {
    const double cell = std::clamp(std::sqrt(area / 3.0e6), 0.05, 0.25);
    std::vector<Loop> loops = offset_loops(admissible, 0.5 * w, cell);
    result.headland_loops = static_cast<int>(loops.size());
    std::size_t first = loops.size();
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_vertex = 0;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      if (loops[i].around_hole) continue;
      for (std::size_t k = 0; k < loops[i].ring.size(); ++k) {
        const double d = distance(loops[i].ring[k], staging.position());
        if (d < best) {
          best = d;
          first = i;
          best_vertex = k;
        }
      }
    }
    for (std::size_t i = 0; i < loops.size(); ++i) {
      if (i != first) items.push_back(loop_item(loops[i]));
    }
    if (first < loops.size()) {
      Piece p{{}, SegmentKind::headland};
      const Ring& r = loops[first].ring;
      for (std::size_t k = 0; k <= r.size(); ++k) p.points.push_back(r[(best_vertex + k) % r.size()]);
      prefix.push_back(std::move(p));
    }
  }
  if (items.empty() && prefix.empty()) {
    throw std::invalid_argument("coverage: the admissible region leaves no room for a swath or a headland pass "
                                "(narrower than the working width " + std::to_string(w) + " m?)");
  }

  const GridRouter router(index, std::clamp(std::sqrt(area / 4.0e5), 0.2, 1.0));
  TransitionCost cost(index, router);
  const CostFn cost_fn = [&](Point2 a, Point2 b) { return cost(a, b); };
  const Point2 home = staging.position();
  const Point2 start = prefix.empty() ? home : prefix.back().points.back();
  const std::vector<Visit> tour = order_items(items, start, home, cost_fn);

  std::vector<Piece> sequence = prefix;
  for (const Visit& v : tour) {
    for (Piece& p : pieces_of(items[v.item], v)) sequence.push_back(std::move(p));
  }

  // Assemble: transit, pieces joined by straight links, transit home.
  std::vector<Waypoint> route;
  route.push_back({home, staging.yaw_rad, SegmentKind::transit, false, false, 0});
  const int home_outside = index.contains(home) ? 0 : 1;
  auto connect = [&](Point2 to, SegmentKind kind, std::uint32_t id) {
    const Point2 from = route.back().p;
    if (distance(from, to) < 1e-9) return;
    Waypoint wp{to, 0.0, kind, kind == SegmentKind::link, false, id};
    if (kind == SegmentKind::link) {
      wp.needs_routing = !index.segment_inside(from, to);
    } else {
      // A transit leaves or enters A once when the staging pose is outside it; any other
      // crossing means an obstacle is in the way.
      wp.needs_routing = index.crossings(from, to) > home_outside;
    }
    route.push_back(wp);
  };
  std::uint32_t next_id = 1;
  bool first_piece = true;
  for (const Piece& p : sequence) {
    const std::uint32_t id = p.kind == SegmentKind::swath ? next_id++ : 0;
    connect(p.points.front(), first_piece ? SegmentKind::transit : SegmentKind::link, id);
    first_piece = false;
    for (std::size_t k = 1; k < p.points.size(); ++k) {
      route.push_back({p.points[k], 0.0, p.kind, true, false, id});
    }
  }
  connect(home, SegmentKind::transit, 0);
  result.swaths = static_cast<int>(next_id - 1);

  result.waypoints = resample_route(route, params.resample);
  for (std::size_t i = 1; i < result.waypoints.size(); ++i) {
    const Waypoint& a = result.waypoints[i - 1];
    const Waypoint& b = result.waypoints[i];
    const double straight = distance(a.p, b.p);
    double driven = straight;
    if (b.needs_routing) {
      if (b.kind == SegmentKind::link) ++result.flagged_links;
      const auto detour = router.cost(a.p, b.p);
      if (detour) driven = std::max(*detour, straight);
    }
    if (b.kind == SegmentKind::transit) {
      result.transit_length_m += driven;
    } else {
      result.straight_length_m += straight;
      result.route_length_m += driven;
    }
  }
  return result;
}

}  // namespace swath::coverage
