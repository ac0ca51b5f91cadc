// Cost per frame of the codec: pack and unpack (with CRC) of the most frequent frames, the
// rejection path for a corrupt frame, and a candump log line.
#include <benchmark/benchmark.h>

#include "firmware_bridge/candump_log.hpp"
#include "firmware_bridge/protocol.hpp"

namespace {

using namespace swath::fw;
using namespace swath::fw::proto;

void BM_PackWheelCmd(benchmark::State& state) {
  CounterSender ctr;
  std::int16_t v = 0;
  for (auto _ : state) {
    can_frame f = pack(WheelCmd{v, static_cast<std::int16_t>(-v)}, ctr.next());
    benchmark::DoNotOptimize(f);
    ++v;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PackWheelCmd);

void BM_UnpackWheelCmd(benchmark::State& state) {
  const can_frame f = pack(WheelCmd{1200, -800}, 3);
  WheelCmd m;
  std::uint8_t c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(unpack(f, m, c));
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UnpackWheelCmd);

void BM_PackEncoderFb(benchmark::State& state) {
  CounterSender ctr;
  EncoderFb m{100, -100, 0};
  for (auto _ : state) {
    can_frame f = pack(m, ctr.next());
    benchmark::DoNotOptimize(f);
    ++m.base_time_ms;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PackEncoderFb);

void BM_UnpackEncoderFb(benchmark::State& state) {
  const can_frame f = pack(EncoderFb{12345, -12345, 999}, 7);
  EncoderFb m;
  std::uint8_t c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(unpack(f, m, c));
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UnpackEncoderFb);

void BM_UnpackCorruptRejected(benchmark::State& state) {
  can_frame f = pack(EncoderFb{12345, -12345, 999}, 7);
  f.data[4] ^= 0x08;
  EncoderFb m;
  std::uint8_t c = 0;
  for (auto _ : state) benchmark::DoNotOptimize(unpack(f, m, c));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UnpackCorruptRejected);

void BM_UnpackBatteryFb(benchmark::State& state) {
  const can_frame f = pack(BatteryFb{25.4, 6.2, 0.81}, 7);
  BatteryFb m;
  std::uint8_t c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(unpack(f, m, c));
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UnpackBatteryFb);

void BM_FormatCandumpLine(benchmark::State& state) {
  RxFrame rx{pack(EncoderFb{1, 2, 3}, 4), 1'700'000'000'123'456};
  char buf[kCandumpLineMax];
  for (auto _ : state) {
    benchmark::DoNotOptimize(format_candump_line(rx, "can0", buf, sizeof buf));
    ++rx.rx_time_us;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FormatCandumpLine);

}  // namespace
