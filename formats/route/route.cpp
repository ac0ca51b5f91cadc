#include "formats/route/route.hpp"

#include <algorithm>
#include <cmath>

namespace swath {

const char* to_string(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::swath: return "swath";
    case SegmentKind::link: return "link";
    case SegmentKind::headland: return "headland";
    case SegmentKind::transit: return "transit";
  }
  return "unknown";
}

namespace {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

// The parameters t in [0, 1] of a + t (b - a) within `reach_m` of the segment [p, q]. The
// distance to a segment is convex along a line, so the set is one interval: its minimum by
// golden-section search, its ends by bisection on either side.
bool near_interval(Point2 a, Point2 b, Point2 p, Point2 q, double reach_m, Interval& out) {
  auto f = [&](double t) { return point_segment_distance(a + t * (b - a), p, q); };
  constexpr double kGolden = 0.6180339887498949;
  constexpr int kIterations = 60;
  double lo = 0.0, hi = 1.0;
  for (int k = 0; k < kIterations; ++k) {
    const double m1 = hi - kGolden * (hi - lo), m2 = lo + kGolden * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double t_min = 0.5 * (lo + hi);
  if (f(t_min) > reach_m) return false;
  auto crossing = [&](double inside, double outside) {
    if (f(outside) <= reach_m) return outside;
    for (int k = 0; k < kIterations; ++k) {
      const double mid = 0.5 * (inside + outside);
      (f(mid) <= reach_m ? inside : outside) = mid;
    }
    return inside;
  };
  out = {crossing(t_min, 0.0), crossing(t_min, 1.0)};
  return true;
}

// [0, 1] less the union of `gates`, as pieces of edge a -> b.
void append_pieces(Point2 a, Point2 b, std::vector<Interval>& gates, std::vector<EdgePiece>& out) {
  std::sort(gates.begin(), gates.end(), [](const Interval& x, const Interval& y) { return x.lo < y.lo; });
  constexpr double kMinPiece = 1e-9;
  double from = 0.0;
  for (const Interval& g : gates) {
    if (g.lo > from + kMinPiece) out.push_back({a + from * (b - a), a + g.lo * (b - a)});
    from = std::max(from, g.hi);
  }
  if (from < 1.0 - kMinPiece) out.push_back({a + from * (b - a), b});
}

}  // namespace

std::vector<EdgePiece> hard_edge_pieces(const Route& route, const EdgeGates& gates) {
  std::vector<EdgePiece> out;
  const std::size_t n = route.boundary.size();
  if (n < 3) return out;
  std::vector<Interval> cut;
  for (std::size_t i = 0; i < n; ++i) {
    if (boundary_edge_kind(route, i) != EdgeKind::hard) continue;
    const Point2 a = route.boundary[i], b = route.boundary[(i + 1) % n];
    cut.clear();
    Interval g;
    if (gates.dock_gate_m > 0.0 &&
        near_interval(a, b, route.dock.position(), route.staging.position(), gates.dock_gate_m, g)) {
      cut.push_back(g);
    }
    for (std::size_t k = 0; gates.lane_gate_m > 0.0 && k < gates.lane.size(); ++k) {
      const Point2 p = gates.lane[k], q = gates.lane[k + 1 < gates.lane.size() ? k + 1 : k];
      if (near_interval(a, b, p, q, gates.lane_gate_m, g)) cut.push_back(g);
    }
    append_pieces(a, b, cut, out);
  }
  return out;
}

}  // namespace swath
