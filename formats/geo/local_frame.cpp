#include "formats/geo/local_frame.hpp"

#include <cmath>

namespace swath {
namespace {
constexpr double kA = 6378137.0;                 // WGS84 semi-major axis
constexpr double kF = 1.0 / 298.257223563;       // WGS84 flattening
constexpr double kB = kA * (1.0 - kF);
constexpr double kE2 = kF * (2.0 - kF);          // first eccentricity squared
constexpr double kEp2 = (kA * kA - kB * kB) / (kB * kB);
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Ecef geodetic_to_ecef(const GeoPoint& g) {
  const double lat = g.lat_deg * kDeg, lon = g.lon_deg * kDeg;
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = kA / std::sqrt(1.0 - kE2 * s * s);
  return {(n + g.alt_m) * c * std::cos(lon), (n + g.alt_m) * c * std::sin(lon),
          (n * (1.0 - kE2) + g.alt_m) * s};
}

GeoPoint ecef_to_geodetic(const Ecef& e) {
  const double p = std::hypot(e.x_m, e.y_m);
  const double z = e.z_m;
  const double f = 54.0 * kB * kB * z * z;
  const double g = p * p + (1.0 - kE2) * z * z - kE2 * (kA * kA - kB * kB);
  const double c = kE2 * kE2 * f * p * p / (g * g * g);
  const double s = std::cbrt(1.0 + c + std::sqrt(c * c + 2.0 * c));
  const double k = s + 1.0 + 1.0 / s;
  const double pp = f / (3.0 * k * k * g * g);
  const double q = std::sqrt(1.0 + 2.0 * kE2 * kE2 * pp);
  const double r0 = -(pp * kE2 * p) / (1.0 + q) +
                    std::sqrt(0.5 * kA * kA * (1.0 + 1.0 / q) -
                              pp * (1.0 - kE2) * z * z / (q * (1.0 + q)) - 0.5 * pp * p * p);
  const double u = std::hypot(p - kE2 * r0, z);
  const double v = std::sqrt((p - kE2 * r0) * (p - kE2 * r0) + (1.0 - kE2) * z * z);
  const double z0 = kB * kB * z / (kA * v);
  GeoPoint out;
  out.alt_m = u * (1.0 - kB * kB / (kA * v));
  out.lat_deg = std::atan((z + kEp2 * z0) / p) / kDeg;
  out.lon_deg = std::atan2(e.y_m, e.x_m) / kDeg;
  return out;
}

LocalFrame::LocalFrame(const GeoPoint& origin)
    : origin_(origin),
      origin_ecef_(geodetic_to_ecef(origin)),
      sin_lat_(std::sin(origin.lat_deg * kDeg)),
      cos_lat_(std::cos(origin.lat_deg * kDeg)),
      sin_lon_(std::sin(origin.lon_deg * kDeg)),
      cos_lon_(std::cos(origin.lon_deg * kDeg)) {}

Enu LocalFrame::to_enu(const GeoPoint& g) const {
  const Ecef e = geodetic_to_ecef(g);
  const double dx = e.x_m - origin_ecef_.x_m, dy = e.y_m - origin_ecef_.y_m,
               dz = e.z_m - origin_ecef_.z_m;
  return {-sin_lon_ * dx + cos_lon_ * dy,
          -sin_lat_ * cos_lon_ * dx - sin_lat_ * sin_lon_ * dy + cos_lat_ * dz,
          cos_lat_ * cos_lon_ * dx + cos_lat_ * sin_lon_ * dy + sin_lat_ * dz};
}

GeoPoint LocalFrame::to_geo(const Enu& l) const {
  const double dx = -sin_lon_ * l.east_m - sin_lat_ * cos_lon_ * l.north_m + cos_lat_ * cos_lon_ * l.up_m;
  const double dy = cos_lon_ * l.east_m - sin_lat_ * sin_lon_ * l.north_m + cos_lat_ * sin_lon_ * l.up_m;
  const double dz = cos_lat_ * l.north_m + sin_lat_ * l.up_m;
  return ecef_to_geodetic({origin_ecef_.x_m + dx, origin_ecef_.y_m + dy, origin_ecef_.z_m + dz});
}

Point2 LocalFrame::to_local(double lat_deg, double lon_deg) const {
  const Enu e = to_enu({lat_deg, lon_deg, origin_.alt_m});
  return {e.east_m, e.north_m};
}

GeoPoint LocalFrame::to_geo(Point2 p) const {
  // The point on the tangent plane lies slightly above the ellipsoid; dropping "up" after the
  // inverse keeps lat/lon exact for the horizontal position the planner works with.
  GeoPoint g = to_geo(Enu{p.x, p.y, 0.0});
  g.alt_m = origin_.alt_m;
  return g;
}

}  // namespace swath
