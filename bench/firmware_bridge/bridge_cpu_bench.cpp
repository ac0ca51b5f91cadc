// CPU used by the bridge at protocol rates, on the real clock over a real SEQPACKET
// socketpair: BaseClient in this process stepped at 50 Hz (one wheel command per step, plus
// tool and heartbeat at 10 Hz, draining 100 Hz encoders and the rest), BaseEmulator in a
// forked child stepped at 100 Hz. Reported per process as % of one core
// (getrusage user+system over the wall time). Run once: --benchmark_filter=BridgeCpu.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ctime>

#include "firmware_bridge/base_client.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"

namespace {

using namespace swath::fw;

double cpu_s(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void sleep_until_us(std::int64_t t_us) {
  timespec ts{static_cast<time_t>(t_us / 1'000'000), static_cast<long>(t_us % 1'000'000) * 1000};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {}
}

[[noreturn]] void run_base(int fd, std::int64_t start_us, std::int64_t end_us) {
  SeqpacketTransport link(fd);
  BaseEmulator base(link);
  for (std::int64_t t = start_us; t < end_us; t += 10'000) {
    sleep_until_us(t);
    base.step(static_cast<double>(monotonic_now_us()) * 1e-6);
  }
  _exit(0);
}

void BM_BridgeCpu(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  for (auto _ : state) {
    int fds[2];
    if (!SeqpacketTransport::make_fd_pair(fds)) {
      state.SkipWithError("socketpair failed");
      return;
    }
    const std::int64_t start = monotonic_now_us() + 50'000;
    const std::int64_t end = start + static_cast<std::int64_t>(seconds * 1e6);
    const pid_t pid = fork();
    if (pid == 0) {
      ::close(fds[0]);
      run_base(fds[1], start, end + 100'000);
    }
    ::close(fds[1]);
    SeqpacketTransport link(fds[0]);
    BaseClient client(link);
    client.set_wheel_speeds(0.5, 0.5);
    rusage r0{}, r1{}, rc{};
    sleep_until_us(start);
    getrusage(RUSAGE_SELF, &r0);
    for (std::int64_t t = start; t < end; t += 20'000) {
      sleep_until_us(t);
      client.step(static_cast<double>(monotonic_now_us()) * 1e-6);
    }
    getrusage(RUSAGE_SELF, &r1);
    const bool link_ok = client.link_ok(static_cast<double>(monotonic_now_us()) * 1e-6);
    int status = 0;
    waitpid(pid, &status, 0);
    getrusage(RUSAGE_CHILDREN, &rc);
    state.counters["client_cpu_pct"] = 100.0 * (cpu_s(r1) - cpu_s(r0)) / seconds;
    state.counters["emulator_cpu_pct"] = 100.0 * cpu_s(rc) / (seconds + 0.15);
    state.counters["frames_rx_per_s"] = static_cast<double>(client.stats().rx_ok) / seconds;
    state.counters["frames_tx_per_s"] = static_cast<double>(client.stats().tx_ok) / seconds;
    state.counters["rx_rejected"] = static_cast<double>(client.stats().rx_crc_errors +
                                                        client.stats().rx_counter_errors);
    state.counters["link_ok_at_end"] = link_ok ? 1 : 0;
  }
}
BENCHMARK(BM_BridgeCpu)->Arg(10)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
