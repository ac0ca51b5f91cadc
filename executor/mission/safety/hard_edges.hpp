// The boundary's hard edges (a wall, fence, ditch or road, formats/route: EdgeKind::hard) as the
// geofence and the simulator judge them: by the footprint, not the reference point. Built once
// per route; overlap_m neither allocates nor throws (it runs in every control cycle).
#pragma once

#include <span>
#include <vector>

#include "formats/geo/geometry.hpp"
#include "formats/route/route.hpp"

namespace swath::exec {

class HardEdgeFence {
 public:
  HardEdgeFence() = default;
  // The route's hard edges for a round footprint of `footprint_radius_m` about the reference
  // point, less the gates (formats/route: hard_edge_pieces) of the dock lane `lane_path` of
  // half width `lane_half_width_m` and of the dock's approach (contact plate to staging pose):
  // the site puts the dock where it stands, often with its back to a wall or beyond a fence,
  // and the robot must be able to reach it. A reference point within the footprint radius of
  // the dock's approach is exempt as a whole.
  HardEdgeFence(const Route& route, double footprint_radius_m, std::span<const Point2> lane_path = {},
                double lane_half_width_m = 0.0);
  bool empty() const { return !any_hard_; }
  // How far the footprint about p reaches past the nearest hard edge, metres: negative is its
  // clearance from every hard edge, positive an overlap (a reference point outside the
  // boundary with a wall the nearest part of it counts the whole footprint plus its
  // distance; outside through a gate only the walls' distance counts). -infinity
  // without hard edges or within the dock's approach.
  double overlap_m(Point2 p) const;
  // Points every `spacing_m` along the hard edges (gates left out) within `reach_m` of
  // `centre`, world frame, written to `out` (the count returned; stops when `out` is full),
  // leaving out those within `reach_m` of the dock's approach. point_capacity(spacing_m)
  // points always fit.
  std::size_t points_near(Point2 centre, double reach_m, double spacing_m, std::span<Point2> out) const;
  // How many points points_near can write at `spacing_m`: every hard edge sampled whole.
  std::size_t point_capacity(double spacing_m) const;
  // The hard edges less the gates.
  std::span<const EdgePiece> pieces() const { return pieces_; }

 private:
  Ring boundary_;
  std::vector<EdgePiece> pieces_;
  Point2 dock_;
  Point2 staging_;
  double footprint_radius_m_ = 0.0;
  bool any_hard_ = false;
};

}  // namespace swath::exec
