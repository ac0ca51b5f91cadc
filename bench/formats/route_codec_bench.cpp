// `.swr` size and speed on a synthetic 10 km boustrophedon: waypoints every 0.5 m along
// 50 m swaths joined by half-circle headland turns; the argument is the swath spacing in cm.
// Counters: bytes_per_waypoint (waypoints section), file_bytes_per_waypoint (whole file),
// waypoints/s; decode also reports MB/s of file bytes.
#include <benchmark/benchmark.h>

#include "formats/route/route_codec.hpp"
#include "formats/route/route_test_util.hpp"

namespace {

swath::Route route_for(const benchmark::State& state) {
  return swath::testing::boustrophedon_route(10'000.0, 0.5, 50.0, state.range(0) / 100.0);
}

void size_counters(benchmark::State& state, const swath::Route& r,
                   const std::vector<std::uint8_t>& bytes) {
  const auto d = swath::decode_route(bytes);
  const double n = static_cast<double>(r.waypoints.size());
  state.counters["waypoints"] = n;
  state.counters["bytes_per_waypoint"] = d->sections.back().bytes / n;
  state.counters["file_bytes_per_waypoint"] = static_cast<double>(bytes.size()) / n;
}

void BM_RouteEncode(benchmark::State& state) {
  const swath::Route r = route_for(state);
  std::vector<std::uint8_t> bytes;
  for (auto _ : state) {
    bytes = swath::encode_route(r).value();
    benchmark::DoNotOptimize(bytes.data());
  }
  size_counters(state, r, bytes);
  state.counters["waypoints/s"] = benchmark::Counter(
      static_cast<double>(r.waypoints.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_RouteDecode(benchmark::State& state) {
  const swath::Route r = route_for(state);
  const std::vector<std::uint8_t> bytes = swath::encode_route(r).value();
  for (auto _ : state) {
    auto d = swath::decode_route(bytes);
    benchmark::DoNotOptimize(d.value().route.waypoints.data());
  }
  size_counters(state, r, bytes);
  state.counters["waypoints/s"] = benchmark::Counter(
      static_cast<double>(r.waypoints.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

BENCHMARK(BM_RouteEncode)->Arg(50)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RouteDecode)->Arg(50)->Arg(90)->Unit(benchmark::kMillisecond);

}  // namespace
