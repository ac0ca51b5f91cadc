#include "sim/runner/lockstep.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "executor/app/executor.hpp"
#include "executor/dock_marker/dock_geometry.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/candump_log.hpp"
#include "firmware_bridge/fault_injection.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"
#include "formats/geo/local_frame.hpp"
#include "formats/gnss/gnss_parser.hpp"
#include "formats/mcap/mcap.hpp"
#include "sim/camera/rear_camera_renderer.hpp"
#include "sim/runner/can_log_transport.hpp"
#include "sim/runner/config_view.hpp"
#include "sim/runner/mcap_sink.hpp"
#include "sim/sensors/gnss_emitter.hpp"
#include "sim/sensors/lidar_model.hpp"
#include "sim/vehicle/diff_drive.hpp"
#include "sim/world/world.hpp"

namespace swath::sim {
namespace {

std::string fmt(const char* f, double a, double b, double c, double d = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

bool terminal(exec::MissionState s) {
  return s == exec::MissionState::finished || s == exec::MissionState::failed;
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::string to_json(const SimStats& s) {
  nlohmann::json j{
      {"mission_success", s.mission_success},
      {"final_state", s.final_state},
      {"end_reason", s.end_reason},
      {"duration_s", s.duration_s},
      {"sim_time_s", s.sim_time_s},
      {"route_length_m", s.route_length_m},
      {"executed_length_m", s.executed_length_m},
      {"time_optimal_s", s.time_optimal_s},
      {"goals_total", s.goals_total},
      {"goals_reached", s.goals_reached},
      {"goals_deferred", s.goals_deferred},
      {"goals_dropped", s.goals_dropped},
      {"recoveries", s.recoveries},
      {"dockings", s.dockings},
      {"battery_returns", s.battery_returns},
      {"reboots", s.reboots},
      {"min_obstacle_clearance_m", s.min_obstacle_clearance_m},
      {"min_pedestrian_clearance_m", std::isfinite(s.min_pedestrian_clearance_m) ? nlohmann::json(s.min_pedestrian_clearance_m) : nlohmann::json()},
      {"pedestrian_contacts_moving", s.pedestrian_contacts_moving},
      {"geofence_breaches", s.geofence_breaches},
      {"min_boundary_margin_m", s.min_boundary_margin_m},
      {"pose_rmse_m", s.pose_rmse_m},
      {"heading_rmse_deg", s.heading_rmse_deg},
      {"max_pose_error_m", s.max_pose_error_m},
      {"sim_wall_s", s.sim_wall_s},
      {"realtime_factor", s.realtime_factor},
      {"sim_cpu_s", s.sim_cpu_s},
      {"realtime_factor_cpu", s.realtime_factor_cpu},
      {"exec_cycle_mean_us", s.exec_cycle_mean_us},
      {"exec_cycle_max_us", s.exec_cycle_max_us},
      {"min_soc", s.min_soc},
      {"gnss_fixed_fraction", s.gnss_fixed_fraction},
      {"can_frames", s.can_frames},
  };
  return j.dump(2);
}

SimStats run_lockstep(const DecodedRoute& decoded, const exec::RobotConfig& config,
                      const LockstepOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_s();
  const Route& route = decoded.route;
  const Scenario& sc = opt.scenario;
  const ConfigView cv = view_of(config);
  std::filesystem::create_directories(opt.out_dir);

  SimStats st;
  st.route_length_m = route_length_m(route.waypoints);
  st.time_optimal_s = time_optimal_s(route.waypoints, cv.limits);
  const double time_limit_s = opt.time_limit_s > 0.0 ? opt.time_limit_s
                              : sc.time_limit_s > 0.0 ? sc.time_limit_s
                                                      : 4.0 * st.time_optimal_s + 4.0 * 3600.0;

  // Time is the simulator's: every transport timestamp follows it.
  double t = 0.0;
  const fw::Clock clock = [&t] { return static_cast<std::int64_t>(std::llround(t * 1e6)); };
  auto [exec_end, base_end] = fw::SeqpacketTransport::make_pair(clock);
  if (!exec_end || !base_end) throw std::runtime_error("socketpair(AF_UNIX, SOCK_SEQPACKET) failed");
  fw::FaultConfig fault_cfg;
  fault_cfg.on_send = true;
  fault_cfg.on_receive = true;
  fw::FaultInjectingTransport base_faults(*base_end, sc.seed ^ 0xCA17u, fault_cfg);
  std::unique_ptr<fw::CandumpWriter> can_log;
  if (opt.write_can_log) {
    std::string err;
    can_log = fw::CandumpWriter::open((opt.out_dir / "can.log").string(), "vcan0", &err);
    if (!can_log) throw std::runtime_error((opt.out_dir / "can.log").string() + ": " + err);
  }
  CanLogTransport base_link(base_faults, can_log.get());
  fw::BaseEmulatorConfig bc;
  bc.wheel_radius_m = cv.wheel_radius_m;  // encoders count at the configured radius
  bc.ticks_per_rev = cv.ticks_per_rev;
  bc.initial_soc = sc.initial_soc;
  if (sc.battery_capacity_ah > 0.0) bc.battery_capacity_ah = sc.battery_capacity_ah;
  if (sc.charge_current_a > 0.0) bc.charge_current_a = sc.charge_current_a;
  fw::BaseEmulator base(base_link, bc);

  World world(route, sc);
  const exec::DockGeometry dock_geometry;
  const Pose2 docked = exec::docked_pose(route.dock, dock_geometry);
  DiffDrive vehicle(docked, cv.track_m, sc.vehicle, sc.seed * 7919u + 1u);
  GnssEmitter gnss(LocalFrame(route.origin), sc.gnss, cv.antennas, sc.seed * 7919u + 2u);
  LidarModel lidar(world, cv.lidar, sc.seed * 7919u + 3u);
  RearCameraRenderer camera(exec::RearCamera{}, dock_geometry, route.dock, CameraNoise{4.0, 0.9, sc.seed});

  mcap::Writer log;
  if (opt.write_mcap && !log.open(opt.out_dir / "mission.mcap", {.profile = "", .library = "swath-sim"}))
    throw std::runtime_error(log.error());
  McapSink sink(log);
  exec::MissionLogSink* sink_ptr = opt.write_mcap ? &sink : nullptr;
  const std::filesystem::path state_dir = opt.out_dir / "state";
  std::filesystem::remove_all(state_dir);
  std::filesystem::create_directories(state_dir);
  auto executor = std::make_unique<exec::Executor>(route, decoded.plan_hash, config, *exec_end,
                                                   state_dir, sink_ptr);

  const LocalFrame frame(route.origin);
  const double footprint_m = route.robot.footprint_radius_m;
  const int gnss_every = static_cast<int>(std::lround(GnssEmitter::kPeriod_s / opt.physics_dt_s));
  const int exec_every = static_cast<int>(std::lround(opt.exec_period_s / opt.physics_dt_s));
  std::string gnss_bytes;
  gnss::GnssParser observer;  // reads the same bytes the executor gets, for the sensor topics
  struct Seen : gnss::GnssSink {
    gnss::Gga gga;
    gnss::UniHeading heading;
    double sigma_m = 0.02;
    bool fresh_fix = false, fresh_heading = false;
    void on_gga(const gnss::Gga& g) override {
      gga = g;
      fresh_fix = true;
    }
    void on_gst(const gnss::Gst& g) override { sigma_m = std::max(g.sigma_lat_m, g.sigma_lon_m); }
    void on_uniheading(const gnss::UniHeading& h) override {
      heading = h;
      fresh_heading = true;
    }
  } seen;
  std::vector<bool> reboot_done(sc.faults.size(), false), soc_done(sc.faults.size(), false);
  double first_motion_s = -1.0, last_motion_s = 0.0;
  double err2 = 0.0, yaw2 = 0.0, cycle_sum = 0.0;
  std::uint64_t err_n = 0, cycles = 0;
  bool outside = false;
  st.min_obstacle_clearance_m = INFINITY;
  st.min_boundary_margin_m = INFINITY;
  st.min_pedestrian_clearance_m = INFINITY;
  exec::MissionState prev_state = exec::MissionState::idle;
  double next_progress_s = 60.0;
  double safety_stop_since = -1.0;

  for (std::int64_t k = 0;; ++k) {
    t = static_cast<double>(k) * opt.physics_dt_s;
    if (t > time_limit_s) {
      st.end_reason = "time limit";
      break;
    }
    // Faults that act on the links and the base.
    fw::FaultConfig fc = fault_cfg;
    if (const Fault* f = sc.active(FaultKind::can_frame_loss, t)) fc.drop_fraction = f->value;
    fc.silence = sc.active(FaultKind::can_silence, t) != nullptr;
    base_faults.set_config(fc);
    for (std::size_t i = 0; i < sc.faults.size(); ++i) {
      const Fault& f = sc.faults[i];
      if (t < f.start_s) continue;
      if (f.kind == FaultKind::low_battery && !soc_done[i]) {
        base.set_soc(f.value);
        soc_done[i] = true;
      }
      if (f.kind == FaultKind::executor_reboot && !reboot_done[i]) {
        // Power cycle of the robot computer: a new executor from the same checkpoint folder.
        executor.reset();
        executor = std::make_unique<exec::Executor>(route, decoded.plan_hash, config, *exec_end,
                                                    state_dir, sink_ptr);
        reboot_done[i] = true;
        ++st.reboots;
      }
    }

    base.step(t);
    vehicle.step(opt.physics_dt_s, base.left_speed_mps(), base.right_speed_mps());
    const Pose2 truth = vehicle.pose();
    // Charger contacts mate when the robot sits on the plate (as in the docking trials).
    const Pose2 rel = exec::pose_relative(docked, truth);
    base.set_charger_contact(std::abs(rel.x_m) < 0.03 && std::abs(rel.y_m) < 0.03 &&
                             std::abs(rel.yaw_rad) < 5.0 * M_PI / 180.0);
    if (std::abs(vehicle.speed_mps()) > 0.01 || std::abs(vehicle.yaw_rate_radps()) > 0.02) {
      if (first_motion_s < 0.0) first_motion_s = t;
      last_motion_s = t;
    }

    if (k % gnss_every == 0) {
      gnss_bytes.clear();
      gnss.emit(t, truth, vehicle.speed_mps(), sc, gnss_bytes);
      if (!gnss_bytes.empty())
        executor->on_gnss_bytes(t, std::span(reinterpret_cast<const std::uint8_t*>(gnss_bytes.data()),
                                             gnss_bytes.size()));
      if (!sc.active(FaultKind::lidar_dropout, t)) {
        const auto points = lidar.scan(t, truth);
        executor->on_lidar(exec::LidarScan{t, points});
      }
      if (executor->status().camera_wanted) {
        const auto& px = camera.render(truth);
        executor->on_camera(exec::GrayImage{t, camera.width(), camera.height(), px});
      }
      // Safety and truth bookkeeping at 10 Hz.
      const double clear = world.clearance_m(truth.position(), t, 5.0, false) - footprint_m;
      st.min_obstacle_clearance_m = std::min(st.min_obstacle_clearance_m, clear);
      for (const Walker& w : world.walkers()) {
        const double c = distance(truth.position(), w.position(t)) - w.radius_m - footprint_m;
        st.min_pedestrian_clearance_m = std::min(st.min_pedestrian_clearance_m, c);
        if (c < 0.0 && std::abs(vehicle.speed_mps()) > 0.05) ++st.pedestrian_contacts_moving;
      }
      const double margin = world.boundary_margin_m(truth.position());
      st.min_boundary_margin_m = std::min(st.min_boundary_margin_m, margin);
      if (margin < 0.0 && !outside) ++st.geofence_breaches;
      outside = margin < 0.0;
      st.min_soc = std::min(st.min_soc, base.soc());
      if (opt.write_mcap) {
        const char* tool = base.tool_on() ? "true" : "false";
        log.write_json("/truth/pose", t,
                       fmt(R"({"x":%.4f,"y":%.4f,"yaw":%.5f)", truth.x_m, truth.y_m, truth.yaw_rad) +
                           R"(,"tool":)" + tool + "}");
        // What the robot itself could log: the fixes and yaw it parsed, its wheel travel.
        const double m_per_tick = 2.0 * M_PI * bc.wheel_radius_m / bc.ticks_per_rev;
        log.write_json("/sensors/odom", t,
                       fmt(R"({"left_m":%.5f,"right_m":%.5f)", static_cast<double>(base.left_ticks()) * m_per_tick,
                           static_cast<double>(base.right_ticks()) * m_per_tick, 0.0) +
                           R"(,"tool":)" + tool + "}");
        seen.fresh_fix = seen.fresh_heading = false;
        observer.feed(std::span(reinterpret_cast<const std::uint8_t*>(gnss_bytes.data()), gnss_bytes.size()), seen);
        if (seen.fresh_fix && seen.gga.quality != gnss::FixQuality::none) {
          const Point2 p = frame.to_local(seen.gga.lat_deg, seen.gga.lon_deg);
          log.write_json("/sensors/gnss", t,
                         fmt(R"({"x":%.4f,"y":%.4f,"q":%.0f,"sigma":%.4f})", p.x, p.y,
                             static_cast<double>(seen.gga.quality), seen.sigma_m));
        }
        if (seen.fresh_heading && seen.heading.solution == gnss::HeadingSolution::computed &&
            seen.heading.heading_sigma_deg > 0.0) {
          log.write_json("/sensors/heading", t,
                         fmt(R"({"yaw":%.6f,"sigma":%.6f})", yaw_from_heading_deg(seen.heading.heading_deg),
                             seen.heading.heading_sigma_deg * M_PI / 180.0, 0.0));
        }
      }
    }

    if (k % exec_every == 0) {
      executor->step(t);
      const exec::ExecutorStatus& s = executor->status();
      cycle_sum += s.last_cycle_us;
      st.exec_cycle_max_us = std::max(st.exec_cycle_max_us, s.last_cycle_us);
      ++cycles;
      if (first_motion_s >= 0.0) {
        const double e = distance(s.pose_estimate.position(), truth.position());
        const double ey = wrap_angle_rad(s.pose_estimate.yaw_rad - truth.yaw_rad);
        err2 += e * e;
        yaw2 += ey * ey;
        ++err_n;
        st.max_pose_error_m = std::max(st.max_pose_error_m, e);
      }
      // A return to the dock with goals left is a return to charge (the final one is not).
      if (s.state == exec::MissionState::returning_to_dock && prev_state != s.state &&
          prev_state != exec::MissionState::docking && s.goals_reached + s.goals_dropped < s.goals_total)
        ++st.battery_returns;
      prev_state = s.state;
      if (opt.write_mcap && k % (2 * exec_every) == 0) {
        log.write_json("/sim/estimate", t,
                       fmt(R"({"x":%.4f,"y":%.4f,"yaw":%.5f,"sigma":%.4f)", s.pose_estimate.x_m,
                           s.pose_estimate.y_m, s.pose_estimate.yaw_rad, s.pose_sigma_m) +
                           (s.tool_on ? R"(,"tool":true})" : R"(,"tool":false})"));
      }
      if (terminal(s.state)) {
        st.end_reason = to_string(s.state);
        break;
      }
      // A safety stop that never clears ends the run: the robot stopped safely.
      if (s.state == exec::MissionState::safety_stop) {
        if (safety_stop_since < 0.0) safety_stop_since = t;
        if (t - safety_stop_since > 120.0) {
          st.end_reason = "safety stop held for 120 s";
          break;
        }
      } else {
        safety_stop_since = -1.0;
      }
    }
    if (opt.progress && t >= next_progress_s) {
      const auto& s = executor->status();
      std::fprintf(stderr, "swath-sim: t %6.0f s  %-17s goals %u/%u  soc %.2f\n", t,
                   exec::to_string(s.state), s.goals_reached, s.goals_total, base.soc());
      next_progress_s += 60.0;
    }
  }

  const exec::ExecutorStatus& s = executor->status();
  st.final_state = exec::to_string(s.state);
  st.mission_success = s.state == exec::MissionState::finished && s.goals_reached + s.goals_dropped >= s.goals_total;
  st.sim_time_s = t;
  st.duration_s = first_motion_s >= 0.0 ? last_motion_s - first_motion_s : 0.0;
  st.executed_length_m = vehicle.distance_m();
  st.goals_total = s.goals_total;
  st.goals_reached = s.goals_reached;
  st.goals_deferred = s.goals_deferred;
  st.goals_dropped = s.goals_dropped;
  st.recoveries = s.recoveries;
  st.dockings = s.dockings;
  st.pose_rmse_m = err_n ? std::sqrt(err2 / static_cast<double>(err_n)) : 0.0;
  st.heading_rmse_deg = err_n ? std::sqrt(yaw2 / static_cast<double>(err_n)) * 180.0 / M_PI : 0.0;
  st.exec_cycle_mean_us = cycles ? cycle_sum / static_cast<double>(cycles) : 0.0;
  const double total = gnss.time_in(GnssFix::fixed) + gnss.time_in(GnssFix::float_) +
                       gnss.time_in(GnssFix::single) + gnss.time_in(GnssFix::none);
  st.gnss_fixed_fraction = total > 0.0 ? gnss.time_in(GnssFix::fixed) / total : 0.0;
  st.can_frames = can_log ? can_log->lines() : 0;
  if (!std::isfinite(st.min_obstacle_clearance_m)) st.min_obstacle_clearance_m = 5.0 - footprint_m;
  st.sim_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  st.realtime_factor = st.sim_wall_s > 0.0 ? st.sim_time_s / st.sim_wall_s : 0.0;
  st.sim_cpu_s = process_cpu_s() - cpu0;
  st.realtime_factor_cpu = st.sim_cpu_s > 0.0 ? st.sim_time_s / st.sim_cpu_s : 0.0;
  executor.reset();
  if (opt.write_mcap) {
    log.write_json("/sim/stats", t, to_json(st));
    if (!log.close()) throw std::runtime_error(log.error());
  }
  if (can_log) can_log->flush();
  std::ofstream raw(opt.out_dir / "sim_raw.json");
  raw << to_json(st) << "\n";
  if (!raw) throw std::runtime_error((opt.out_dir / "sim_raw.json").string() + ": write failed");
  return st;
}

}  // namespace swath::sim
