// The route: what the office hands the robot. This header is the in-memory form shared by
// the planner (which fills it), the route codec (route_codec.hpp, which turns it into the
// compact `.swr` bytes and back) and the executor (which drives it).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath {

enum class SegmentKind : std::uint8_t { swath = 0, link = 1, headland = 2, transit = 3 };

const char* to_string(SegmentKind kind);

// What lies beyond a boundary edge. soft: a grass edge, the paper's rule: the reference point may
// reach the edge and the tool overhang it. hard: a wall, fence, ditch or road: the reference
// point keeps the safety margin delta (>= the footprint radius) from it, as from an obstacle.
enum class EdgeKind : std::uint8_t { soft = 0, hard = 1 };

inline const char* to_string(EdgeKind kind) { return kind == EdgeKind::hard ? "hard" : "soft"; }

struct Waypoint {
  Point2 p;                 // local ENU, metres (stored as integer millimetres)
  double yaw_rad = 0.0;     // heading the robot should have here (stored in 1/10000 rad)
  SegmentKind kind = SegmentKind::swath;
  bool tool_on = false;
  // The straight link into this waypoint would cross a grown obstacle: the executor's planner
  // must route it through the admissible region instead of following the line.
  bool needs_routing = false;
  std::uint32_t swath_id = 0;  // 0 = not on a swath
};

// What the route was planned for (site.toml [robot]).
struct RobotParams {
  double working_width_m = 1.0;
  double swath_spacing_m = 0.9;
  double footprint_radius_m = 0.60;
  double safety_margin_m = 0.65;
  double nominal_speed_mps = 0.4;
};

struct Route {
  std::string site_name;
  GeoPoint origin;  // the local ENU frame's origin (WGS84)
  RobotParams robot;
  Ring boundary;                              // B, counter-clockwise
  // Kind of each boundary edge: boundary_edges[i] is the edge from boundary[i] to
  // boundary[(i + 1) % n]. Empty: every edge soft (a route without the edges section).
  std::vector<EdgeKind> boundary_edges;
  std::vector<Ring> obstacles;                // known obstacles as mapped (not buffered)
  std::vector<PolygonWithHoles> admissible;   // A (may have several components)
  Pose2 dock;     // contact plate centre; yaw = the direction the dock faces
  Pose2 staging;  // where docking starts; yaw = the robot's heading there (rear to the dock)
  std::vector<Waypoint> waypoints;
};

// The kind of boundary edge i (soft where the route carries no kinds).
inline EdgeKind boundary_edge_kind(const Route& route, std::size_t i) {
  return i < route.boundary_edges.size() ? route.boundary_edges[i] : EdgeKind::soft;
}

// A straight piece of a hard boundary edge.
struct EdgePiece {
  Point2 a;
  Point2 b;
};

// Where the robot may pass a hard edge: the ground within `lane_gate_m` of the dock lane's
// centre line (`lane`, may be empty) and within `dock_gate_m` of the segment from the dock to
// the staging pose. The hard edges less those gates are what the planner's costmap, the
// executor's geofence and stop zone and the simulator's breach count treat as a wall, so the
// four agree on where a footprint may touch an edge. A robot of footprint radius r centred
// anywhere in a lane of half width w clears the wall when lane_gate_m = w + r, and a robot
// within r of the dock's approach when dock_gate_m = 2 r.
struct EdgeGates {
  std::span<const Point2> lane;
  double lane_gate_m = 0.0;
  double dock_gate_m = 0.0;
};

// The route's hard boundary edges less the gates, in boundary order. Construction time only
// (allocates); an empty result when the route has no hard edge.
std::vector<EdgePiece> hard_edge_pieces(const Route& route, const EdgeGates& gates);

// Identifies a route's content (the codec defines how it is computed, formats/README.md);
// checkpoints and logs carry it so a resume point is never applied to another route.
using PlanHash = std::uint64_t;

}  // namespace swath
