// Routes for tests and benchmarks, built deterministically.
#pragma once

#include "formats/route/route.hpp"

namespace swath::testing {

// A small site with everything a route can carry: obstacles, a holed admissible region,
// all segment kinds, needs_routing, headings that are not the segment direction.
Route sample_route();

// A boustrophedon of `length_m` total at `step_m` between waypoints on swaths of `swath_m`,
// swaths `spacing_m` apart, joined by 180-degree headland turns (radius spacing/2) sampled
// at the same step; heading along the path, tool on on the swaths.
Route boustrophedon_route(double length_m, double step_m, double swath_m, double spacing_m);

// Rotates every waypoint (position and heading) by `angle_rad` about the origin, then shifts
// it by `offset`: a planner's swaths run along the field, not along east.
void rotate_waypoints(Route& route, double angle_rad, Point2 offset);

}  // namespace swath::testing
