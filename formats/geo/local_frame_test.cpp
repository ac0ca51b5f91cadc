#include "formats/geo/local_frame.hpp"

#include <gtest/gtest.h>

namespace swath {
namespace {

// Published vector (e.g. Bowring / standard geodesy texts): the WGS84 point at lat 0, lon 0,
// h 0 is ECEF (a, 0, 0); the north pole at h 0 is (0, 0, b).
TEST(Geodesy, EcefReferencePoints) {
  const Ecef eq = geodetic_to_ecef({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x_m, 6378137.0, 1e-6);
  EXPECT_NEAR(eq.y_m, 0.0, 1e-6);
  EXPECT_NEAR(eq.z_m, 0.0, 1e-6);
  const Ecef pole = geodetic_to_ecef({90.0, 0.0, 0.0});
  EXPECT_NEAR(pole.z_m, 6356752.314245, 1e-5);
  // lat 45, lon 45, h 0 (cross-checked against GeographicLib's Geocentric).
  const Ecef p = geodetic_to_ecef({45.0, 45.0, 0.0});
  EXPECT_NEAR(p.x_m, 3194419.145061, 1e-5);
  EXPECT_NEAR(p.y_m, 3194419.145061, 1e-5);
  EXPECT_NEAR(p.z_m, 4487348.408866, 1e-5);
}

TEST(Geodesy, EcefRoundTripSubMillimetre) {
  for (double lat = -89.0; lat <= 89.0; lat += 7.3) {
    for (double lon = -179.0; lon <= 179.0; lon += 23.1) {
      for (double h : {-100.0, 0.0, 120.0, 5000.0}) {
        const GeoPoint g = ecef_to_geodetic(geodetic_to_ecef({lat, lon, h}));
        EXPECT_NEAR(g.lat_deg, lat, 1e-9);
        EXPECT_NEAR(g.lon_deg, lon, 1e-9);
        EXPECT_NEAR(g.alt_m, h, 1e-4);
      }
    }
  }
}

TEST(LocalFrame, OneArcSecondNorthAtMilan) {
  const LocalFrame f({45.48, 9.23, 120.0});
  const Enu e = f.to_enu({45.48 + 1.0 / 3600.0, 9.23, 120.0});
  EXPECT_NEAR(e.east_m, 0.0, 1e-6);
  // Meridian radius of curvature M = a(1-e²)/(1-e² sin²φ)^1.5 at 45.48°: one arc second is
  // M·π/648000 ≈ 30.87 m (plus a negligible curvature drop in "up").
  EXPECT_NEAR(e.north_m, 30.870, 0.01);
  EXPECT_LT(e.up_m, 0.0);
}

TEST(LocalFrame, PlanarRoundTrip) {
  const LocalFrame f({45.480008066, 9.231950023, 120.0});
  for (double x = -500; x <= 500; x += 125) {
    for (double y = -500; y <= 500; y += 125) {
      const GeoPoint g = f.to_geo(Point2{x, y});
      const Point2 back = f.to_local(g.lat_deg, g.lon_deg);
      EXPECT_NEAR(back.x, x, 1e-3);
      EXPECT_NEAR(back.y, y, 1e-3);
    }
  }
}

}  // namespace
}  // namespace swath
