// `.swr` size and speed on a synthetic 10 km boustrophedon: waypoints every 0.5 m along
// 50 m swaths joined by half-circle headland turns. Arguments: swath spacing (cm), and the
// swaths' direction (degrees from east; off-axis swaths leave millimetre rounding jitter).
// Counters: bytes_per_waypoint (waypoints section), file_bytes_per_waypoint (whole file),
// waypoints/s; decode also reports MB/s of file bytes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "formats/route/route_codec.hpp"
#include "formats/route/route_test_util.hpp"

namespace {

swath::Route route_for(const benchmark::State& state) {
  swath::Route r =
      swath::testing::boustrophedon_route(10'000.0, 0.5, 50.0, state.range(0) / 100.0);
  swath::testing::rotate_waypoints(r, state.range(1) * M_PI / 180.0, {12.3456, -7.891});
  return r;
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

BENCHMARK(BM_RouteEncode)->Args({50, 0})->Args({90, 0})->Args({90, 47})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RouteDecode)->Args({50, 0})->Args({90, 0})->Args({90, 47})->Unit(benchmark::kMillisecond);

}  // namespace
