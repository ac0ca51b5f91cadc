// Path handling for the Regulated Pure Pursuit controller: where the robot is on the path, the
// corners ahead of it, the look-ahead distance the path's curves allow, the carrot at that
// distance and the curvature of the arc to it. Pure functions over a span of points: nothing
// here allocates or throws. Every function taking a PathProjection expects a path of at least
// 2 points and the projection project_onto_path made of it.
#pragma once

#include <cstddef>
#include <span>

#include "formats/geo/geometry.hpp"

namespace swath::nav {

// Two path points this close are the same vertex: far below any path's point spacing (a few
// cm at the least), far above the rounding of coordinates a few hundred metres from the origin.
inline constexpr double kSameVertexTolerance_m = 1e-3;

// The robot's nearest point on the path, searched segment by segment.
struct PathProjection {
  std::size_t segment = 0;   // the nearest point lies on points[segment] → points[segment + 1]
  Point2 point;              // the nearest point
  double remaining_m = 0.0;  // arc length from it to the path's end
};

// The nearest point of `points` (at least 2) to `position`, by a search over all segments: the
// path is rebuilt from the robot's position every cycle, so a global search over its few
// dozen points is cheap and never jumps back. The first of equally near segments wins.
PathProjection project_onto_path(std::span<const Point2> points, Point2 position);

// Whether one of `points` is `vertex` (within kSameVertexTolerance_m).
bool path_has_vertex(std::span<const Point2> points, Point2 vertex);

// A planned corner ahead of the robot: a vertex whose heading change exceeds the corner angle.
struct CornerAhead {
  std::size_t vertex = 0;  // index into the path; 0 = no corner ahead
  double distance_m = 0.0;  // arc length from the projection to the vertex
  double turn_rad = 0.0;    // signed heading change at the vertex (left positive)
};

// The first corner ahead of `at` turning more than corner_angle_rad. Vertices up to and
// including `turned_vertex` (the corner turned at last) do not count again, however the
// nearest point moves while the robot turns (a hairpin's next segment runs back beside the
// one before it). A robot within reach_m past a corner's vertex (so nearer to the next
// segment) still has that corner ahead, at distance 0.
CornerAhead find_corner_ahead(std::span<const Point2> points, const PathProjection& at,
                              Point2 turned_vertex, double corner_angle_rad, double reach_m);

// The look-ahead distance shortened on tight curves: pure pursuit on an arc of radius R with
// look-ahead L runs R − √(R² − L²) ≈ L²/2R inside it, so L ≤ √(2·R·max_corner_cut_m), for
// each vertex within the look-ahead (the curvature of the circle through it and its two
// neighbours). A corner is not rounded, so only the curves before `corner_vertex` (0 = none)
// count. Never below min_lookahead_m.
double curve_limited_lookahead(std::span<const Point2> points, const PathProjection& at,
                               double lookahead_m, std::size_t corner_vertex,
                               double max_corner_cut_m, double min_lookahead_m);

// The carrot: the point at arc length lookahead_m ahead of the projection. Past the path's
// end it is extended along the last segment, so it stays ahead of the robot and the
// curvature stays bounded; past a corner (corner.vertex ≠ 0) it is extended along the segment
// into the corner instead, so the robot drives straight onto the vertex.
Point2 carrot_at(std::span<const Point2> points, const PathProjection& at, const CornerAhead& corner,
                 double lookahead_m);

// `point` in the frame of `pose` (x forward, y to the left).
Point2 to_robot_frame(const Pose2& pose, Point2 point);

// Curvature (1/m, left positive) of the arc from the robot, tangent to its heading, through
// `carrot` given in the robot's frame: 2·y/d². 0 for a carrot on the robot.
double pursuit_curvature_1pm(Point2 carrot_in_robot_frame);

}  // namespace swath::nav
