// A lower bound on the time to drive a route under the controller's limits: the robot must
// cover the route's length (rest to rest, trapezoid at v_max, a_max) and turn through its
// total heading change (trapezoid at w_max, alpha_max); it may do both at once, so the bound is
// the larger of the two. Real runs are slower (curvature regulation, approach scaling, stops);
// the gap is what sim.json's time_optimal_s makes visible. (Stopping and turning in place at
// every sharp vertex would not be a bound: the controller rounds corners.)
#pragma once

#include <span>

#include "formats/route/route.hpp"

namespace swath::sim {

struct MotionLimits {
  double v_max_mps = 0.5;
  double a_max_mps2 = 0.5;
  double w_max_radps = 1.0;
  double alpha_max_radps2 = 1.5;
};

// Time for a rest-to-rest move of `distance` under a trapezoidal profile.
double trapezoid_time_s(double distance, double v_max, double a_max);
double time_optimal_s(std::span<const Waypoint> route, const MotionLimits& limits);
double route_length_m(std::span<const Waypoint> route);

}  // namespace swath::sim
