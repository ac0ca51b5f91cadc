#include "executor/dock_marker/aruco_detector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace swath::dock {

struct ArucoDockDetector::Impl {
  exec::RearCamera camera;
  exec::DockGeometry dock;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> params;
  cv::Mat K, dist;
  std::vector<cv::Point3f> object;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
};

ArucoDockDetector::ArucoDockDetector(const exec::RearCamera& camera, const exec::DockGeometry& dock)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.camera = camera;
  m.dock = dock;
  m.dictionary = cv::aruco::getPredefinedDictionary(dock.marker_dictionary);
  m.params = cv::aruco::DetectorParameters::create();
  // Sub-pixel corners: the last centimetres of the approach need millimetre-level pose.
  m.params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // Two threshold scales instead of three: the marker sits on a white plate, so a mid-size
  // window separates it at every range of the approach; detection time matters at 10 Hz on
  // the robot's small CPU.
  m.params->adaptiveThreshWinSizeMin = 7;
  m.params->adaptiveThreshWinSizeMax = 17;
  m.params->adaptiveThreshWinSizeStep = 10;
  const auto& in = camera.intrinsics;
  m.K = (cv::Mat_<double>(3, 3) << in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  m.dist = (cv::Mat_<double>(1, 5) << in.k1, in.k2, in.p1, in.p2, in.k3);
  const float h = static_cast<float>(dock.marker_size_m / 2);
  // solvePnP IPPE_SQUARE's required corner order (that of detectMarkers).
  m.object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
}

ArucoDockDetector::~ArucoDockDetector() = default;

namespace {
// The mirror pose counts as a rival only while its reprojection error is within this factor of
// the best one's (in the trials the right pose's error is 0.02–0.2 px; a clearly wrong mirror
// is 3–20 times worse, a truly ambiguous pair within 1.3 times).
constexpr double kMirrorErrorRatio = 2.0;

Pose2 robot_in_dock(const ArucoDockDetector::Impl& m, const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  // The camera in the marker frame M (x right, y up, z out of the wall).
  const cv::Vec3d p = -(R.t() * tvec);
  const cv::Vec3d axis(R(2, 0), R(2, 1), R(2, 2));  // the optical axis in M
  // M to the dock frame D: x_D = z_M, y_D = x_M, z_D = y_M; the marker centre is at
  // (-marker_behind_plate, 0, marker_height) in D.
  const double cam_x = -m.dock.marker_behind_plate_m + p[2];
  const double cam_y = p[0];
  const double yaw = wrap_angle_rad(std::atan2(axis[0], axis[2]) + M_PI);  // it looks backwards
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {cam_x - (c * m.camera.x_m - s * m.camera.y_m), cam_y - (s * m.camera.x_m + c * m.camera.y_m), yaw};
}
}  // namespace

bool ArucoDockDetector::detect(double t_s, int width, int height, std::span<const std::uint8_t> pixels,
                               exec::MarkerObservation& out, double yaw_prior_rad) {
  Impl& m = *impl_;
  if (width <= 0 || height <= 0 || pixels.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return false;
  }
  const cv::Mat image(height, width, CV_8UC1, const_cast<std::uint8_t*>(pixels.data()));
  m.ids.clear();
  m.corners.clear();
  cv::aruco::detectMarkers(image, m.dictionary, m.corners, m.ids, m.params, m.rejected);
  std::size_t k = m.ids.size();
  for (std::size_t i = 0; i < m.ids.size(); ++i) {
    if (m.ids[i] == m.dock.marker_id) k = i;
  }
  if (k == m.ids.size()) return false;
  // A small square far away can have two poses that fit about equally well (the IPPE ambiguity,
  // a mirror tilt about the vertical): then take the one nearer the heading prior. Only then: when
  // the reprojection errors tell them apart, the prior must not overrule the image, or a prior a
  // few degrees off keeps picking the mirror pose and confirms itself (seen in the docking trials:
  // 0.05 px against 0.37 px, the mirror chosen for 4 s, the approach lined up on a wrong axis).
  std::vector<cv::Mat> rvecs, tvecs;
  std::vector<double> errors;
  cv::solvePnPGeneric(m.object, m.corners[k], m.K, m.dist, rvecs, tvecs, false,
                      cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(), cv::noArray(), errors);
  if (rvecs.empty()) return false;
  const bool ambiguous = errors.size() < 2 || std::max(errors[0], errors[1]) < kMirrorErrorRatio * std::min(errors[0], errors[1]);
  bool have = false;
  double best_score = 0.0;
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    const Pose2 pose = robot_in_dock(m, cv::Vec3d(rvecs[i]), cv::Vec3d(tvecs[i]));
    double score = errors.size() > i ? errors[i] : 0.0;
    if (ambiguous && std::isfinite(yaw_prior_rad)) score = std::abs(wrap_angle_rad(pose.yaw_rad - yaw_prior_rad));
    if (!have || score < best_score) {
      have = true;
      best_score = score;
      out.robot_in_dock = pose;
      const cv::Vec3d t(tvecs[i]);
      out.range_m = cv::norm(t);
      out.marker_x_m = t[0];
      out.marker_y_m = t[1];
      out.marker_z_m = t[2];
    }
  }
  out.t_s = t_s;
  const double yaw = out.robot_in_dock.yaw_rad;
  return std::isfinite(out.robot_in_dock.x_m) && std::isfinite(out.robot_in_dock.y_m) &&
         std::isfinite(yaw);
}

std::unique_ptr<exec::MarkerDetector> make_aruco_detector(const exec::RearCamera& camera,
                                                         const exec::DockGeometry& dock) {
  return std::make_unique<ArucoDockDetector>(camera, dock);
}

}  // namespace swath::dock
