// The emulator in a child process, the client in this one, over a SEQPACKET socketpair on
// the real monotonic clock: the same wiring as `swath sim` in two-process mode.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <ctime>
#include <numbers>

#include "firmware_bridge/base_client.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"

namespace swath::fw {
namespace {

double now_s() { return static_cast<double>(monotonic_now_us()) * 1e-6; }

void sleep_until(double t_s) {
  const double d = t_s - now_s();
  if (d <= 0) return;
  timespec ts{static_cast<time_t>(d), static_cast<long>((d - std::floor(d)) * 1e9)};
  nanosleep(&ts, nullptr);
}

// Child: run the base until the parent closes its end (or 20 s pass). Exit code 0 = clean.
[[noreturn]] void run_base(int fd) {
  SeqpacketTransport link(fd);
  BaseEmulator base(link);
  const double t0 = now_s();
  for (double t = t0; t - t0 < 20.0; t += 0.005) {
    sleep_until(t);
    base.step(now_s());
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0 && (p.revents & POLLHUP)) _exit(base.stats().crc_errors == 0 ? 0 : 3);
  }
  _exit(2);
}

TEST(TwoProcess, ClientDrivesEmulatorInAnotherProcess) {
  int fds[2];
  ASSERT_TRUE(SeqpacketTransport::make_fd_pair(fds));
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    run_base(fds[1]);
  }
  ::close(fds[1]);
  int status = 0;
  {
    SeqpacketTransport link(fds[0]);
    BaseClient client(link);
    client.set_wheel_speeds(0.4, 0.2);
    const double t0 = now_s();
    for (double t = t0; t - t0 < 1.5; t += 0.01) {
      sleep_until(t);
      client.step(now_s());
    }
    EXPECT_TRUE(client.link_ok(now_s()));
    EXPECT_TRUE(client.drive_ready(now_s()));
    EXPECT_GT(client.encoders().samples, 100u);
    // Measure speed from the base's own encoder clock over 0.5 s.
    const EncoderState a = client.encoders();
    for (double t = now_s(); now_s() - t < 0.5;) {
      sleep_until(now_s() + 0.01);
      client.step(now_s());
    }
    const EncoderState b = client.encoders();
    const double ticks_per_m = 1024 / (2 * std::numbers::pi * 0.10);
    const double dt = b.base_time_s - a.base_time_s;
    ASSERT_GT(dt, 0.3);
    EXPECT_NEAR((b.left_ticks - a.left_ticks) / ticks_per_m / dt, 0.4, 0.02);
    EXPECT_NEAR((b.right_ticks - a.right_ticks) / ticks_per_m / dt, 0.2, 0.02);

    // Stop talking for 0.4 s: the other process's watchdog trips and reports it.
    sleep_until(now_s() + 0.4);
    for (double t = now_s(); now_s() - t < 0.3;) {
      sleep_until(now_s() + 0.01);
      client.step(now_s());
    }
    EXPECT_TRUE(client.status().faulted);
    EXPECT_TRUE(client.status().fault_bits & proto::kFaultWatchdog);
    EXPECT_EQ(client.stats().rx_crc_errors, 0u);
  }  // closing our end tells the child to exit
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace swath::fw
