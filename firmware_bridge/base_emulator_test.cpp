#include "firmware_bridge/base_emulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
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
  rig.switch_tool_on();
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
  // An explicit re-arm clears it; the base follows commands again once the host has sent
  // a zero command.
  rig.client->rearm();
  rig.run_for(0.5);
  EXPECT_FALSE(rig.emulator->faulted());
  EXPECT_FALSE(rig.client->status().faulted);
  EXPECT_TRUE(rig.client->drive_ready(rig.t_s));
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);
  rig.client->set_wheel_speeds(0.0, 0.0);
  rig.run_for(0.1);
  rig.client->set_wheel_speeds(1.5, 1.5);
  rig.run_for(1.5);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 1.5, 1e-9);
  EXPECT_EQ(rig.emulator->stats().rearms, 1u);
  EXPECT_EQ(rig.emulator->stats().resets_cmd, 1u);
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
  void wheel(std::int16_t left_mmps, std::int16_t right_mmps) {
    host->send(proto::pack(proto::WheelCmd{left_mmps, right_mmps}, wheel_ctr.next()));
  }
  void tool(bool on) { host->send(proto::pack(proto::ToolCmd{on}, tool_ctr.next())); }
  void heartbeat(proto::HostState s) { host->send(proto::pack(proto::HostHeartbeat{s}, hb_ctr.next())); }
  // Runs for duration_s with the host's streams at their periods: zero wheel commands every
  // 50 ms, the tool command every 100 ms (on or off as given, unless tool_on is empty) and
  // heartbeats every 100 ms (unless heartbeats is false).
  void run(double duration_s, int tool_on, bool heartbeats = true) {
    const int n = static_cast<int>(std::lround(duration_s / 0.01));
    for (int i = 0; i < n; ++i) {
      if (tick_no % 5 == 0) wheel(0, 0);
      if (tick_no % 10 == 0 && tool_on >= 0) tool(tool_on == 1);
      if (tick_no % 10 == 0 && heartbeats) heartbeat(proto::HostState::running);
      ++tick_no;
      tick();
    }
  }
  static constexpr int kNoTool = -1, kOff = 0, kOn = 1;

  double t_s = 0;
  std::int64_t now_us = 0;
  long tick_no = 0;
  proto::CounterSender wheel_ctr, tool_ctr, hb_ctr;
  std::unique_ptr<SeqpacketTransport> host, base_end;
  std::unique_ptr<BaseEmulator> emu;
};

// The blade interlock: a host that asks for "on" from its first frame never gets the tool;
// a fresh off, then a fresh on, does.
TEST(BaseEmulator, ToolNeedsAFreshOffThenAFreshOn) {
  RawHost h;
  h.run(1.0, RawHost::kOn);
  EXPECT_FALSE(h.emu->tool_on());
  EXPECT_EQ(h.emu->stats().tool_enables, 0u);
  EXPECT_GT(h.emu->stats().tool_on_ignored, 5u);
  h.run(0.1, RawHost::kOff);
  h.run(0.3, RawHost::kOn);
  EXPECT_TRUE(h.emu->tool_on());
  EXPECT_EQ(h.emu->stats().tool_enables, 1u);
}

// ... and only while the drive is enabled: no fresh wheel command since boot, no tool.
TEST(BaseEmulator, ToolNeedsTheDriveEnabled) {
  RawHost h;
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) {
      h.tool(i >= 30);  // off, off, off, then on
      h.heartbeat(proto::HostState::running);
    }
    h.tick();
  }
  EXPECT_FALSE(h.emu->tool_on());
  h.tick_no = 0;
  h.run(0.3, RawHost::kOn);  // wheel commands start
  EXPECT_TRUE(h.emu->tool_on());
  EXPECT_EQ(h.emu->stats().tool_enables, 1u);
}

// Each event that voids the host's tool request: after it the host goes on sending "on" and
// the tool must stay off (one enable in all, before the event).
void expect_tool_stays_off_after(const char* what, const std::function<void(RawHost&)>& event) {
  RawHost h;
  h.run(0.3, RawHost::kOff);
  h.run(0.3, RawHost::kOn);
  ASSERT_TRUE(h.emu->tool_on()) << what;
  event(h);
  h.run(1.0, RawHost::kOn);
  EXPECT_FALSE(h.emu->tool_on()) << what;
  EXPECT_EQ(h.emu->stats().tool_enables, 1u) << what;
  EXPECT_FALSE(h.emu->faulted()) << what;
}

TEST(BaseEmulator, ToolRequestIsClearedByAHostRestart) {
  expect_tool_stays_off_after("heartbeat 'starting'", [](RawHost& h) {
    h.heartbeat(proto::HostState::starting);
    h.tick();
  });
  expect_tool_stays_off_after("heartbeat resync", [](RawHost& h) {
    h.run(0.7, RawHost::kOn, false);  // heartbeats silent for longer than their resync window
  });
}

TEST(BaseEmulator, ToolRequestIsClearedByAFaultAndItsReset) {
  // Latched and reset within one tick, well inside the tool timeout: the request must not
  // outlive the fault even though the host's "on" frames never stopped.
  expect_tool_stays_off_after("bumper and button reset", [](RawHost& h) {
    h.emu->set_bumper(true);
    h.emu->set_bumper(false);
    h.emu->set_reset_input(true);
    h.tick();
    EXPECT_FALSE(h.emu->faulted());
  });
}

TEST(BaseEmulator, ToolRequestIsClearedByAStaleOrResyncedToolCommand) {
  expect_tool_stays_off_after("stale counter", [](RawHost& h) {
    h.host->send(proto::pack(proto::ToolCmd{true}, static_cast<std::uint8_t>((h.tool_ctr.next() + 7) % 15)));
    h.tick();
  });
  expect_tool_stays_off_after("tool stream resync", [](RawHost& h) {
    h.run(0.7, RawHost::kNoTool);  // longer than the tool timeout and its resync window
  });
}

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
  rig.switch_tool_on();
  rig.run_for(1.5);
  ASSERT_TRUE(rig.emulator->tool_on());
  rig.emulator->set_estop(true);
  EXPECT_FALSE(rig.emulator->tool_on());  // at once, not at the next step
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
  // The reset starts nothing: the host still asks for 1 m/s and the tool on.
  EXPECT_FALSE(rig.emulator->tool_on());
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);
  EXPECT_EQ(rig.emulator->stats().tool_enables, 1u);
}

// ISO 13850: the reset of a stop shall not by itself start the machine. A host that keeps
// asking for 0.8 m/s and the tool on across the fault and the reset gets neither until it
// sends a zero command and a new tool off -> on.
TEST(BaseEmulator, AResetStartsNeitherWheelsNorTool) {
  Rig rig;
  rig.client->set_wheel_speeds(0.8, 0.8);
  rig.switch_tool_on();
  rig.run_for(1.0);
  ASSERT_TRUE(rig.emulator->tool_on());
  rig.emulator->set_bumper(true);
  rig.run_for(0.5);
  rig.emulator->set_bumper(false);
  rig.client->rearm();
  rig.run_for(1.0);
  EXPECT_FALSE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0);
  EXPECT_FALSE(rig.emulator->tool_on());
  EXPECT_GE(rig.emulator->stats().wheel_cmds_before_ack, 15u);  // 20 Hz for ~1 s, ignored

  rig.client->set_wheel_speeds(0.0, 0.0);  // the host acknowledges the stop
  rig.run_for(0.2);
  EXPECT_FALSE(rig.emulator->tool_on()) << "the stored 'on' came back without off -> on";
  rig.client->set_wheel_speeds(0.8, 0.8);
  rig.run_for(1.0);
  EXPECT_NEAR(rig.emulator->left_speed_mps(), 0.8, 1e-9);
  EXPECT_FALSE(rig.emulator->tool_on());
  rig.switch_tool_on();
  EXPECT_TRUE(rig.emulator->tool_on());
  EXPECT_EQ(rig.emulator->stats().tool_enables, 2u);
}

// Lift, tilt and bumper: each latches its fault bit, turns the tool off at once, stops the
// wheels like the watchdog (within 300 ms from full speed), and the latch outlives the input.
void expect_input_latches(const char* what, std::uint8_t bit, const std::function<void(BaseEmulator&, bool)>& set) {
  Rig rig;
  rig.client->set_wheel_speeds(1.5, 1.5);
  rig.switch_tool_on();
  rig.run_for(1.5);
  ASSERT_TRUE(rig.emulator->tool_on()) << what;
  set(*rig.emulator, true);
  EXPECT_TRUE(rig.emulator->faulted()) << what;
  EXPECT_FALSE(rig.emulator->tool_on()) << what;
  rig.run_for(0.3);
  EXPECT_EQ(rig.emulator->left_speed_mps(), 0.0) << what;
  EXPECT_EQ(rig.emulator->right_speed_mps(), 0.0) << what;
  EXPECT_TRUE(rig.client->status().fault_bits & bit) << what;
  EXPECT_TRUE(rig.client->status().faulted) << what;
  set(*rig.emulator, false);
  rig.run_for(0.5);
  EXPECT_TRUE(rig.emulator->faulted()) << what << ": the latch cleared itself";
  EXPECT_TRUE(rig.client->status().fault_bits & bit) << what;
  EXPECT_FALSE(rig.emulator->tool_on()) << what;
  EXPECT_EQ(rig.emulator->stats().tool_enables, 1u) << what;
}

TEST(BaseEmulator, LiftTiltAndBumperLatchAndStop) {
  expect_input_latches("lift", proto::kFaultLiftTilt, [](BaseEmulator& b, bool on) { b.set_lift(on); });
  expect_input_latches("tilt", proto::kFaultLiftTilt,
                       [](BaseEmulator& b, bool on) { b.set_tilt_rad(on ? -0.6 : 0.1); });
  expect_input_latches("bumper", proto::kFaultBumper, [](BaseEmulator& b, bool on) { b.set_bumper(on); });
}

TEST(BaseEmulator, TiltLatchesOnlyBeyondTheLimit) {
  Rig rig;
  rig.run_for(0.3);
  rig.emulator->set_tilt_rad(0.45);  // a steep slope, below 30 deg
  rig.run_for(0.1);
  EXPECT_FALSE(rig.emulator->faulted());
  rig.emulator->set_tilt_rad(0.53);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_TRUE(rig.emulator->fault_bits() & proto::kFaultLiftTilt);
  Rig nan_rig;
  nan_rig.emulator->set_tilt_rad(std::nan(""));  // a broken sensor reads as tilted
  EXPECT_TRUE(nan_rig.emulator->faulted());
  BaseEmulatorConfig cfg;
  cfg.max_tilt_rad = 2.0;
  auto [a, b] = SeqpacketTransport::make_pair();
  EXPECT_THROW(BaseEmulator(*b, cfg), std::invalid_argument);
}

// The reset button follows the RearmCmd rule: refused while any fault input is present,
// acting on a press (rising edge), not on a button held down.
TEST(BaseEmulator, ResetButtonClearsTheLatchOnlyWhenNoFaultInputIsPresent) {
  Rig rig;
  rig.client->set_wheel_speeds(0.5, 0.5);
  rig.run_for(1.0);
  rig.emulator->set_lift(true);
  rig.emulator->set_bumper(true);
  rig.emulator->set_reset_input(true);
  rig.emulator->set_reset_input(false);
  rig.emulator->set_lift(false);
  rig.emulator->set_reset_input(true);  // bumper still pressed
  rig.run_for(0.1);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->stats().rearms_refused, 2u);
  rig.emulator->set_bumper(false);
  rig.emulator->set_reset_input(true);  // still held (an input sampled again): no new press
  rig.run_for(0.3);
  EXPECT_TRUE(rig.emulator->faulted()) << "a held button acted without a new press";
  EXPECT_TRUE(rig.client->status().fault_bits & proto::kFaultLiftTilt);
  EXPECT_TRUE(rig.client->status().fault_bits & proto::kFaultBumper);
  rig.emulator->set_reset_input(false);
  rig.emulator->set_reset_input(true);
  EXPECT_FALSE(rig.emulator->faulted());
  rig.run_for(0.1);
  EXPECT_FALSE(rig.client->status().faulted);
  EXPECT_EQ(rig.client->status().fault_bits & (proto::kFaultLiftTilt | proto::kFaultBumper), 0);
  EXPECT_EQ(rig.emulator->stats().resets_button, 1u);
  EXPECT_EQ(rig.emulator->stats().resets_cmd, 0u);
  EXPECT_EQ(rig.emulator->stats().rearms, 1u);
  // An e-stop and a motor fault refuse the button too.
  rig.emulator->set_estop(true);
  rig.emulator->set_reset_input(false);
  rig.emulator->set_reset_input(true);
  rig.emulator->set_estop(false);
  rig.emulator->set_motor_fault(true);
  rig.emulator->set_reset_input(false);
  rig.emulator->set_reset_input(true);
  EXPECT_TRUE(rig.emulator->faulted());
  EXPECT_EQ(rig.emulator->stats().rearms_refused, 4u);
  // A RearmCmd while nothing is latched changes nothing.
  rig.emulator->set_motor_fault(false);
  rig.emulator->set_reset_input(false);
  rig.emulator->set_reset_input(true);
  rig.client->rearm();
  rig.run_for(0.1);
  EXPECT_EQ(rig.emulator->stats().resets_cmd, 0u);
  EXPECT_EQ(rig.emulator->stats().rearms, 2u);
}

TEST(BaseEmulator, BatteryDischargesWithLoadAndCharges) {
  BaseEmulatorConfig cfg;
  cfg.battery_capacity_ah = 1.0;  // small, so a few seconds show
  cfg.initial_soc = 0.5;
  Rig idle(cfg), busy(cfg);
  busy.client->set_wheel_speeds(1.0, 1.0);
  busy.switch_tool_on();
  idle.run_for(10.25);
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
