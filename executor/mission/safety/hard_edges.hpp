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
  // point. The dock's approach (contact plate to staging pose, widened by the footprint) is
  // exempt: the site puts the dock where it stands, often with its back to a wall, and the
  // robot must be able to reach it.
  HardEdgeFence(const Route& route, double footprint_radius_m);
  bool empty() const { return !any_hard_; }
  // How far the footprint about p reaches past the nearest hard edge, metres: negative is its
  // clearance from every hard edge, positive an overlap (a reference point outside the
  // boundary across a hard edge counts the whole footprint plus its distance). -infinity
  // without hard edges or within the dock's approach.
  double overlap_m(Point2 p) const;
  // Points every `spacing_m` along the hard edges within `reach_m` of `centre`, world frame,
  // written to `out` (the count returned; stops when `out` is full), leaving out those within
  // `reach_m` of the dock's approach. point_capacity(spacing_m) points always fit.
  std::size_t points_near(Point2 centre, double reach_m, double spacing_m, std::span<Point2> out) const;
  // How many points points_near can write at `spacing_m`: every hard edge sampled whole.
  std::size_t point_capacity(double spacing_m) const;

 private:
  Ring boundary_;
  std::vector<bool> hard_;  // per edge i: boundary_[i] -> boundary_[i + 1]
  Point2 dock_;
  Point2 staging_;
  double footprint_radius_m_ = 0.0;
  bool any_hard_ = false;
};

}  // namespace swath::exec
