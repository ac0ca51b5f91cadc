// Geofence breaches on the true trajectory, counted by the kind of boundary edge crossed: where
// the executor's geofence failed. A soft edge is breached as before, by the reference point
// beyond the geofence margin outside the boundary and the dock lane; a hard edge (wall, fence,
// ditch, road) by the true footprint crossing it, outside the dock lane and the dock's approach
// (where the executor's geofence lets the footprint reach the edge too).
#pragma once

#include <cstdint>

#include "executor/mission/safety/hard_edges.hpp"
#include "executor/mission/safety/safety_monitor.hpp"
#include "formats/route/route.hpp"

namespace swath::sim {

class BreachCounter {
 public:
  BreachCounter(const Route& route, exec::Corridor lane, double geofence_margin_m);
  // One true position and its signed distance to the true boundary (positive inside). A breach
  // counts once when it begins; a footprint across a hard edge is a hard breach only, even when
  // the reference point then goes on beyond the margin.
  void observe(Point2 truth, double boundary_margin_m);
  std::uint32_t soft() const { return soft_; }
  std::uint32_t hard() const { return hard_; }
  std::uint32_t total() const { return soft_ + hard_; }

 private:
  exec::HardEdgeFence fence_;
  exec::Corridor lane_;
  double geofence_margin_m_;
  bool outside_ = false;
  bool over_hard_ = false;
  std::uint32_t soft_ = 0;
  std::uint32_t hard_ = 0;
};

}  // namespace swath::sim
