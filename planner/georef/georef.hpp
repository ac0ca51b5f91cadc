// Georeferencing of a site plan (paper Sect. 4.1): obstacle contours from the grey image, and a
// robust similarity transform (rotation, one scale, translation) from control points that maps
// (u, -v) pixels onto local (east, north) metres. No OpenCV types here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath::georef {

struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, 0 = black
};

// Throws std::runtime_error naming the file if it is missing, unreadable or not an image.
GreyImage load_grey_image(const std::filesystem::path& file);

struct PixelObstacle {
  Ring outer;               // pixel coordinates (u right, v down; pixel centres at integers)
  std::size_t holes = 0;    // enclosed background regions (filled: the robot cannot reach them)
  double hole_area_px2 = 0.0;
};

// Dark (grey < threshold) 4-connected regions. Outlines run on the pixel boundary (the cracks
// between dark and light pixels, then Douglas-Peucker within `tolerance_px`), so a 3 px pile
// keeps its 3 x 3 px area instead of shrinking by half a pixel all round. Rings come back
// clockwise in (u, v), i.e. counter-clockwise in (u, -v).
std::vector<PixelObstacle> extract_obstacles(const GreyImage& image, int threshold = 128,
                                             double tolerance_px = 1.5);

struct ControlPoint {
  std::string id;
  double u_px = 0.0;
  double v_px = 0.0;
  Point2 world;  // local metres
};

// `id,u,v,lat,lon` with '#' comment lines. Returns lat/lon in world.y/world.x (degrees); the
// caller converts to local metres. Throws naming the file and line.
std::vector<ControlPoint> read_control_points_csv(const std::filesystem::path& file);

// east = a*u' - b*v' + tx, north = b*u' + a*v' + ty with (u', v') = (u, -v).
struct Similarity {
  double a = 1.0, b = 0.0, tx = 0.0, ty = 0.0;
  Point2 apply(double u_px, double v_px) const {
    const double up = u_px, vp = -v_px;
    return {a * up - b * vp + tx, b * up + a * vp + ty};
  }
  double scale_m_per_px() const { return std::hypot(a, b); }
  double rotation_rad() const { return std::atan2(b, a); }
};

struct FitOptions {
  double click_sigma_px = 1.0;     // clicks are good to about a pixel
  double min_inlier_tol_m = 0.05;  // survey error floor
  double min_scale_m_per_px = 1e-4;
  double max_scale_m_per_px = 10.0;
};

struct FitResult {
  Similarity transform;
  std::vector<bool> inlier;          // per input point
  std::vector<double> residual_m;    // per input point, against the final fit
  std::vector<double> loo_residual_m;  // per inlier: against the fit without that point
  double rms_m = 0.0;                // inliers
  double tolerance_m = 0.0;          // inlier threshold used
  std::vector<std::string> warnings;
};

// All-pairs RANSAC (every pair of points defines a similarity), largest consensus wins, ties
// by lower RMS; least-squares refit on the inliers. `what` names the source in errors.
// Throws std::runtime_error for < 2 points, duplicate pixel or world positions, all points
// collinear (3 or more), an implausible scale, or < 2 inliers.
FitResult fit_similarity(const std::vector<ControlPoint>& points, const std::string& what,
                         const FitOptions& options = {});

}  // namespace swath::georef
