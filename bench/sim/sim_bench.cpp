// Realtime factor of the lockstep simulator and the executor's cycle time inside it: 120 s of
// simulated mission on the synthetic test site and on every route in SWATH_BENCH_ROUTES
// (colon-separated .swr paths, e.g. out/table2/seq05/route.swr). Reported as counters, never
// asserted. Whole-site numbers are in each sim.json (realtime_factor, exec_cycle_*_us).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <sstream>

#include "executor/app/robot_config.hpp"
#include "executor/dock_marker/aruco_detector.hpp"
#include "sim/runner/lockstep.hpp"
#include "tests/mission/mission_fixture.hpp"

namespace {

void run_route(benchmark::State& state, const std::filesystem::path& route_path) {
  swath::dock::install_aruco_detector();
  auto route = swath::read_route_file(route_path);
  if (!route) {
    state.SkipWithError(route.error().c_str());
    return;
  }
  swath::exec::RobotConfig config;
  swath::exec::apply_route_robot(config, route->route.robot);
  swath::sim::LockstepOptions opt;
  opt.out_dir = std::filesystem::temp_directory_path() / "swath_sim_bench";
  opt.time_limit_s = 120.0;
  opt.write_can_log = false;
  swath::sim::SimStats st;
  for (auto _ : state) st = swath::sim::run_lockstep(*route, config, opt);
  state.counters["realtime_factor"] = st.realtime_factor;
  state.counters["realtime_factor_cpu"] = st.realtime_factor_cpu;
  state.counters["exec_cycle_mean_us"] = st.exec_cycle_mean_us;
  state.counters["exec_cycle_max_us"] = st.exec_cycle_max_us;
  std::filesystem::remove_all(opt.out_dir);
}

void BM_SyntheticSite(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "swath_sim_bench_route";
  run_route(state, swath::mission_test::write_small_route(dir));
}
BENCHMARK(BM_SyntheticSite)->Unit(benchmark::kSecond)->Iterations(1);

const int registered = [] {
  if (const char* list = std::getenv("SWATH_BENCH_ROUTES")) {
    std::stringstream ss(list);
    for (std::string p; std::getline(ss, p, ':');) {
      if (p.empty()) continue;
      const std::string name = "BM_Route/" + std::filesystem::path(p).parent_path().filename().string();
      benchmark::RegisterBenchmark(name.c_str(), [p](benchmark::State& s) { run_route(s, p); })
          ->Unit(benchmark::kSecond)
          ->Iterations(1);
    }
  }
  return 0;
}();

}  // namespace
