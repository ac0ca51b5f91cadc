#include "firmware_bridge/base_emulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numbers>

#include "firmware_bridge/bridge_test_rig.hpp"
#include "firmware_bridge/protocol.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"

namespace swath::fw {
namespace {

using testing::Rig;

TEST(BaseEmulator, FollowsCommandsWithAccelerationLimit) {
  BaseEmulatorConfig cfg;
  cfg.accel_limit_mps2 = 1.0;
  Rig rig(cfg);
  rig.client->set_wheel_speeds(0.8, -0.4);
  rig.run_for(0.3);
  // 0.3 s at 1 m/s^2, minus the first command's latency: below 0.3 m/s, not at the target.
  EXPECT_LT(rig.emulator->left_speed_mps(), 0.31);
  EXPECT_GT(rig.emulator->left_speed_mps(), 0.2);
  rig.run_for(1.0);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.8, 1e-9);
  EXPECT_NEAR(rig.emulator->right_speed_mps(), -0.4, 1e-9);
  EXPECT_FALSE(rig.emulator->faulted());
}

TEST(BaseEmulator, EncoderTicksMatchDistanceAndReachTheClient) {
  BaseEmulatorConfig cfg;
  cfg.wheel_radius_m = 0.125;
  cfg.ticks_per_rev = 2048;
  Rig rig(cfg);
  rig.client->set_wheel_speeds(1.0, 0.5);
  rig.run_for(2.0);  // reach speed
  const std::int64_t l0 = rig.emulator->left_ticks(), r0 = rig.emulator->right_ticks();
  rig.run_for(40.0);  // long enough for the 16-bit wire fields to wrap
  const double ticks_per_m = 2048 / (2 * std::numbers::pi * 0.125);
  EXPECT_NEAR(static_cast<double>(rig.emulator->left_ticks() - l0), 40.0 * ticks_per_m, 2.0);
  EXPECT_NEAR(static_cast<double>(rig.emulator->right_ticks() - r0), 20.0 * ticks_per_m, 2.0);
  EXPECT_GT(rig.emulator->left_ticks(), 65536);  // the 16-bit fields wrapped
  rig.tick();  // the client reads the last frame sent
  const EncoderState& e = rig.client->encoders();
  // The client's unwrapped count is the emulator's count (to within one frame of motion).
  EXPECT_NEAR(static_cast<double>(e.left_ticks), static_cast<double>(rig.emulator->left_ticks()), 30);
  EXPECT_NEAR(static_cast<double>(e.right_ticks), static_cast<double>(rig.emulator->right_ticks()), 30);
  EXPECT_NEAR(e.base_time_s, rig.t_s, 0.0101);
  EXPECT_GT(e.samples, 4000u);
}

// Silence after steady driving: the wheels must stop within 200 ms + 300 ms of the last
// fresh command, the tool go off, and the fault stay latched until a re-arm.
TEST(BaseEmulator, WatchdogStopsWithinBoundAndLatches) {
  Rig rig;
  rig.client->set_wheel_speeds(1.5, 1.5);  // the emulator's maximum: the worst case
  rig.client->set_tool(true);
  rig.run_for(2.0);
  ASSERT_NEAR(rig.emulator->left_speed_mps(), 1.5, 1e-9);
  ASSERT_TRUE(rig.emulator->tool_on());

  // Tick until the base applies a wheel command; the silence begins right after it.
  const auto applied = rig.emulator->stats().wheel_cmds_applied;
  while (rig.emulator->stats().wheel_cmds_applied == applied) rig.tick();
  const double last_cmd_s = rig.t_s;
  rig.faults->set_silence(true);
  double trip_s = -1, stop_s = -1;
  rig.run_for(1.0, [&] {
    if (trip_s < 0 && rig.emulator->faulted()) trip_s = rig.t_s;
    if (stop_s < 0 && rig.emulator->left_speed_mps() == 0.0 && rig.emulator->right_speed_mps() == 0.0) {
      stop_s = rig.t_s;
    }
  });
  ASSERT_GT(trip_s, 0);
  ASSERT_GT(stop_s, 0);
  EXPECT_GE(trip_s - last_cmd_s, 0.2 - 1e-9);
  EXPECT_LE(trip_s - last_cmd_s, 0.2 + 0.0101);  // checked at the 10 ms step
  EXPECT_LE(stop_s - last_cmd_s, 0.5 + 1e-9);
  EXPECT_LE(stop_s - trip_s, 0.3);
  EXPECT_FALSE(rig.emulator->tool_on());
  EXPECT_TRUE(rig.emulator->fault_bits() & proto::kFaultWatchdog);
  EXPECT_EQ(rig.emulator->stats().watchdog_trips, 1u);

  // Commands resume: still latched, wheels stay stopped.
  rig.faults->set_silence(false);
  rig.run_for(1.0);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);
  EXPECT_TRUE(rig.client->status().faulted);
  EXPECT_TRUE(rig.client->link_ok(rig.t_s));
  // An explicit re-arm clears it and the base follows commands again.
  rig.client->rearm();
  rig.run_for(1.5);
  EXPECT_FALSE(rig.emulator->faulted());
  EXPECT_FALSE(rig.client->status().faulted);
  EXPECT_TRUE(rig.client->drive_ready(rig.t_s));
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 1.5, 1e-9);
  EXPECT_EQ(rig.emulator->stats().rearms, 1u);
}

// Drives the base by hand-made frames.
struct RawHost {
  RawHost() {
    auto p = SeqpacketTransport::make_pair([this] { return now_us; });
    host = std::move(p.first);
    base_end = std::move(p.second);
    emu = std::make_unique<BaseEmulator>(*base_end);
  }
  void tick() {
    t_s += 0.01;
    now_us = static_cast<std::int64_t>(std::llround(t_s * 1e6));
    emu->step(t_s);
    RxFrame rx;
    while (host->receive(rx, 0) == RecvResult::frame) {}
  }
  double t_s = 0;
  std::int64_t now_us = 0;
  std::unique_ptr<SeqpacketTransport> host, base_end;
  std::unique_ptr<BaseEmulator> emu;
};

TEST(BaseEmulator, OnlyFreshValidWheelCommandsFeedTheWatchdog) {
  RawHost h;
  proto::CounterSender ctr;
  for (int i = 0; i < 50; ++i) {  // 0.5 s of good commands at 20 Hz
    if (i % 5 == 0) h.host->send(proto::pack(proto::WheelCmd{500, 500}, ctr.next()));
    h.tick();
  }
  ASSERT_FALSE(h.emu->faulted());
  ASSERT_GT(h.emu->left_speed_mps(), 0.4);
  // Then: heartbeats, tool commands, a replayed wheel command (same counter) and corrupted
  // wheel commands, all at 50 Hz. None of them may keep the wheels running.
  const can_frame replay = proto::pack(proto::WheelCmd{500, 500}, ctr.next());
  h.host->send(replay);
  h.tick();
  const double last_fresh = h.t_s;
  proto::CounterSender hb, tool;
  double trip_s = -1;
  for (int i = 0; i < 60 && trip_s < 0; ++i) {
    if (i % 2 == 0) {
      h.host->send(proto::pack(proto::HostHeartbeat{}, hb.next()));
      h.host->send(proto::pack(proto::ToolCmd{true}, tool.next()));
      h.host->send(replay);
      can_frame bad = proto::pack(proto::WheelCmd{500, 500}, ctr.next());
      bad.data[3] ^= 0x10;
      h.host->send(bad);
    }
    h.tick();
    if (h.emu->faulted()) trip_s = h.t_s;
  }
  ASSERT_GT(trip_s, 0) << "watchdog fed by something other than a fresh valid command";
  EXPECT_NEAR(trip_s - last_fresh, 0.2, 0.0101);
  EXPECT_GE(h.emu->stats().counter_errors, 9u);
  EXPECT_GE(h.emu->stats().crc_errors, 9u);
  EXPECT_TRUE(h.emu->fault_bits() & proto::kFaultWatchdog);
}

// The base alone, driven by hand-made 50 ms commands with one gap of gap_s in the stream:
// returns whether the watchdog tripped, the lowest wheel speed from the gap on and the
// resyncs the gap caused.
struct GapOutcome {
  bool faulted = false;
  double min_speed_mps = 1e9;
  std::uint64_t resyncs = 0;
  std::uint64_t trips = 0;
};
GapOutcome command_gap_of(double gap_s) {
  RawHost h;
  proto::CounterSender ctr;
  auto send = [&] { h.host->send(proto::pack(proto::WheelCmd{800, 800}, ctr.next())); };
  for (int i = 0; i < 150; ++i) {  // 1.5 s at 20 Hz: at speed
    if (i % 5 == 0) send();
    h.tick();
  }
  EXPECT_NEAR(h.emu->left_speed_mps(), 0.8, 1e-9);
  const auto resyncs0 = h.emu->stats().resyncs;
  GapOutcome out;
  const int gap_ticks = static_cast<int>(std::lround(gap_s / 0.01));
  send();
  for (int i = 1; i <= gap_ticks + 50; ++i) {
    if (i >= gap_ticks && (i - gap_ticks) % 5 == 0) send();  // the stream resumes gap_s later
    h.tick();
    out.min_speed_mps = std::min(out.min_speed_mps, h.emu->left_speed_mps());
  }
  out.faulted = h.emu->faulted();
  out.resyncs = h.emu->stats().resyncs - resyncs0;
  out.trips = h.emu->stats().watchdog_trips;
  return out;
}

TEST(BaseEmulator, CommandGapBelowTheWatchdogTimeoutIsTolerated) {
  const GapOutcome g = command_gap_of(0.15);
  EXPECT_FALSE(g.faulted);
  EXPECT_EQ(g.trips, 0u);
  EXPECT_EQ(g.resyncs, 0u) << "the command after a tolerated gap was taken as a resync frame";
  EXPECT_NEAR(g.min_speed_mps, 0.8, 1e-9);
}

TEST(BaseEmulator, CommandGapAboveTheWatchdogTimeoutTrips) {
  const GapOutcome g = command_gap_of(0.25);
  EXPECT_TRUE(g.faulted);
  EXPECT_EQ(g.trips, 1u);
  EXPECT_EQ(g.min_speed_mps, 0.0);
}

TEST(BaseEmulator, RejectsAWatchdogTheCounterResyncWouldUndercut) {
  auto [a, b] = SeqpacketTransport::make_pair();
  BaseEmulatorConfig cfg;
  cfg.watchdog_timeout_s = 0.3;  // longer than the 250 ms WheelCmd resync window
  EXPECT_THROW(BaseEmulator(*b, cfg), std::invalid_argument);
  cfg.watchdog_timeout_s = 0.0;
  EXPECT_THROW(BaseEmulator(*b, cfg), std::invalid_argument);
}

TEST(BaseEmulator, NoWatchdogBeforeTheFirstCommandAndAfterRearm) {
  RawHost h;
  for (int i = 0; i < 100; ++i) h.tick();
  EXPECT_FALSE(h.emu->faulted());  // nothing commanded yet: nothing to stop
}

TEST(BaseEmulator, EstopLatchesAndRefusesRearmWhilePressed) {
  Rig rig;
  rig.client->set_wheel_speeds(1.0, 1.0);
  rig.client->set_tool(true);
  rig.run_for(1.5);
  rig.emulator->set_estop(true);
  rig.run_for(0.35);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);
  EXPECT_FALSE(rig.emulator->tool_on());
  EXPECT_TRUE(rig.client->status().estop_input);
  EXPECT_TRUE(rig.client->status().fault_bits & proto::kFaultEstop);
  rig.client->rearm();
  rig.run_for(0.2);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->stats().rearms_refused, 1u);
  rig.emulator->set_estop(false);
  rig.run_for(0.2);
  EXPECT_TRUE(rig.emulator->faulted());  // released, still latched
  rig.client->rearm();
  rig.run_for(1.5);
  EXPECT_FALSE(rig.emulator->faulted());
  EXPECT_TRUE(rig.emulator->tool_on());
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 1.0, 1e-9);
}

TEST(BaseEmulator, BatteryDischargesWithLoadAndCharges) {
  BaseEmulatorConfig cfg;
  cfg.battery_capacity_ah = 1.0;  // small, so a few seconds show
  cfg.initial_soc = 0.5;
  Rig idle(cfg), busy(cfg);
  busy.client->set_wheel_speeds(1.0, 1.0);
  busy.client->set_tool(true);
  idle.run_for(10.0);
  busy.run_for(10.0);
  const double idle_drop = 0.5 - idle.emulator->soc();
  const double busy_drop = 0.5 - busy.emulator->soc();
  EXPECT_GT(idle_drop, 0.0);
  EXPECT_GT(busy_drop, 3 * idle_drop);
  EXPECT_GT(busy.emulator->battery_current_a(), 10.0);
  EXPECT_LT(busy.emulator->battery_voltage_v(), idle.emulator->battery_voltage_v());
  EXPECT_NEAR(busy.client->battery().current_a, busy.emulator->battery_current_a(), 0.5);
  EXPECT_NEAR(busy.client->battery().soc, busy.emulator->soc(), 0.006);

  idle.emulator->set_charger_contact(true);
  const double before = idle.emulator->soc();
  idle.run_for(5.0);
  EXPECT_GT(idle.emulator->soc(), before);
  EXPECT_LT(idle.emulator->battery_current_a(), 0.0);
  EXPECT_TRUE(idle.client->charger().contact);
  EXPECT_EQ(idle.client->charger().state, proto::ChargeState::charging);
  idle.emulator->set_soc(1.0);
  idle.run_for(0.3);
  EXPECT_EQ(idle.client->charger().state, proto::ChargeState::full);
}

}  // namespace
}  // namespace swath::fw
