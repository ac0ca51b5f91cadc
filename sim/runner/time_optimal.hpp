// A lower bound on the time to drive a route: straight runs between sharp vertices with a
// trapezoidal speed profile (v_max, a_max), a stop and an in-place turn (w_max, alpha_max) at
// every vertex sharper than `stop_turn_rad`, and no slowdown at gentler vertices. Real runs
// are slower (curvature regulation, approach scaling, goal pruning); the gap is what
// sim.json's time_optimal_s makes visible.
#pragma once

#include <span>

#include "formats/route/route.hpp"

namespace swath::sim {

struct MotionLimits {
  double v_max_mps = 0.5;
  double a_max_mps2 = 0.5;
  double w_max_radps = 1.0;
  double alpha_max_radps2 = 1.5;
  double stop_turn_rad = 0.35;  // ~20 deg
};

// Time for a rest-to-rest move of `distance` under a trapezoidal profile.
double trapezoid_time_s(double distance, double v_max, double a_max);
double time_optimal_s(std::span<const Waypoint> route, const MotionLimits& limits);
double route_length_m(std::span<const Waypoint> route);

}  // namespace swath::sim
