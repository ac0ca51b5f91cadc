// An executor-level test rig: the real Executor over a SEQPACKET CAN pair to the base-firmware
// emulator, a simple differential-drive vehicle, the simulator's GNSS byte emitter, an empty
// LiDAR and the rendered rear camera. Small routes so a whole mission runs in seconds.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "executor/app/executor.hpp"
#include "executor/app/robot_config.hpp"
#include "executor/dock_marker/aruco_detector.hpp"
#include "executor/mission/goals/kinematic_world.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"
#include "sim/camera/rear_camera_renderer.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/sensors/gnss_emitter.hpp"
#include "sim/vehicle/diff_drive.hpp"

namespace swath::exec::testing {

// A 3-swath field, 10 m long, with the dock beside it.
inline Route small_route() {
  Route r = nav::testkit::boustrophedon({3.0, 2.0}, 10.0, 3, 0.9, 0.5, 3.0);
  r.origin = {47.0, 8.0, 400.0};
  r.dock = {1.0, 5.6, 0.0};  // facing +x, wall at x = 0.7
  r.staging = pose_compose(docked_pose(r.dock, DockGeometry{}), {0.70, 0.0, 0.0});
  return r;
}

struct Recorder : MissionLogSink {
  std::vector<std::pair<std::string, std::string>> records;  // all but the periodic topics
  std::size_t writes = 0;
  void write(std::string_view topic, double, std::string_view json) override {
    ++writes;
    if (topic != "/estimate/pose" && topic != "/cmd_vel") records.emplace_back(topic, json);
  }
};

class Rig {
 public:
  explicit Rig(Route r, double battery_capacity_ah = 20.0, PlanHash hash = 0xC0FFEE)
      : route(std::move(r)), hash(hash) {
    dock::install_aruco_detector();
    char tmpl[] = "/tmp/swath-exec-XXXXXX";
    state_dir = ::mkdtemp(tmpl);
    auto [a, b] = fw::SeqpacketTransport::make_pair([this] { return static_cast<std::int64_t>(t * 1e6); });
    exec_end = std::move(a);
    base_end = std::move(b);
    fw::BaseEmulatorConfig bc;
    bc.battery_capacity_ah = battery_capacity_ah;
    base = std::make_unique<fw::BaseEmulator>(*base_end, bc);
    vehicle = std::make_unique<sim::DiffDrive>(docked_pose(route.dock, config.docking.geometry),
                                               config.localization.track_width_m, scenario.vehicle, 7);
    gnss = std::make_unique<sim::GnssEmitter>(LocalFrame(route.origin), scenario.gnss, sim::Antennas{}, 11);
    camera = std::make_unique<sim::RearCameraRenderer>(config.docking.camera, config.docking.geometry, route.dock);
    boot();
  }
  ~Rig() {
    executor.reset();
    std::filesystem::remove_all(state_dir);
  }
  // A new executor process from the same state directory (a reboot of the robot computer).
  void boot(PlanHash with = 0) {
    executor.reset();
    executor = std::make_unique<Executor>(route, with ? with : hash, config, *exec_end, state_dir, &log);
  }

  // Runs until `stop` holds or `max_s` of simulated time passed; `each` runs every 0.05 s.
  bool run(const std::function<bool()>& stop, double max_s, const std::function<void()>& each = {}) {
    const double end = t + max_s;
    while (t < end) {
      for (int i = 0; i < 5; ++i) physics();
      if (tick % 2 == 0) sensors();
      const long before = allocations ? allocations() : 0;
      executor->step(t);
      if (allocations) step_allocations += allocations() - before;
      executor->flush_log();  // the sink's own allocations are outside the control step
      ++tick;
      states.push_back(executor->status().state);
      if (each) each();
      if (stop()) return true;
    }
    return false;
  }
  const ExecutorStatus& status() const { return executor->status(); }
  bool charging_contact() const {
    const Pose2 rel = pose_relative(docked_pose(route.dock, config.docking.geometry), vehicle->pose());
    return std::abs(rel.x_m) < 0.03 && std::abs(rel.y_m) < 0.03 && std::abs(rel.yaw_rad) < 5.0 * M_PI / 180.0;
  }

  Route route;
  PlanHash hash;
  RobotConfig config;
  sim::Scenario scenario;
  std::filesystem::path state_dir;
  double t = 0.0;
  long tick = 0;
  std::unique_ptr<fw::SeqpacketTransport> exec_end, base_end;
  std::unique_ptr<fw::BaseEmulator> base;
  std::unique_ptr<sim::DiffDrive> vehicle;
  std::unique_ptr<sim::GnssEmitter> gnss;
  std::unique_ptr<sim::RearCameraRenderer> camera;
  std::unique_ptr<Executor> executor;
  Recorder log;
  std::vector<MissionState> states;
  long (*allocations)() = nullptr;  // set to count heap allocations inside the executor's calls
  long step_allocations = 0;
  // Returns a test adds to each open-field scan (body frame of the reference point), given the
  // true pose: an obstacle placed in the world.
  std::function<void(const Pose2& truth, std::vector<LidarPoint>& extra)> lidar_extra;

 private:
  void physics() {
    t += 0.01;
    base->step(t);
    vehicle->step(0.01, base->left_speed_mps(), base->right_speed_mps());
    base->set_charger_contact(charging_contact());
  }
  void sensors() {
    bytes.clear();
    gnss->emit(t, vehicle->pose(), vehicle->speed_mps(), scenario, bytes);
    // An open field: every beam without a return (and what a test adds).
    for (std::size_t i = 0; i < beams.size(); ++i) {
      const double a = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(beams.size());
      beams[i] = {static_cast<float>(10.0 * std::cos(a)), static_cast<float>(10.0 * std::sin(a)), 0.5f, false};
    }
    scan_points.assign(beams.begin(), beams.end());
    if (lidar_extra) lidar_extra(vehicle->pose(), scan_points);
    const long before = allocations ? allocations() : 0;
    executor->on_gnss_bytes(t, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    executor->on_lidar(LidarScan{t, scan_points});
    if (allocations) step_allocations += allocations() - before;
    if (executor->status().camera_wanted) {
      const auto& px = camera->render(vehicle->pose());
      executor->on_camera(GrayImage{t, camera->width(), camera->height(), px});
    }
  }
  std::string bytes;
  std::vector<LidarPoint> beams = std::vector<LidarPoint>(360);
  std::vector<LidarPoint> scan_points;
};

}  // namespace swath::exec::testing
