#include "sim/camera/rear_camera_renderer.hpp"

#include <cstring>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace swath::sim {

namespace {
constexpr int kMarkerPx = 120;     // drawMarker resolution (6 cells of 20 px)
constexpr int kMarginPx = 30;      // white plate around the marker, a quarter of its size
constexpr double kWallHalfWidthM = 0.6, kWallHeightM = 0.8;
}  // namespace

struct RearCameraRenderer::Impl {
  exec::RearCamera camera;
  exec::DockGeometry dock;
  Pose2 dock_world;
  CameraNoise noise;
  cv::RNG rng;
  cv::Mat plate;   // marker on its white plate
  cv::Mat image, image_noisy, noise_buf;
  std::vector<std::uint8_t> out;
};

RearCameraRenderer::RearCameraRenderer(const exec::RearCamera& camera, const exec::DockGeometry& dock,
                                       const Pose2& dock_world, const CameraNoise& noise)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.camera = camera;
  m.dock = dock;
  m.dock_world = dock_world;
  m.noise = noise;
  m.rng = cv::RNG(noise.seed);
  cv::Mat marker;
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(dock.marker_dictionary), dock.marker_id,
                        kMarkerPx, marker, 1);
  m.plate = cv::Mat(kMarkerPx + 2 * kMarginPx, kMarkerPx + 2 * kMarginPx, CV_8UC1, cv::Scalar(235));
  cv::Mat dark;
  // Printed black is not zero and paper white is not 255.
  marker.convertTo(dark, CV_8UC1, (235.0 - 25.0) / 255.0, 25.0);
  dark.copyTo(m.plate(cv::Rect(kMarginPx, kMarginPx, kMarkerPx, kMarkerPx)));
  const auto& in = camera.intrinsics;
  m.image = cv::Mat(in.height, in.width, CV_8UC1);
  m.noise_buf = cv::Mat(2 * in.height, 2 * in.width, CV_16SC1);
  m.rng.fill(m.noise_buf, cv::RNG::NORMAL, 0.0, noise.noise_sigma);
  m.out.resize(static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height));
}

RearCameraRenderer::~RearCameraRenderer() = default;
int RearCameraRenderer::width() const { return impl_->camera.intrinsics.width; }
int RearCameraRenderer::height() const { return impl_->camera.intrinsics.height; }

const std::vector<std::uint8_t>& RearCameraRenderer::render(const Pose2& robot_true) {
  Impl& m = *impl_;
  const auto& in = m.camera.intrinsics;
  // Everything in the dock frame D.
  const Pose2 robot = exec::pose_relative(m.dock_world, robot_true);
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  const cv::Vec3d cam(robot.x_m + c * m.camera.x_m - s * m.camera.y_m,
                      robot.y_m + s * m.camera.x_m + c * m.camera.y_m, m.camera.z_m);
  const cv::Vec3d fwd(-c, -s, 0), right(-s, c, 0), down(0, 0, -1);  // looking backwards, level
  const double wall_x = -m.dock.marker_behind_plate_m;

  // Sky above the horizon, ground below (darker towards the camera), then the wall as a
  // polygon clipped to the space in front of the camera.
  for (int v = 0; v < in.height; ++v) {
    const double below = (v - in.cy_px) / in.fy_px;
    const double shade = below <= 0 ? 200.0 : std::max(60.0, 110.0 - 40.0 * below);
    m.image.row(v).setTo(cv::Scalar(shade));
  }
  auto to_cam = [&](const cv::Vec3d& p_d) {
    const cv::Vec3d q = p_d - cam;
    return cv::Vec3d(q.dot(right), q.dot(down), q.dot(fwd));
  };
  const cv::Vec3d wall_d[4] = {{wall_x, -kWallHalfWidthM, kWallHeightM}, {wall_x, kWallHalfWidthM, kWallHeightM},
                               {wall_x, kWallHalfWidthM, 0.0}, {wall_x, -kWallHalfWidthM, 0.0}};
  constexpr double kNear = 0.02;
  cv::Point poly[8];
  int count = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3d a = to_cam(wall_d[i]), b = to_cam(wall_d[(i + 1) % 4]);
    auto emit = [&](const cv::Vec3d& p) {
      poly[count++] = cv::Point(static_cast<int>(std::lround(in.fx_px * p[0] / p[2] + in.cx_px)),
                                static_cast<int>(std::lround(in.fy_px * p[1] / p[2] + in.cy_px)));
    };
    if (a[2] >= kNear) emit(a);
    if ((a[2] >= kNear) != (b[2] >= kNear)) emit(a + (b - a) * ((kNear - a[2]) / (b[2] - a[2])));
  }
  if (count >= 3) cv::fillConvexPoly(m.image, poly, count, cv::Scalar(145), cv::LINE_AA);

  // The plate's corners in D, projected; drawn only when all are well in front of the camera.
  const double half = 0.5 * m.dock.marker_size_m * (kMarkerPx + 2.0 * kMarginPx) / kMarkerPx;
  const double hz = m.dock.marker_height_m;
  const cv::Vec3d corners_d[4] = {{wall_x, -half, hz + half}, {wall_x, half, hz + half},
                                  {wall_x, half, hz - half}, {wall_x, -half, hz - half}};
  // A viewer facing the wall looks along -x_D, so image right is +y_D: top-left has the smaller y.
  cv::Point2f dst[4];
  bool visible = true;
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3d q = corners_d[i] - cam;
    const double z = q.dot(fwd);
    if (z < 0.03) {
      visible = false;
      break;
    }
    dst[i] = cv::Point2f(static_cast<float>(in.fx_px * q.dot(right) / z + in.cx_px),
                         static_cast<float>(in.fy_px * q.dot(down) / z + in.cy_px));
  }
  if (visible) {
    const float n = static_cast<float>(m.plate.cols);
    const cv::Point2f src[4] = {{0, 0}, {n, 0}, {n, n}, {0, n}};
    cv::warpPerspective(m.plate, m.image, cv::getPerspectiveTransform(src, dst), m.image.size(),
                        cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  }
  if (m.noise.blur_sigma_px > 0) cv::GaussianBlur(m.image, m.image, cv::Size(0, 0), m.noise.blur_sigma_px);
  if (m.noise.noise_sigma > 0) {
    // A window at a random offset into a larger noise field: fresh noise per frame, cheaply.
    const int ox = m.rng.uniform(0, in.width), oy = m.rng.uniform(0, in.height);
    cv::add(m.image, m.noise_buf(cv::Rect(ox, oy, in.width, in.height)), m.image_noisy, cv::noArray(), CV_8UC1);
    std::swap(m.image, m.image_noisy);
  }
  std::memcpy(m.out.data(), m.image.data, m.out.size());  // continuous: created whole
  return m.out;
}

}  // namespace swath::sim
