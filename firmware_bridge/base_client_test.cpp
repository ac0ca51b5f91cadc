#include "firmware_bridge/base_client.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#include "firmware_bridge/bridge_test_rig.hpp"
#include "firmware_bridge/error_frames.hpp"

// Counts heap allocations so a test can show step() allocates nothing.
namespace {
std::atomic<std::uint64_t> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC sees free() on a pointer it believes came from operator new; here that is the point.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace swath::fw {
namespace {

using testing::Rig;

TEST(BaseClient, LinkComesUpAndFeedbackIsFresh) {
  Rig rig;
  EXPECT_FALSE(rig.client->link_ok(rig.t_s));
  rig.run_for(0.5);
  EXPECT_TRUE(rig.client->link_ok(rig.t_s));
  EXPECT_TRUE(rig.client->drive_ready(rig.t_s));
  EXPECT_TRUE(rig.client->battery_fresh(rig.t_s));
  EXPECT_TRUE(rig.client->charger_fresh(rig.t_s));
  EXPECT_EQ(rig.client->status().base_state, proto::BaseState::armed);
  EXPECT_NEAR(rig.client->battery().soc, 1.0, 1e-9);
  EXPECT_EQ(rig.client->stats().rx_crc_errors, 0u);
  EXPECT_EQ(rig.client->stats().rx_counter_errors, 0u);
  // Feedback rates: 100 Hz encoders, 20 Hz status, 10 Hz battery, charger, heartbeat.
  EXPECT_NEAR(static_cast<double>(rig.client->encoders().samples), 50, 2);
  // Stale once the base goes quiet.
  rig.faults->set_silence(true);
  rig.run_for(0.06);
  EXPECT_FALSE(rig.client->encoders_fresh(rig.t_s));
  EXPECT_FALSE(rig.client->link_ok(rig.t_s));
  EXPECT_EQ(rig.client->stats().link_losses, 1u);
}

TEST(BaseClient, SendsCommandsAtTheirRates) {
  Rig rig;
  rig.run_for(1.0);
  const auto tx0 = rig.client->stats().tx_ok;
  const auto applied0 = rig.emulator->stats().wheel_cmds_applied;
  rig.run_for(2.0);
  // 20 wheel + 10 tool + 10 heartbeat frames per second.
  EXPECT_NEAR(static_cast<double>(rig.client->stats().tx_ok - tx0), 80, 1);
  EXPECT_EQ(rig.client->stats().tx_failed, 0u);
  EXPECT_NEAR(static_cast<double>(rig.emulator->stats().wheel_cmds_applied - applied0), 40, 1);
}

// The executor steps the client at exactly the command rate (20 Hz), with scheduling jitter:
// one wheel command per call must still go out.
TEST(BaseClient, TwentyHertzUnderJitter) {
  auto [host, base] = SeqpacketTransport::make_pair();
  BaseClient client(*host);
  std::uint64_t seed = 12345;
  int wheel = 0;
  for (int i = 0; i < 100; ++i) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    const double jitter_s = (static_cast<double>(seed >> 40) / 16777216.0 - 0.5) * 0.02;
    client.step(10.0 + 0.05 * i + jitter_s);
    RxFrame rx;
    while (base->receive(rx, 0) == RecvResult::frame) wheel += rx.frame.can_id == proto::kWheelCmdId;
  }
  EXPECT_EQ(wheel, 100);
}

// A host stall through the whole stack (BaseClient, SEQPACKET link, BaseEmulator): with 50 ms
// commands and the 200 ms watchdog, a 150 ms gap between two commands is tolerated and the
// wheels keep the command; a 250 ms gap trips the watchdog and the wheels stop.
struct StallOutcome {
  bool faulted = false;
  double min_speed_mps = 1e9;
  double final_speed_mps = 0.0;
  std::uint64_t resyncs_during = 0;
};
StallOutcome host_stall_of(double gap_s) {
  Rig rig;
  rig.client->set_wheel_speeds(0.8, 0.8);
  rig.run_for(2.0);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.8, 1e-9);
  const auto applied = rig.emulator->stats().wheel_cmds_applied;
  while (rig.emulator->stats().wheel_cmds_applied == applied) rig.tick();  // a command just went out
  const auto resyncs0 = rig.emulator->stats().resyncs;
  StallOutcome out;
  auto watch = [&] { out.min_speed_mps = std::min(out.min_speed_mps, rig.emulator->left_speed_mps()); };
  rig.stall_host(gap_s, watch);
  rig.run_for(0.5, watch);
  out.resyncs_during = rig.emulator->stats().resyncs - resyncs0;
  out.faulted = rig.emulator->faulted();
  out.final_speed_mps = rig.emulator->left_speed_mps();
  EXPECT_EQ(rig.client->status().faulted, out.faulted);
  return out;
}

TEST(BaseClient, HostStallOf150msIsToleratedAndTheWheelsKeepTheCommand) {
  const StallOutcome s = host_stall_of(0.15);
  EXPECT_FALSE(s.faulted);
  EXPECT_EQ(s.resyncs_during, 0u) << "a tolerated gap made the next command a resync frame";
  EXPECT_NEAR(s.min_speed_mps, 0.8, 1e-9);
  EXPECT_NEAR(s.final_speed_mps, 0.8, 1e-9);
}

TEST(BaseClient, HostStallOf250msTripsTheWatchdogAndTheWheelsStop) {
  const StallOutcome s = host_stall_of(0.25);
  EXPECT_TRUE(s.faulted);
  EXPECT_EQ(s.final_speed_mps, 0.0);
}

TEST(BaseClient, FivePercentDroppedBothWays) {
  Rig rig({}, 42);
  FaultConfig fc = rig.faults->config();
  fc.drop_fraction = 0.05;
  rig.faults->set_config(fc);
  rig.client->set_wheel_speeds(0.6, 0.6);
  int link_down_ticks = 0;
  rig.run_for(30.0, [&] { link_down_ticks += rig.t_s > 0.5 && !rig.client->link_ok(rig.t_s); });
  EXPECT_GT(rig.faults->fault_stats().dropped, 250u);
  // Three wheel commands lost in a row (a 200 ms gap) would trip the watchdog; at 5 % that is
  // 1 in 8000 commands, and this seed's 600 commands have no such run.
  EXPECT_EQ(rig.emulator->stats().watchdog_trips, 0u);
  EXPECT_FALSE(rig.emulator->faulted());
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.6, 1e-9);
  // Encoder staleness is 5 frames: a drop of one or two frames does not take the link down.
  EXPECT_LT(link_down_ticks, 5);
  EXPECT_EQ(rig.client->stats().rx_crc_errors, 0u);
  EXPECT_GT(rig.client->encoders().samples, 2700u);
}

TEST(BaseClient, OnePercentCorruptedIsDetectedEveryTime) {
  Rig rig({}, 7);
  FaultConfig fc = rig.faults->config();
  fc.corrupt_fraction = 0.01;
  rig.faults->set_config(fc);
  rig.client->set_wheel_speeds(0.3, -0.3);
  std::uint64_t tx_corrupted = 0;
  // Count what the injector damaged on each path separately: send first, then receive.
  rig.run_for(30.0);
  tx_corrupted = rig.faults->fault_stats().corrupted;
  ASSERT_GT(tx_corrupted, 50u);
  // Every damaged frame was rejected by one side or the other, none was applied.
  EXPECT_EQ(rig.emulator->stats().crc_errors + rig.client->stats().rx_crc_errors, tx_corrupted);
  EXPECT_GT(rig.emulator->stats().crc_errors, 0u);
  EXPECT_GT(rig.client->stats().rx_crc_errors, 0u);
  EXPECT_EQ(rig.emulator->stats().watchdog_trips, 0u);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.3, 1e-9);
  EXPECT_NEAR(rig.emulator->right_speed_mps(), -0.3, 1e-9);
  EXPECT_TRUE(rig.client->link_ok(rig.t_s));
  // The base reports its counts back.
  EXPECT_EQ(rig.client->status().crc_errors, rig.emulator->stats().crc_errors);
}

TEST(BaseClient, OneSecondSilenceThenCleanRecovery) {
  Rig rig;
  rig.client->set_wheel_speeds(0.5, 0.5);
  rig.run_for(2.0);
  ASSERT_TRUE(rig.client->drive_ready(rig.t_s));
  rig.faults->set_silence(true);
  rig.run_for(1.0);
  EXPECT_FALSE(rig.client->link_ok(rig.t_s));
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);  // the base stopped on its own
  rig.faults->set_silence(false);
  // Frames resume: the link is back within a few feedback periods, with the fault visible.
  double link_back_s = -1;
  const double resume_s = rig.t_s;
  rig.run_for(0.5, [&] {
    if (link_back_s < 0 && rig.client->link_ok(rig.t_s)) link_back_s = rig.t_s;
  });
  ASSERT_GT(link_back_s, 0);
  EXPECT_LE(link_back_s - resume_s, 0.15);
  EXPECT_TRUE(rig.client->status().faulted);
  EXPECT_TRUE(rig.client->status().fault_bits & proto::kFaultWatchdog);
  EXPECT_FALSE(rig.client->drive_ready(rig.t_s));
  EXPECT_GT(rig.client->stats().resyncs, 0u);
  // Encoder counts stay continuous across the gap.
  EXPECT_NEAR(static_cast<double>(rig.client->encoders().left_ticks),
              static_cast<double>(rig.emulator->left_ticks()), 1.0);
  rig.client->rearm();
  rig.client->set_wheel_speeds(0.0, 0.0);  // the base moves again only after a zero command
  rig.run_for(0.3);
  rig.client->set_wheel_speeds(0.5, 0.5);
  rig.run_for(1.0);
  EXPECT_TRUE(rig.client->drive_ready(rig.t_s));
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.5, 1e-9);
  EXPECT_EQ(rig.emulator->stats().watchdog_trips, 1u);
}

// Bus-off as the SocketCAN driver reports it (error frames), carried over the SEQPACKET
// link: while the controller is off the bus the link is down; after the restart it is up.
TEST(BaseClient, BusOffTakesTheLinkDownUntilRestart) {
  Rig rig;
  rig.run_for(0.5);
  ASSERT_TRUE(rig.client->link_ok(rig.t_s));
  ASSERT_EQ(rig.base_end->send(make_bus_off_frame()), SendResult::sent);
  rig.faults->set_silence(true);  // nothing passes while off the bus
  rig.run_for(0.3);
  EXPECT_TRUE(rig.client->transport_stats().bus_off);
  EXPECT_FALSE(rig.client->link_ok(rig.t_s));
  rig.faults->set_silence(false);
  rig.run_for(0.1);
  EXPECT_FALSE(rig.client->link_ok(rig.t_s));  // frames flow, but the controller said bus-off
  ASSERT_EQ(rig.base_end->send(make_restarted_frame()), SendResult::sent);
  rig.run_for(0.2);
  EXPECT_FALSE(rig.client->transport_stats().bus_off);
  EXPECT_TRUE(rig.client->link_ok(rig.t_s));
  EXPECT_EQ(rig.client->stats().rx_error_frames, 2u);
}

TEST(BaseClient, StepDoesNotAllocate) {
  Rig rig;
  rig.client->set_wheel_speeds(0.4, 0.4);
  rig.run_for(0.5);
  const std::uint64_t before = g_allocations.load();
  for (int i = 0; i < 500; ++i) {
    rig.t_s += 0.01;
    rig.now_us = static_cast<std::int64_t>(rig.t_s * 1e6);
    rig.client->set_wheel_speeds(0.4 + 1e-3 * (i % 10), 0.4);
    rig.client->set_tool(i % 100 < 50);
    rig.client->step(rig.t_s);
    rig.emulator->step(rig.t_s);
  }
  EXPECT_EQ(g_allocations.load() - before, 0u);
}

TEST(BaseClient, ClampsAndRejectsNonFiniteSpeeds) {
  Rig rig;
  rig.client->set_wheel_speeds(50.0, std::nan(""));
  rig.run_for(3.0);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 1.5, 1e-9);  // the base's own limit
  EXPECT_EQ(rig.emulator->right_speed_mps(), 0.0);
}

}  // namespace
}  // namespace swath::fw
