// WGS84 <-> a site's local east-north-up frame, exact (through ECEF, no map projection), so
// there are no UTM zone edges and no projection scale error.
#pragma once

#include "formats/geo/geometry.hpp"

namespace swath {

struct Enu {
  double east_m = 0.0;
  double north_m = 0.0;
  double up_m = 0.0;
};

struct Ecef {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
};

Ecef geodetic_to_ecef(const GeoPoint& g);
// Closed form (Heikkinen 1982 / Zhu 1994): exact to well under a millimetre near the surface.
GeoPoint ecef_to_geodetic(const Ecef& e);

class LocalFrame {
 public:
  explicit LocalFrame(const GeoPoint& origin);
  const GeoPoint& origin() const { return origin_; }
  Enu to_enu(const GeoPoint& g) const;
  GeoPoint to_geo(const Enu& e) const;
  // Planar shorthand: altitude taken as the origin's.
  Point2 to_local(double lat_deg, double lon_deg) const;
  GeoPoint to_geo(Point2 p) const;

 private:
  GeoPoint origin_;
  Ecef origin_ecef_;
  double sin_lat_, cos_lat_, sin_lon_, cos_lon_;
};

}  // namespace swath
