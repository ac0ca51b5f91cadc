// One full navigation control cycle as the executor runs it at 20 Hz: local costmap update from
// a 2000-point scan, goal management, planning, truncation, smoothing, RPP. The robot drives a
// boustrophedon through a field with unknown boxes, so the cycles include deferrals and
// detours. Reports p50/p99/max per cycle (the goal: p99 ≤ 2 ms); asserts nothing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include "executor/mission/goals/kinematic_world.hpp"
#include "executor/mission/goals/navigator.hpp"

namespace {

using namespace swath;

// Thread CPU time: the machine is shared, wall time would measure the neighbours.
double cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}
using namespace swath::nav;

void run_cycles(benchmark::State& state, double replan_period_s) {
  const Route route = testkit::boustrophedon({0.0, 0.0}, 40.0, 6, 0.9, 0.5, 1.5);
  testkit::World world;
  world.boxes.push_back({{12.0, 0.7}, {12.4, 1.1}});
  world.boxes.push_back({{25.0, 2.5}, {25.6, 2.9}});
  world.boxes.push_back({{-1.4, -1.4}, {41.4, -1.2}});  // a wall along the field, in view
  testkit::LidarModel lidar;
  lidar.beams = 2000;
  GlobalCostmap global(route);
  LocalCostmap local;
  GoalManager goals(route.waypoints);
  NavigatorParams params;
  params.replan_period_s = replan_period_s;
  Navigator nav(global, local, goals, params);
  std::vector<exec::LidarPoint> pts;
  pts.reserve(4096);
  std::vector<double> us, costmap_us, wall_us;
  us.reserve(1 << 16);
  costmap_us.reserve(1 << 16);
  wall_us.reserve(1 << 16);
  Pose2 pose{route.waypoints[0].p.x, route.waypoints[0].p.y, 0.0};
  double t = 0.0, v = 0.0;
  for (auto _ : state) {
    testkit::scan(world, pose, t, lidar, pts);  // the sensor, not the robot's work: untimed
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_us();
    local.update(t, pose, pts);
    const double c1 = cpu_us();
    const NavOutput out = nav.step(t, pose, v);
    const double c2 = cpu_us();
    const auto w1 = std::chrono::steady_clock::now();
    us.push_back(c2 - c0);
    costmap_us.push_back(c1 - c0);
    wall_us.push_back(std::chrono::duration<double, std::micro>(w1 - w0).count());
    state.SetIterationTime((c2 - c0) * 1e-6);
    if (out.status == NavStatus::route_complete) {
      state.SkipWithError("route finished before the benchmark did");
      break;
    }
    if (out.status != NavStatus::running) nav.reset(t, pose);
    v = out.v_mps;
    pose = testkit::integrate(pose, out.v_mps, out.w_radps, 0.05);
    t += 0.05;
  }
  if (us.empty()) return;
  state.counters["first_us"] = us.front();  // includes first-touch page faults of the buffers
  state.counters["max_after_first_us"] = us.size() > 1 ? *std::max_element(us.begin() + 1, us.end()) : 0.0;
  auto pct = [](std::vector<double>& x, double p) {
    std::sort(x.begin(), x.end());
    return x[std::min(x.size() - 1, static_cast<std::size_t>(p * x.size()))];
  };
  state.counters["p50_us"] = pct(us, 0.50);
  state.counters["p99_us"] = pct(us, 0.99);
  state.counters["max_us"] = us.back();
  state.counters["costmap_p50_us"] = pct(costmap_us, 0.50);
  state.counters["costmap_p99_us"] = pct(costmap_us, 0.99);
  state.counters["wall_p99_us"] = pct(wall_us, 0.99);
  state.counters["goals_reached"] = goals.goals_reached();
  state.counters["postponements"] = goals.postponements();
}

// Default configuration: replanning at ≤ 5 Hz.
void BM_NavCycle(benchmark::State& state) { run_cycles(state, 0.2); }
// Worst case: a plan in every cycle.
void BM_NavCycleReplanEveryCycle(benchmark::State& state) { run_cycles(state, 0.0); }

// The planner alone over a 5 m horizon in the 10 m local window: four goals 5 m ahead with a
// 1 m × 1 m obstacle across the straight line, so the search has to go around it.
void BM_Plan5mHorizon(benchmark::State& state) {
  const InflationParams infl;
  Costmap2D obstacles(200, 200, 0.05, {-5.0, -5.0}, kCostFree);
  for (int y = 90; y < 110; ++y)
    for (int x = 140; x < 160; ++x) obstacles.set_cost({x, y}, kCostLethal);
  Costmap2D grid(200, 200, 0.05, {-5.0, -5.0}, kCostFree);
  Inflator(0.05, infl).inflate(obstacles, grid);
  GridPlanner planner(200 * 200);
  std::vector<Point2> path;
  path.reserve(4096);
  // The obstacle spans x 2..3, y −0.5..0.5; the goals keep the footprint clear of it.
  const std::vector<Point2> goals = {{1.25, 0.0}, {3.75, 0.0}, {4.4, 0.0}, {4.9, 0.0}};
  PlanStatus st = PlanStatus::ok;
  for (auto _ : state) {
    st = planner.plan(grid, {0.0, 0.0}, goals, path);
    benchmark::DoNotOptimize(path.data());
  }
  if (st != PlanStatus::ok) state.SkipWithError(to_string(st));
  double length_m = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) length_m += distance(path[i], path[i + 1]);
  state.counters["path_m"] = length_m;
  state.counters["points"] = static_cast<double>(path.size());
}

BENCHMARK(BM_Plan5mHorizon)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NavCycle)->UseManualTime()->Iterations(6000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NavCycleReplanEveryCycle)->UseManualTime()->Iterations(6000)->Unit(benchmark::kMicrosecond);

}  // namespace
