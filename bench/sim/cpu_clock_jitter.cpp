// What this machine adds to a cycle measured on the thread CPU clock, as the simulator measures
// the executor's step(): the same fixed arithmetic (~0.2 ms, no memory traffic, no system call)
// timed N times. Every repetition does the same work, so the spread is the machine's: on a
// virtual machine the clock is also charged for time the host takes. Compare a simulated
// mission's exec_cycle_max_us with this max before calling a cycle long. Reports, never asserts.
// Usage: cpu_clock_jitter [REPETITIONS]   (default 40000, ~8 s)
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::max(100L, std::atol(argv[1])) : 40000L;
  std::vector<double> us(static_cast<std::size_t>(n));
  volatile double x = 1.0;
  for (long i = 0; i < n; ++i) {
    const double t0 = thread_cpu_us();
    for (int k = 0; k < 60000; ++k) x = x * 1.0000001 + 1e-9;
    us[static_cast<std::size_t>(i)] = thread_cpu_us() - t0;
  }
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(n - 1))]; };
  const auto over = [&](double lim) { return us.end() - std::upper_bound(us.begin(), us.end(), lim); };
  std::printf("fixed work x %ld: p50 %.0f us  p99 %.0f us  p99.9 %.0f us  max %.0f us  (> 1 ms: %ld, > 5 ms: %ld)\n",
              n, at(0.5), at(0.99), at(0.999), us.back(), static_cast<long>(over(1000.0)),
              static_cast<long>(over(5000.0)));
  return 0;
}
