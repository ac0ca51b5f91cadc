// Sensor intake: wheel odometry from the base's encoders, the battery verdict, the LiDAR scan
// (kept for the local costmap, its near hits for the stop zone) and rear-camera marker detections.
#include <algorithm>
#include <cmath>

#include "executor/app/executor_impl.hpp"

namespace swath::exec {

void Executor::Impl::integrate_odometry(double t_s) {
  const fw::EncoderState& e = base.encoders();
  if (e.samples == last_samples) return;
  last_samples = e.samples;
  loc.on_wheel_ticks(t_s, e.base_time_s, e.left_ticks, e.right_ticks);
  if (have_ticks) {
    const auto& lc = cfg.localization;
    const double m_per_tick = 2.0 * M_PI * lc.wheel_radius_m / lc.ticks_per_rev;
    const double dl = static_cast<double>(e.left_ticks - last_l) * m_per_tick;
    const double dr = static_cast<double>(e.right_ticks - last_r) * m_per_tick;
    const double d = 0.5 * (dl + dr), dth = (dr - dl) / lc.track_width_m;
    odom_ = pose_compose(odom_, {d * std::cos(0.5 * dth), d * std::sin(0.5 * dth), dth});
  }
  have_ticks = true;
  last_l = e.left_ticks;
  last_r = e.right_ticks;
}

void Executor::Impl::update_battery(double t_s) {
  if (!base.battery_fresh(t_s)) return;  // keep the last verdict while the stream is silent
  const double soc = base.battery().soc;
  if (soc < cfg.battery.low_soc) battery_ok = false;
  if (soc >= cfg.battery.resume_soc) battery_ok = true;
}

void Executor::Impl::update_local_costmap(double t_s) {
  if (scan_new) {
    local.update(t_s, pose_, std::span<const LidarPoint>(scan.data(), scan_n));
    // Looked up with the pose the scan was placed with, so each hit finds the cell it marked.
    near_since_s.resize(near_hits.size());  // within the reserved capacity
    local.occupied_near_since_s(pose_, near_hits, near_since_s);
    scan_new = false;
  } else {
    local.move_to(pose_);
  }
}

void Executor::Impl::take_lidar(const LidarScan& in) {
  const std::size_t n = std::min(in.points.size(), scan.size());
  std::copy_n(in.points.begin(), n, scan.begin());
  scan_n = n;
  scan_new = true;
  last_lidar_s = in.t_s;
  const auto& lc = cfg.local_costmap;
  const double reach2 = stop_reach_m * stop_reach_m;
  near_hits.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const LidarPoint& p = scan[i];
    if (!p.hit || p.z_m < lc.min_obstacle_z_m || p.z_m > lc.max_obstacle_z_m) continue;
    const Point2 q{static_cast<double>(p.x_m), static_cast<double>(p.y_m)};
    if (dot(q, q) < reach2) near_hits.push_back(q);  // within the reserved capacity
  }
}

void Executor::Impl::take_camera(const GrayImage& image) {
  if (!detector || !status.camera_wanted) return;
  MarkerObservation obs;
  if (detector->detect(image.t_s, image.width, image.height, image.pixels, obs, docking.yaw_prior_in_dock(odom_))) {
    marker = obs;
    marker_new = true;
  }
}

}  // namespace swath::exec
