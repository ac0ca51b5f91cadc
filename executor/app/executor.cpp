#include "executor/app/executor.hpp"

#include <time.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "executor/app/checkpoint_writer.hpp"
#include "executor/app/robot_config.hpp"
#include "executor/mission/checkpoint/checkpoint.hpp"
#include "executor/mission/recovery/recovery_motions.hpp"
#include "formats/geo/local_frame.hpp"

namespace swath::exec {

const char* to_string(MissionState s) {
  switch (s) {
    case MissionState::idle: return "idle";
    case MissionState::undocking: return "undocking";
    case MissionState::to_route_start: return "to_route_start";
    case MissionState::covering: return "covering";
    case MissionState::recovering: return "recovering";
    case MissionState::returning_to_dock: return "returning_to_dock";
    case MissionState::docking: return "docking";
    case MissionState::charging: return "charging";
    case MissionState::finished: return "finished";
    case MissionState::failed: return "failed";
    case MissionState::safety_stop: return "safety_stop";
  }
  return "?";
}

namespace {

using bt::Status;

constexpr std::size_t kMaxLidarPoints = 200000;

double cpu_time_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Waypoint waypoint_at(const Pose2& p) {
  Waypoint w;
  w.p = p.position();
  w.yaw_rad = p.yaw_rad;
  w.kind = SegmentKind::transit;
  return w;
}

// The route's leading waypoints along the dock's lane (to its end in the field), as a path to
// leave the lane by when coverage resumes further on; empty without a lane.
std::vector<Waypoint> lane_waypoints(const Route& r, const std::vector<Point2>& lane) {
  std::vector<Waypoint> out;
  if (lane.empty()) return out;
  for (const Waypoint& w : r.waypoints) {
    Waypoint t = w;
    t.kind = SegmentKind::transit;
    t.tool_on = false;
    out.push_back(t);
    if (w.p == lane.back()) break;
  }
  return out;
}

// The records of the cycles since the last flush_log(), in memory reserved at construction: the
// sink may write a file (closing a 1 MiB MCAP chunk took ~7 ms here) and allocate, neither of
// which belongs in the control step.
class LogQueue {
 public:
  LogQueue(std::size_t max_records, std::size_t max_bytes) : records_(max_records), bytes_(max_bytes) {}
  // False when full (the driver does not flush): the record is dropped.
  bool push(const char* topic, double t_s, std::string_view json) {
    if (count_ == records_.size() || json.size() > bytes_.size() - used_) return false;
    std::copy(json.begin(), json.end(), bytes_.begin() + static_cast<std::ptrdiff_t>(used_));
    records_[count_++] = {topic, t_s, used_, json.size()};
    used_ += json.size();
    return true;
  }
  void drain(MissionLogSink& sink) {
    for (std::size_t i = 0; i < count_; ++i) {
      const Record& r = records_[i];
      sink.write(r.topic, r.t_s, std::string_view(bytes_.data() + r.offset, r.size));
    }
    count_ = used_ = 0;
  }

 private:
  struct Record {
    const char* topic;
    double t_s;
    std::size_t offset, size;
  };
  std::vector<Record> records_;
  std::vector<char> bytes_;
  std::size_t count_ = 0, used_ = 0;
};

// A staging approach must end close enough for the marker-guided stage (0.3 m, 15°).
nav::GoalManagerParams staging_goal_params(nav::GoalManagerParams p) {
  p.horizon = 1;
  p.goal_tolerance_m = 0.25;
  p.goal_tolerance_rad = 0.25;
  return p;
}

}  // namespace

struct Executor::Impl {
  Impl(const Route& r, PlanHash h, const RobotConfig& c, fw::Transport& transport,
       std::filesystem::path state_dir, MissionLogSink* sink);

  // Inputs
  void step(double t_s);
  void integrate_odometry(double t_s);
  void update_battery(double t_s);
  void run_safety(double t_s);
  void tick_mission(double t_s);
  void maybe_checkpoint(double t_s, bool force);
  void log_cycle(double t_s);
  void set_state(MissionState s) { state_ = s; }
  Pose2 dock_prior_in_odom() const {
    return pose_compose(odom_, pose_relative(pose_, route.dock));
  }
  bool near_dock() const { return distance(pose_.position(), docked_pose(route.dock, cfg.docking.geometry).position()) < 0.6; }
  bool charging() const {
    return base.charger().contact &&
           (base.charger().state == fw::proto::ChargeState::charging || base.charger().state == fw::proto::ChargeState::full);
  }

  // Leaves
  std::unique_ptr<bt::Node> make_leaf(std::string_view name, const bt::Attributes& a, std::string& err);
  Status docking_sequence(double t_s, bool starting, bool charge_to_resume);
  // A recovery motion's result as the leaf's status, its command (motion_cmd) as this cycle's.
  Status motion_status(StepResult r) {
    cmd_v = motion_cmd.v_mps;
    cmd_w = motion_cmd.w_radps;
    if (r == StepResult::running) return Status::running;
    return r == StepResult::succeeded ? Status::success : Status::failure;
  }

  Route route;
  PlanHash plan_hash;
  RobotConfig cfg;
  LocalFrame frame;
  loc::Localizer loc;
  fw::BaseClient base;
  nav::GlobalCostmap global;
  nav::LocalCostmap local;
  nav::GoalManager goals;
  nav::Navigator nav;
  std::vector<Waypoint> staging_wp;
  nav::GoalManager staging_goals;
  nav::Navigator staging_nav;
  std::vector<Waypoint> lane_wp;
  nav::GoalManager lane_goals;
  nav::Navigator lane_nav;
  bool leaving_lane = false;
  bt::Tree nav_tree;
  bt::Tree mission_tree;
  DockingController docking;
  nav::MotionGuard guard;  // recovery motions and undocking check their own path on it
  nav::GuardedUndock undock;
  SafetyMonitor safety;
  CheckpointStore store;
  CheckpointWriter ckpt_writer;  // the checkpoint file I/O, off the control step
  std::unique_ptr<MarkerDetector> detector;
  MissionLogSink* log;
  LogQueue log_queue{256, 64 * 1024};  // minutes of records, should a driver flush late
  ExecutorStatus status;
  std::string checkpoint_note;  // what happened to the checkpoint at start-up (logged once)
  bool checkpoint_enabled = true;

  // Sensor state
  std::vector<LidarPoint> scan;
  std::size_t scan_n = 0;
  bool scan_new = false;
  double last_lidar_s = -1e300, last_gnss_s = -1e300;
  std::vector<Point2> near_hits;  // this scan's obstacle hits the stop zone can reach (body frame)
  double stop_reach_m = 0.0;
  MarkerObservation marker;
  bool marker_new = false;
  Pose2 pose_, odom_;
  double v_now = 0.0;
  bool have_ticks = false;
  std::int64_t last_l = 0, last_r = 0;
  std::uint64_t last_samples = 0;
  bool battery_ok = true;

  // Mission state
  MissionState state_ = MissionState::idle;
  MissionState leaf_state_ = MissionState::idle;
  bool done = false;
  bool nav_failed = false;
  bool stopped = false;
  bool docking_active = false;
  double cmd_v = 0.0, cmd_w = 0.0;
  VelocityCommand motion_cmd;
  bool tool = false;
  int dock_phase = 0;  // docking_sequence: 0 to staging, 1 marker approach, 2 charging
  std::uint32_t recoveries = 0, dockings = 0;
  double last_ckpt_s = -1e300;
  double last_rearm_s = -1e300;
  std::uint32_t ckpt_reached = UINT32_MAX, ckpt_post = UINT32_MAX, ckpt_dropped = UINT32_MAX;
  nav::GoalCheckpoint goal_ckpt;
  Checkpoint ckpt;
  std::uint16_t last_faults = 0xFFFF;
  MissionState logged_state = MissionState::failed;
  std::uint32_t logged_reached = UINT32_MAX, logged_deferred = UINT32_MAX, logged_dropped = UINT32_MAX;
  DockPhase logged_dock = DockPhase::failed;
  double next_pose_log_s = -1e300;
  char json[768];
};

Executor::Impl::Impl(const Route& r, PlanHash h, const RobotConfig& c, fw::Transport& transport,
                     std::filesystem::path state_dir, MissionLogSink* sink)
    : route(r),
      plan_hash(h),
      cfg([&] {
        RobotConfig x = c;
        apply_route_robot(x, r.robot);
        // A dock at the edge of the site: its access lane is plannable ground too.
        const Corridor lane = dock_corridor(r, r.robot.footprint_radius_m);
        x.global_costmap.corridor = lane.path;
        x.global_costmap.corridor_half_width_m = lane.half_width_m;
        x.global_costmap.corridor_mouth = lane.mouth;
        x.global_costmap.corridor_soft_margin_m = x.safety.geofence_margin_m;  // what the geofence tolerates
        return x;
      }()),
      frame(r.origin),
      loc(cfg.localization, frame),
      base(transport, cfg.base),
      global(route, cfg.global_costmap),
      local(cfg.local_costmap),
      goals(route.waypoints, cfg.goals),
      nav(global, local, goals, cfg.navigator),
      staging_wp{waypoint_at(route.staging)},
      staging_goals(staging_wp, staging_goal_params(cfg.goals)),
      staging_nav(global, local, staging_goals, cfg.navigator),
      lane_wp(lane_waypoints(route, cfg.global_costmap.corridor)),
      lane_goals(lane_wp, cfg.goals),
      lane_nav(global, local, lane_goals, cfg.navigator),
      docking(cfg.docking),
      guard(global.costmap(), local.costmap()),
      undock(cfg.docking),
      safety(cfg.safety, route.boundary,
             Corridor{cfg.global_costmap.corridor, cfg.global_costmap.corridor_half_width_m, {}}),
      store(state_dir, route.waypoints.size() + 16),
      ckpt_writer(store, route.waypoints.size() + 16),
      log(sink) {
  scan.resize(kMaxLidarPoints);
  near_hits.reserve(kMaxLidarPoints);  // untouched pages until a scan fills them
  stop_reach_m = safety.stop_zone_reach_m(cfg.base.max_wheel_speed_mps);
  goal_ckpt.deferred.reserve(route.waypoints.size());
  ckpt.deferred.reserve(route.waypoints.size());
  if (MarkerDetectorFactory f = marker_detector_factory()) detector = f(cfg.docking.camera, cfg.docking.geometry);

  // Resume from a checkpoint of this route; refuse (and keep) one of another route.
  Checkpoint saved;
  std::string why;
  switch (store.load(plan_hash, saved, &why)) {
    case CheckpointLoad::loaded: {
      nav::GoalCheckpoint g;
      g.next_in_order = saved.next_goal_index;
      g.reached = saved.goals_reached;
      g.dropped = saved.goals_dropped;
      g.postponements = saved.postponements;
      for (const auto& d : saved.deferred) {
        g.deferred.push_back({d.waypoint_index, static_cast<std::uint8_t>(std::min<std::uint32_t>(d.postponements, 255))});
      }
      if (goals.restore(g)) {
        dockings = saved.dockings;
        checkpoint_note = "resumed at goal " + std::to_string(saved.next_goal_index);
      } else {
        checkpoint_note = "checkpoint does not fit the route, starting from the first goal";
      }
      break;
    }
    case CheckpointLoad::other_route:
      // Never overwrite it: resuming stays off until that checkpoint is removed (a new install).
      checkpoint_note = "refused: " + why + "; progress of this run is not checkpointed";
      checkpoint_enabled = false;
      break;
    case CheckpointLoad::corrupt: checkpoint_note = "ignored: " + why; break;
    case CheckpointLoad::none: checkpoint_note = "no checkpoint, starting from the first goal"; break;
  }

  auto factory = [this](std::string_view name, const bt::Attributes& a, std::string& err) {
    return make_leaf(name, a, err);
  };
  auto nav_r = cfg.navigation_tree_file.empty()
                   ? bt::parse_tree(bt::navigation_tree_text(cfg.recovery), factory)
                   : bt::parse_tree(read_text(cfg.navigation_tree_file), factory);
  if (!nav_r.ok()) throw std::runtime_error(cfg.navigation_tree_file + ": " + nav_r.error());
  nav_tree = std::move(nav_r).value();
  auto mission_r = cfg.mission_tree_file.empty() ? bt::parse_tree(bt::mission_tree_text(), factory)
                                                 : bt::parse_tree(read_text(cfg.mission_tree_file), factory);
  if (!mission_r.ok()) throw std::runtime_error(cfg.mission_tree_file + ": " + mission_r.error());
  mission_tree = std::move(mission_r).value();

  status.goals_total = static_cast<std::uint32_t>(route.waypoints.size());
}

std::unique_ptr<bt::Node> Executor::Impl::make_leaf(std::string_view name, const bt::Attributes& a,
                                                    std::string& err) {
  using bt::FunctionAction;
  const std::string n(name);
  auto num = [&](const char* key, double def) {
    const auto v = a.number(key, def);
    if (!v) err = n + ": attribute " + key + " is not a number";
    return v.value_or(def);
  };
  if (name == "BatterySufficient") {
    return std::make_unique<bt::Condition>(n, [this](double) { return battery_ok; });
  }
  if (name == "ExtractRouteGoals") {
    return std::make_unique<FunctionAction>(n, [](double, bool) { return Status::success; });
  }
  if (name == "Undock") {
    return std::make_unique<FunctionAction>(n, [this](double t_s, bool starting) {
      if (starting) {
        if (!charging() && !near_dock()) return Status::success;  // not on the dock (e.g. after a reboot)
        undock.start(dock_prior_in_odom());
        leaving_lane = false;
      }
      leaf_state_ = MissionState::undocking;
      if (!leaving_lane) {
        docking_active = true;
        VelocityCommand c;
        const StepResult r = undock.update(odom_, pose_, guard, c);
        cmd_v = c.v_mps;
        cmd_w = c.w_radps;
        if (r == StepResult::failed) return Status::failure;  // the way out is blocked
        if (r == StepResult::running) return Status::running;
        // Coverage resumes beyond the dock's lane: drive the lane out first, along the route's
        // own waypoints (a plan from the lane straight to a far goal clips its edges).
        if (lane_wp.empty() || goals.next_goal_index() < lane_wp.size()) return Status::success;
        leaving_lane = true;
        lane_goals.restore(nav::GoalCheckpoint{});
        lane_nav.reset(t_s, pose_);
      }
      const nav::NavOutput out = lane_nav.step(t_s, pose_, v_now);
      cmd_v = out.v_mps;
      cmd_w = out.w_radps;
      if (out.status == nav::NavStatus::route_complete) return Status::success;
      if (out.status != nav::NavStatus::running) lane_nav.reset(t_s, pose_);  // as on the way to staging
      return Status::running;
    });
  }
  if (name == "NavigateRoute") return std::make_unique<bt::Subtree>(n, *nav_tree.root());
  if (name == "GetToRouteStart") {
    return std::make_unique<FunctionAction>(
        n,
        [this, start_reached = std::uint32_t{0}, fails = 0, fail_at = Point2{}](double t_s, bool starting) mutable {
          if (goals.done()) return Status::success;
          if (starting) {
            goals.set_horizon(1);  // a single-goal horizon: straight to where coverage resumes
            nav.reset(t_s, pose_);
            start_reached = goals.goals_reached() + goals.goals_dropped();
            fails = 0;
          }
          leaf_state_ = MissionState::to_route_start;
          const nav::NavOutput out = nav.step(t_s, pose_, v_now);
          cmd_v = out.v_mps;
          cmd_w = out.w_radps;
          if (goals.goals_reached() + goals.goals_dropped() != start_reached || out.status == nav::NavStatus::route_complete) {
            goals.set_horizon(cfg.goals.horizon);
            return Status::success;
          }
          if (out.status == nav::NavStatus::running) return Status::running;
          // A long transit (back from charging, pv15: 60 m through posts) meets blocked moments:
          // plan again from here, as on the way to the dock, unless it keeps failing in one place.
          if (fails == 0 || distance(pose_.position(), fail_at) > 1.0) fails = 0;
          fail_at = pose_.position();
          if (++fails <= cfg.recovery.retries) {
            nav.reset(t_s, pose_);
            return Status::running;
          }
          goals.set_horizon(cfg.goals.horizon);
          return Status::failure;
        },
        [this] { goals.set_horizon(cfg.goals.horizon); });
  }
  if (name == "PlanAndFollow") {
    return std::make_unique<FunctionAction>(n, [this](double t_s, bool starting) {
      if (starting) nav.reset(t_s, pose_);
      leaf_state_ = MissionState::covering;
      const nav::NavOutput out = nav.step(t_s, pose_, v_now);
      cmd_v = out.v_mps;
      cmd_w = out.w_radps;
      if (out.status == nav::NavStatus::route_complete) return Status::success;
      if (out.status != nav::NavStatus::running) return Status::failure;
      // The segment driven, not the front goal: that one is pruned 0.85 m before its vertex,
      // which would switch the tool that early at the end of a swath.
      const std::uint32_t seg_end = nav.route_segment_end();
      tool = seg_end != 0 ? goals.waypoint(seg_end).tool_on
                          : goals.horizon_size() > 0 && goals.waypoint(goals.horizon_goal(0)).tool_on;
      return Status::running;
    });
  }
  if (name == "ClearCostmaps") {
    return std::make_unique<FunctionAction>(n, [this](double, bool) {
      ++recoveries;
      local.clear();
      global.clear();
      return Status::success;
    });
  }
  if (name == "Spin") {
    const double angle = num("angle_rad", cfg.recovery.spin_rad);
    return std::make_unique<FunctionAction>(n, [this, angle, spin = nav::SpinRecovery{}](double t_s, bool starting) mutable {
      if (starting) {
        ++recoveries;
        spin.start(t_s, odom_, angle);
      }
      leaf_state_ = MissionState::recovering;
      return motion_status(spin.update(t_s, odom_, pose_, guard, motion_cmd));
    });
  }
  if (name == "Wait") {
    const double duration = num("duration_s", cfg.recovery.wait_s);
    return std::make_unique<FunctionAction>(n, [this, duration, t0 = 0.0](double t_s, bool starting) mutable {
      if (starting) {
        ++recoveries;
        t0 = t_s;
      }
      leaf_state_ = MissionState::recovering;
      return t_s - t0 >= duration ? Status::success : Status::running;
    });
  }
  if (name == "BackUp") {
    const double dist = num("distance_m", cfg.recovery.backup_m);
    const double speed = num("speed_mps", cfg.recovery.backup_speed_mps);
    return std::make_unique<FunctionAction>(n, [this, dist, speed, back = nav::BackUpRecovery{}](double t_s, bool starting) mutable {
      if (starting) {
        ++recoveries;
        back.start(t_s, odom_, dist, speed);
      }
      leaf_state_ = MissionState::recovering;
      return motion_status(back.update(t_s, odom_, pose_, guard, motion_cmd));
    });
  }
  if (name == "Dock" || name == "ReturnToDock") {
    const bool charge = name == "ReturnToDock";
    return std::make_unique<FunctionAction>(
        n, [this, charge](double t_s, bool starting) { return docking_sequence(t_s, starting, charge); },
        [this] { docking.stop(); });
  }
  if (err.empty()) err = "unknown leaf '" + n + "'";
  return nullptr;
}

// Staging pose by the navigator, then the marker-guided approach; ReturnToDock then charges
// to the resume level.
Status Executor::Impl::docking_sequence(double t_s, bool starting, bool charge_to_resume) {
  if (starting) {
    dock_phase = charging() ? 2 : 0;
    if (dock_phase == 0) {
      staging_goals.restore(nav::GoalCheckpoint{});
      staging_nav.reset(t_s, pose_);
    }
  }
  if (dock_phase == 0) {
    leaf_state_ = MissionState::returning_to_dock;
    const nav::NavOutput out = staging_nav.step(t_s, pose_, v_now);
    cmd_v = out.v_mps;
    cmd_w = out.w_radps;
    if (out.status == nav::NavStatus::route_complete) {
      dock_phase = 1;
      docking.start(t_s, dock_prior_in_odom());
    } else if (out.status != nav::NavStatus::running) {
      // Blocked on the way: try again from here (the navigator replans), bounded by progress.
      staging_nav.reset(t_s, pose_);
    }
    return Status::running;
  }
  if (dock_phase == 1) {
    leaf_state_ = MissionState::docking;
    docking_active = true;
    VelocityCommand c;
    const StepResult r = docking.update(t_s, odom_, charging(), marker_new ? &marker : nullptr, c);
    marker_new = false;
    cmd_v = c.v_mps;
    cmd_w = c.w_radps;
    if (r == StepResult::failed) return Status::failure;
    if (r == StepResult::running) return Status::running;
    ++dockings;
    dock_phase = 2;
    // On the plate the pose is known: a good moment to pin the localizer.
    loc.reset(t_s, docked_pose(route.dock, cfg.docking.geometry), 0.03, 0.03);
  }
  leaf_state_ = MissionState::charging;
  docking_active = true;
  if (!charge_to_resume) return Status::success;
  return base.battery().soc >= cfg.battery.resume_soc ? Status::success : Status::running;
}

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

void Executor::Impl::run_safety(double t_s) {
  const loc::LocalizerHealth h = loc.health();
  SafetyInputs in;
  in.t_s = t_s;
  in.pose_valid = h.initialised;
  in.pose = pose_;
  in.yaw_sigma_rad = h.initialised ? h.sigma_yaw_rad : 1e9;
  in.position_within_allowance = h.position_within_allowance;
  in.heading_within_allowance = h.heading_within_allowance;
  in.last_gnss_s = last_gnss_s;
  in.last_lidar_s = last_lidar_s;
  in.last_base_s = base.status().rx_t_s >= 0 ? base.status().rx_t_s : -1e300;
  // On and beside the dock the wall is within the stop zone by design.
  if (!docking_active) in.obstacle_points = near_hits;
  // The zone is swept along the last command, or the measured motion when that is faster.
  in.v_mps = status.cmd_v_mps;
  in.w_radps = status.cmd_w_radps;
  if (std::fabs(v_now) > std::fabs(in.v_mps)) {
    in.w_radps = std::fabs(in.v_mps) > 1e-3 ? in.w_radps * v_now / in.v_mps : 0.0;
    in.v_mps = v_now;
  }
  // A latched base fault (e-stop, motor) disables the drive: the mission must not carry on.
  in.estop = base.status().estop_input || base.status().faulted;
  safety.update(in);
  // The operator released the e-stop: re-arm the base (at most once a second).
  if (cfg.safety.rearm_after_estop && base.status().faulted && !base.status().estop_input &&
      base.status_fresh(t_s) && t_s - last_rearm_s >= 1.0) {
    base.rearm();
    last_rearm_s = t_s;
  }
}

void Executor::Impl::tick_mission(double t_s) {
  if (done) return;
  leaf_state_ = state_;
  docking_active = false;
  const Status s = mission_tree.tick(t_s);
  if (nav_tree.root()->status() == Status::failure) nav_failed = true;
  if (s == Status::running) {
    set_state(leaf_state_);
    return;
  }
  if (s == Status::success && !goals.done() && !nav_failed) {
    // Back from charging: the next tick starts the mission tree again, resuming coverage.
    set_state(MissionState::charging);
    return;
  }
  done = true;
  const bool ok = s == Status::success && goals.done() && !nav_failed;
  set_state(ok ? MissionState::finished : MissionState::failed);
  if (ok && checkpoint_enabled) ckpt_writer.clear();
  maybe_checkpoint(t_s, true);
}

void Executor::Impl::maybe_checkpoint(double t_s, bool force) {
  if (!checkpoint_enabled || (done && state_ == MissionState::finished)) return;
  const bool changed = goals.goals_reached() != ckpt_reached || goals.postponements() != ckpt_post ||
                       goals.goals_dropped() != ckpt_dropped;
  if (!changed || (!force && t_s - last_ckpt_s < cfg.checkpoint_min_period_s)) return;
  goals.checkpoint(goal_ckpt);
  ckpt.plan_hash = plan_hash;
  ckpt.next_goal_index = goal_ckpt.next_in_order;
  ckpt.goals_reached = goal_ckpt.reached;
  ckpt.goals_dropped = goal_ckpt.dropped;
  ckpt.postponements = goal_ckpt.postponements;
  ckpt.dockings = dockings;
  ckpt.deferred.clear();
  for (const auto& d : goal_ckpt.deferred) ckpt.deferred.push_back({d.waypoint, d.postponements});
  ckpt_writer.save(ckpt);  // a failed write is counted (status().checkpoint_failures), not retried
  last_ckpt_s = t_s;
  ckpt_reached = goals.goals_reached();
  ckpt_post = goals.postponements();
  ckpt_dropped = goals.goals_dropped();
}

void Executor::Impl::log_cycle(double t_s) {
  if (log == nullptr) return;
  auto put = [&](const char* topic, int n) {
    if (n > 0 && static_cast<std::size_t>(n) < sizeof json &&
        !log_queue.push(topic, t_s, std::string_view(json, static_cast<std::size_t>(n))))
      ++status.log_records_dropped;
  };
  if (!checkpoint_note.empty()) {
    put("/mission/checkpoint", std::snprintf(json, sizeof json, R"({"plan_hash":"%016)" PRIx64 R"(","note":"%.400s"})",
                                             plan_hash, checkpoint_note.c_str()));
    checkpoint_note.clear();
  }
  if (t_s >= next_pose_log_s) {
    next_pose_log_s = t_s + cfg.log_pose_period_s;
    put("/estimate/pose", std::snprintf(json, sizeof json,
                                        R"({"x":%.4f,"y":%.4f,"yaw":%.5f,"sigma":%.4f,"yaw_sigma":%.5f,"degraded":%s})",
                                        pose_.x_m, pose_.y_m, pose_.yaw_rad, status.pose_sigma_m, status.yaw_sigma_rad,
                                        status.localization_degraded ? "true" : "false"));
    put("/cmd_vel", std::snprintf(json, sizeof json, R"({"v":%.4f,"w":%.4f,"tool":%s})", status.cmd_v_mps,
                                  status.cmd_w_radps, status.tool_on ? "true" : "false"));
  }
  if (state_ != logged_state || safety.faults() != last_faults) {
    logged_state = state_;
    last_faults = safety.faults();
    char faults[160];
    describe_faults(safety.faults(), faults, sizeof faults);
    put("/mission/state", std::snprintf(json, sizeof json,
                                        R"({"state":"%s","faults":"%s","soc":%.3f,"recoveries":%u,"dockings":%u})",
                                        to_string(state_), faults, status.battery_soc, recoveries, dockings));
  }
  if (status.goals_reached != logged_reached || status.goals_deferred != logged_deferred ||
      status.goals_dropped != logged_dropped) {
    logged_reached = status.goals_reached;
    logged_deferred = status.goals_deferred;
    logged_dropped = status.goals_dropped;
    put("/goals", std::snprintf(json, sizeof json,
                                R"({"total":%u,"reached":%u,"deferred":%u,"dropped":%u,"next":%u})",
                                status.goals_total, status.goals_reached, status.goals_deferred,
                                status.goals_dropped, status.next_goal_index));
  }
  if (docking.phase() != logged_dock) {
    logged_dock = docking.phase();
    const Pose2 r = docking.robot_in_dock(odom_);
    put("/docking", std::snprintf(json, sizeof json,
                                  R"({"phase":"%s","attempts":%d,"detections":%d,"x":%.4f,"y":%.4f,"yaw":%.5f})",
                                  to_string(docking.phase()), docking.attempts(), docking.detections(), r.x_m,
                                  r.y_m, r.yaw_rad));
  }
}

void Executor::Impl::step(double t_s) {
  const double cpu0 = cpu_time_us();
  base.step(t_s);
  integrate_odometry(t_s);
  // Docked at start-up: the pose is known before any GNSS fix.
  if (!loc.health().initialised && base.charger_fresh(t_s) && base.charger().contact) {
    loc.reset(t_s, docked_pose(route.dock, cfg.docking.geometry), 0.03, 0.03);
  }
  loc.predict_to(t_s);
  pose_ = loc.pose();
  v_now = loc.twist().v_mps;
  update_battery(t_s);
  if (scan_new) {
    local.update(t_s, pose_, std::span<const LidarPoint>(scan.data(), scan_n));
    scan_new = false;
  } else {
    local.move_to(pose_);
  }

  cmd_v = cmd_w = 0.0;
  tool = false;
  run_safety(t_s);
  if (safety.stop() && !done) {
    if (!stopped) mission_tree.halt();  // running actions stop; the tree restarts when clear
    stopped = true;
    set_state(MissionState::safety_stop);
  } else {
    stopped = false;
    tick_mission(t_s);
  }
  if (done) {
    cmd_v = cmd_w = 0.0;
    tool = false;
  }
  const double half_track = 0.5 * cfg.localization.track_width_m;
  base.set_wheel_speeds(cmd_v - cmd_w * half_track, cmd_v + cmd_w * half_track);
  base.set_tool(tool);
  maybe_checkpoint(t_s, false);

  const loc::LocalizerHealth h = loc.health();
  status.state = state_;
  status.pose_estimate = pose_;
  status.pose_sigma_m = std::max(h.sigma_x_m, h.sigma_y_m);
  status.yaw_sigma_rad = h.sigma_yaw_rad;
  status.localization_degraded = h.degraded;
  status.odom_distance_scale = h.odom_distance_scale;
  status.odom_turn_scale = h.odom_turn_scale;
  status.odom_scale_error = h.odom_scale_error;
  status.odom_turn_error = h.odom_turn_error;
  status.goals_reached = goals.goals_reached();
  status.goals_deferred = goals.postponements();
  status.goals_dropped = goals.goals_dropped();
  status.next_goal_index = goals.next_goal_index();
  status.recoveries = recoveries;
  status.dockings = dockings;
  status.checkpoint_failures = ckpt_writer.failures();
  status.battery_soc = base.battery().soc;
  status.camera_wanted = docking_active && (docking.phase() == DockPhase::searching ||
                                            docking.phase() == DockPhase::approaching ||
                                            docking.phase() == DockPhase::repositioning);
  status.tool_on = tool;
  status.cmd_v_mps = cmd_v;
  status.cmd_w_radps = cmd_w;
  log_cycle(t_s);
  status.last_cycle_us = cpu_time_us() - cpu0;
}

Executor::Executor(const Route& route, PlanHash plan_hash, const RobotConfig& config, fw::Transport& base,
                   std::filesystem::path state_dir, MissionLogSink* log)
    : impl_(std::make_unique<Impl>(route, plan_hash, config, base, std::move(state_dir), log)) {}

Executor::~Executor() { flush_log(); }

void Executor::on_gnss_bytes(double t_s, std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  impl_->loc.on_gnss_bytes(t_s, bytes);
  impl_->last_gnss_s = t_s;
}

void Executor::on_lidar(const LidarScan& scan) {
  Impl& m = *impl_;
  const std::size_t n = std::min(scan.points.size(), m.scan.size());
  std::copy_n(scan.points.begin(), n, m.scan.begin());
  m.scan_n = n;
  m.scan_new = true;
  m.last_lidar_s = scan.t_s;
  const auto& lc = m.cfg.local_costmap;
  const double reach2 = m.stop_reach_m * m.stop_reach_m;
  m.near_hits.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const LidarPoint& p = m.scan[i];
    if (!p.hit || p.z_m < lc.min_obstacle_z_m || p.z_m > lc.max_obstacle_z_m) continue;
    const Point2 q{static_cast<double>(p.x_m), static_cast<double>(p.y_m)};
    if (dot(q, q) < reach2) m.near_hits.push_back(q);  // within the reserved capacity
  }
}

void Executor::on_camera(const GrayImage& image) {
  Impl& m = *impl_;
  if (!m.detector || !m.status.camera_wanted) return;
  MarkerObservation obs;
  if (m.detector->detect(image.t_s, image.width, image.height, image.pixels, obs,
                         m.docking.yaw_prior_in_dock(m.odom_))) {
    m.marker = obs;
    m.marker_new = true;
  }
}

void Executor::step(double t_s) { impl_->step(t_s); }

void Executor::sync_checkpoint() { impl_->ckpt_writer.wait_idle(); }

void Executor::flush_log() {
  if (impl_->log != nullptr) impl_->log_queue.drain(*impl_->log);
}

void Executor::shutdown(double t_s) {
  Impl& m = *impl_;
  if (!m.done) m.mission_tree.halt();
  m.base.set_wheel_speeds(0.0, 0.0);
  m.base.set_tool(false);
  m.base.set_host_state(fw::proto::HostState::stopping);
  m.base.step(t_s);
  m.status.cmd_v_mps = m.status.cmd_w_radps = 0.0;
  m.status.tool_on = false;
}

const ExecutorStatus& Executor::status() const { return impl_->status; }

}  // namespace swath::exec
