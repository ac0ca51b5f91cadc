// The base firmware's C code (swath_fw_base.h) on a simulated board, driven as on the MCU: the
// main loop polls every millisecond, frames are built with the firmware's own encoder and
// every hook call is recorded. The protocol rules of PROTOCOL.md with the same assertions as the
// emulator's tests (base_emulator_test.cpp): counter repeats, jumps and resyncs, stale frames,
// the watchdog just below and at its limit, the latches and the operator reset, the blade
// interlock, the boot sequence and version frame, telemetry scaling and the clock's wrap.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <vector>

#include "firmware_bridge/firmware/swath_fw_base.h"

namespace {

struct Board {
  explicit Board(swath_fw_config cfg = swath_fw_default_config(), std::uint32_t start_ms = 0) : ms(start_ms) {
    swath_fw_hw hw{};
    hw.ctx = this;
    hw.millis = [](void* c) { return static_cast<Board*>(c)->ms; };
    hw.can_receive = [](void* c, swath_fw_frame* out) {
      auto* b = static_cast<Board*>(c);
      if (b->rx.empty()) return SWATH_FW_RX_NONE;
      *out = b->rx.front();
      b->rx.pop_front();
      return SWATH_FW_RX_FRAME;
    };
    hw.can_send = [](void* c, const swath_fw_frame* f, std::uint32_t) {
      static_cast<Board*>(c)->tx.push_back(*f);
      return 0;
    };
    hw.set_wheels = [](void* c, std::int16_t l, std::int16_t r, std::uint32_t ramp) {
      auto* b = static_cast<Board*>(c);
      b->left_mm_s = l, b->right_mm_s = r, b->ramp_mm_s2 = ramp;
      ++b->wheel_calls;
    };
    hw.set_tool = [](void* c, std::uint8_t on) { static_cast<Board*>(c)->tool = on; };
    hw.read_encoders = [](void* c, std::int32_t* l, std::int32_t* r) {
      *l = static_cast<Board*>(c)->enc_left, *r = static_cast<Board*>(c)->enc_right;
    };
    hw.read_inputs = [](void* c, swath_fw_inputs* out) { *out = static_cast<Board*>(c)->inputs; };
    hw.read_power = [](void* c, swath_fw_power* out) { *out = static_cast<Board*>(c)->power; };
    init_result = swath_fw_init(&fw, &cfg, &hw);
  }

  // The main loop: one poll per millisecond for n ms.
  void run_ms(std::uint32_t n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      ++ms;
      swath_fw_poll(&fw);
    }
  }
  void boot() { swath_fw_poll(&fw); }
  // An input changes (the GPIO interrupt's flag, serviced at once).
  void set(std::uint8_t swath_fw_inputs::*input, bool on) {
    inputs.*input = on ? 1 : 0;
    swath_fw_inputs_changed(&fw);
  }
  void tilt(std::int32_t urad) {
    inputs.tilt_urad = urad;
    swath_fw_inputs_changed(&fw);
  }

  void wheel(std::int16_t l, std::int16_t r) { wheel_at(l, r, swath_fw_counter_tx_next(&wheel_ctr)); }
  void wheel_at(std::int16_t l, std::int16_t r, std::uint8_t counter) {
    swath_fw_wheel_cmd m{l, r};
    swath_fw_frame f;
    swath_fw_encode_wheel_cmd(&m, counter, &f);
    rx.push_back(f);
  }
  void tool_cmd(bool on) { tool_at(on, swath_fw_counter_tx_next(&tool_ctr)); }
  void tool_at(bool on, std::uint8_t counter) {
    swath_fw_tool_cmd m{static_cast<std::uint8_t>(on)};
    swath_fw_frame f;
    swath_fw_encode_tool_cmd(&m, counter, &f);
    rx.push_back(f);
  }
  void heartbeat(swath_fw_host_state s) {
    swath_fw_host_heartbeat m{static_cast<std::uint8_t>(s)};
    swath_fw_frame f;
    swath_fw_encode_host_heartbeat(&m, swath_fw_counter_tx_next(&hb_ctr), &f);
    rx.push_back(f);
  }
  void rearm() {
    swath_fw_frame f;
    swath_fw_encode_rearm_cmd(swath_fw_counter_tx_next(&rearm_ctr), &f);
    rx.push_back(f);
  }
  // The host's streams for n ms: wheel (l, r) every 50 ms, the tool (on/off, or none) and a
  // heartbeat every 100 ms.
  enum Tool { kNoTool, kOff, kOn };
  void host(std::uint32_t n_ms, std::int16_t l = 0, std::int16_t r = 0, Tool t = kNoTool, bool hb = true) {
    for (std::uint32_t i = 0; i < n_ms; ++i) {
      if (host_ms % 50 == 0) wheel(l, r);
      if (host_ms % 100 == 0 && t != kNoTool) tool_cmd(t == kOn);
      if (host_ms % 100 == 0 && hb) heartbeat(SWATH_FW_HOST_RUNNING);
      ++host_ms;
      run_ms(1);
    }
  }
  // Drive enabled and the tool on: zero commands, off for 0.2 s, then on.
  void tool_on_at(std::int16_t l, std::int16_t r) {
    host(200, l, r, kOff);
    host(200, l, r, kOn);
  }

  int sent(std::uint32_t id) const {
    int n = 0;
    for (const auto& f : tx) n += f.id == id;
    return n;
  }
  const swath_fw_frame* last(std::uint32_t id) const {
    for (auto it = tx.rbegin(); it != tx.rend(); ++it)
      if (it->id == id) return &*it;
    return nullptr;
  }
  swath_fw_fault_fb last_fault() const {
    swath_fw_fault_fb m{};
    std::uint8_t c = 0;
    const swath_fw_frame* f = last(SWATH_FW_ID_FAULT_FB);
    EXPECT_NE(f, nullptr);
    if (f) {
      EXPECT_EQ(swath_fw_decode_fault_fb(f, &m, &c), SWATH_FW_DECODE_OK);
    }
    return m;
  }
  swath_fw_status_fb last_status() const {
    swath_fw_status_fb m{};
    std::uint8_t c = 0;
    const swath_fw_frame* f = last(SWATH_FW_ID_STATUS_FB);
    EXPECT_NE(f, nullptr);
    if (f) {
      EXPECT_EQ(swath_fw_decode_status_fb(f, &m, &c), SWATH_FW_DECODE_OK);
    }
    return m;
  }
  const swath_fw_stats& stats() const { return *swath_fw_get_stats(&fw); }
  bool faulted() const { return swath_fw_faulted(&fw) != 0; }

  std::uint32_t ms;
  std::uint32_t host_ms = 0;
  swath_fw_base fw{};
  swath_fw_config_error init_result = SWATH_FW_CONFIG_OK;
  std::deque<swath_fw_frame> rx;
  std::vector<swath_fw_frame> tx;
  std::int16_t left_mm_s = 99, right_mm_s = 99;
  std::uint32_t ramp_mm_s2 = 0;
  int wheel_calls = 0;
  std::uint8_t tool = 99;
  std::int32_t enc_left = 0, enc_right = 0;
  swath_fw_inputs inputs{};
  swath_fw_power power{};
  std::uint8_t wheel_ctr = 0, tool_ctr = 0, hb_ctr = 0, rearm_ctr = 0;
};

TEST(BaseFirmware, InitHoldsTheOutputsOffAndBootSendsVersionAndBootingFirst) {
  Board b;
  ASSERT_EQ(b.init_result, SWATH_FW_CONFIG_OK);
  EXPECT_EQ(b.left_mm_s, 0);
  EXPECT_EQ(b.right_mm_s, 0);
  EXPECT_EQ(b.tool, 0);
  EXPECT_TRUE(b.tx.empty()) << "init sent a frame before the first poll";
  EXPECT_EQ(swath_fw_state(&b.fw), SWATH_FW_BASE_BOOTING);
  b.boot();
  ASSERT_GE(b.tx.size(), 2u);
  EXPECT_EQ(b.tx[0].id, SWATH_FW_ID_VERSION_FB);
  swath_fw_version_fb v{};
  std::uint8_t c = 9;
  ASSERT_EQ(swath_fw_decode_version_fb(&b.tx[0], &v, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(c, 0);
  EXPECT_EQ(v.fw_major, SWATH_FW_VERSION_MAJOR);
  EXPECT_EQ(v.fw_minor, SWATH_FW_VERSION_MINOR);
  EXPECT_EQ(v.fw_patch, SWATH_FW_VERSION_PATCH);
  EXPECT_EQ(v.protocol_major, 1);
  EXPECT_EQ(v.protocol_minor, 1);
  swath_fw_base_heartbeat hb{};
  ASSERT_EQ(b.tx[1].id, SWATH_FW_ID_BASE_HEARTBEAT);
  ASSERT_EQ(swath_fw_decode_base_heartbeat(&b.tx[1], &hb, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(hb.state, SWATH_FW_BASE_BOOTING);
  EXPECT_EQ(swath_fw_state(&b.fw), SWATH_FW_BASE_ARMED);
  b.run_ms(100);
  ASSERT_EQ(swath_fw_decode_base_heartbeat(b.last(SWATH_FW_ID_BASE_HEARTBEAT), &hb, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(hb.state, SWATH_FW_BASE_ARMED);
  // Each feedback frame at its period: 10 s from boot.
  b.run_ms(9900);
  EXPECT_EQ(b.sent(SWATH_FW_ID_ENCODER_FB), 1001);
  EXPECT_EQ(b.sent(SWATH_FW_ID_STATUS_FB), 201);
  EXPECT_EQ(b.sent(SWATH_FW_ID_BATTERY_FB), 101);
  EXPECT_EQ(b.sent(SWATH_FW_ID_CHARGER_FB), 101);
  EXPECT_EQ(b.sent(SWATH_FW_ID_BASE_HEARTBEAT), 101);
  EXPECT_EQ(b.sent(SWATH_FW_ID_VERSION_FB), 11);
  EXPECT_EQ(b.sent(SWATH_FW_ID_FAULT_FB), 0);
}

TEST(BaseFirmware, AFaultPresentAtBootLatchesAndAHeldResetButtonIsNoPress) {
  Board b;
  b.inputs.estop = 1;
  b.inputs.reset_button = 1;
  b.boot();
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.stats().rearms_refused, 0u) << "a button held at power-up acted as a press";
  EXPECT_EQ(b.last_fault().code, SWATH_FW_CODE_ESTOP);
  b.run_ms(100);
  swath_fw_base_heartbeat hb{};
  std::uint8_t c = 0;
  ASSERT_EQ(swath_fw_decode_base_heartbeat(b.last(SWATH_FW_ID_BASE_HEARTBEAT), &hb, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(hb.state, SWATH_FW_BASE_FAULTED);
}

TEST(BaseFirmware, TheFirstCommandOnlyAnchorsTheCounterAndTheNextIsApplied) {
  Board b;
  b.boot();
  b.wheel(500, 500);
  b.run_ms(1);
  EXPECT_EQ(b.left_mm_s, 0) << "a resync frame was applied";
  EXPECT_EQ(b.stats().resyncs, 1u);
  EXPECT_EQ(b.stats().wheel_cmds_applied, 0u);
  b.run_ms(49);
  b.wheel(500, -400);
  b.run_ms(1);
  EXPECT_EQ(b.left_mm_s, 500);
  EXPECT_EQ(b.right_mm_s, -400);
  EXPECT_EQ(b.ramp_mm_s2, 1500u);
  EXPECT_EQ(b.stats().wheel_cmds_applied, 1u);
}

TEST(BaseFirmware, RepeatedAndJumpedCountersAreRejectedAndReanchor) {
  Board b;
  b.boot();
  b.wheel_at(100, 100, 3);  // resync: anchors on 3
  b.run_ms(50);
  b.wheel_at(200, 200, 4);  // +1: fresh
  b.run_ms(50);
  EXPECT_EQ(b.left_mm_s, 200);
  b.wheel_at(300, 300, 4);  // repeated
  b.run_ms(10);
  EXPECT_EQ(b.left_mm_s, 200);
  EXPECT_EQ(b.stats().counter_errors, 1u);
  b.wheel_at(300, 300, 9);  // +5 (four lost): fresh
  b.run_ms(10);
  EXPECT_EQ(b.left_mm_s, 300);
  b.wheel_at(400, 400, 0);  // +6: stale, re-anchors on 0
  b.run_ms(10);
  EXPECT_EQ(b.left_mm_s, 300);
  EXPECT_EQ(b.stats().counter_errors, 2u);
  b.wheel_at(400, 400, 1);  // +1 from the new anchor: fresh
  b.run_ms(10);
  EXPECT_EQ(b.left_mm_s, 400);
  b.wheel_at(500, 500, 14);  // backwards (13 ahead = 2 behind): stale
  b.run_ms(10);
  EXPECT_EQ(b.left_mm_s, 400);
  EXPECT_EQ(b.stats().counter_errors, 3u);
  EXPECT_EQ(b.stats().wheel_cmds_applied, 3u);
  EXPECT_EQ(b.stats().resyncs, 1u);
  EXPECT_EQ(b.fw.rx_wheel.lost_frames, 4u);
  EXPECT_TRUE(b.last_status().fault_bits & SWATH_FW_FAULT_COUNTER_ERRORS);
  EXPECT_EQ(b.last_status().counter_errors, 3u);
}

// Commands every 50 ms, then one gap: with 1 ms polls the watchdog trips exactly at 200 ms
// after the last fresh command, not at 199.
TEST(BaseFirmware, WatchdogTripsAtItsLimitNotBefore) {
  Board b;
  b.boot();
  b.host(1000, 800, 800);
  ASSERT_EQ(b.left_mm_s, 800);
  b.wheel(800, 800);
  b.run_ms(1);
  const std::uint32_t last_cmd = b.ms;
  b.run_ms(199);
  EXPECT_EQ(b.ms - last_cmd, 199u);
  EXPECT_FALSE(b.faulted()) << "tripped below 200 ms";
  const int status_before = b.sent(SWATH_FW_ID_STATUS_FB);
  b.run_ms(1);
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.stats().watchdog_trips, 1u);
  EXPECT_EQ(b.left_mm_s, 0);
  EXPECT_EQ(b.ramp_mm_s2, 6000u);  // 1.5 m/s stopped in 250 ms
  EXPECT_EQ(b.sent(SWATH_FW_ID_STATUS_FB), status_before + 1) << "no StatusFb at once";
  const swath_fw_fault_fb f = b.last_fault();
  EXPECT_EQ(f.event, SWATH_FW_EVENT_LATCHED);
  EXPECT_EQ(f.code, SWATH_FW_CODE_WATCHDOG);
  EXPECT_EQ(f.latched_bits, SWATH_FW_FAULT_WATCHDOG);
  EXPECT_EQ(f.base_time_ms, static_cast<std::uint16_t>(b.ms));
  // Commands resume: still latched, nothing applied.
  b.host(500, 800, 800);
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.left_mm_s, 0);
  EXPECT_EQ(b.stats().watchdog_trips, 1u);
}

TEST(BaseFirmware, AGapBelowTheWatchdogIsToleratedAndIsNoResync) {
  Board b;
  b.boot();
  b.host(1000, 800, 800);
  const auto resyncs = b.stats().resyncs;
  b.wheel(800, 800);
  b.run_ms(199);
  b.wheel(700, 700);  // 199 ms after the last: fresh, feeds the watchdog
  b.run_ms(1);
  EXPECT_FALSE(b.faulted());
  EXPECT_EQ(b.left_mm_s, 700);
  EXPECT_EQ(b.stats().resyncs, resyncs) << "the command after a tolerated gap was taken as a resync";
  b.run_ms(199);
  EXPECT_FALSE(b.faulted());
}

// After a silence longer than 5 periods (250 ms) the counter cannot prove freshness: the
// frame is a resync and does not feed the watchdog (which tripped anyway).
TEST(BaseFirmware, ACommandAfterTheResyncWindowOnlyReanchors) {
  Board b;
  b.boot();
  b.host(1000, 800, 800);
  b.wheel(800, 800);
  b.run_ms(251);
  EXPECT_TRUE(b.faulted());
  const auto resyncs = b.stats().resyncs;
  b.wheel(800, 800);
  b.run_ms(1);
  EXPECT_EQ(b.stats().resyncs, resyncs + 1);
}

TEST(BaseFirmware, OnlyFreshValidWheelCommandsFeedTheWatchdog) {
  Board b;
  b.boot();
  b.host(500, 500, 500);
  ASSERT_EQ(b.left_mm_s, 500);
  b.wheel(500, 500);
  swath_fw_frame replay = b.rx.back();
  b.run_ms(1);
  const std::uint32_t last_fresh = b.ms;
  std::uint32_t trip = 0;
  for (int i = 0; i < 600 && !trip; ++i) {
    if (i % 20 == 0) {
      b.heartbeat(SWATH_FW_HOST_RUNNING);
      b.tool_cmd(true);
      b.rx.push_back(replay);
      b.wheel(500, 500);
      b.rx.back().data[3] ^= 0x10;  // corrupt: CRC fails
    }
    b.run_ms(1);
    if (b.faulted()) trip = b.ms;
  }
  ASSERT_NE(trip, 0u) << "watchdog fed by something other than a fresh valid command";
  EXPECT_EQ(trip - last_fresh, 200u);
  EXPECT_GE(b.stats().counter_errors, 9u);
  EXPECT_GE(b.stats().crc_errors, 9u);
  EXPECT_EQ(b.last_status().crc_errors, b.stats().crc_errors);
}

TEST(BaseFirmware, OtherNodesFramesAndMalformedFramesChangeNothing) {
  Board b;
  b.boot();
  swath_fw_wheel_cmd m{500, 500};
  swath_fw_frame f;
  swath_fw_encode_wheel_cmd(&m, 0, &f);
  swath_fw_frame ext = f, rtr = f, other = f, short_dlc = f;
  ext.flags = SWATH_FW_FRAME_EXTENDED;
  rtr.flags = SWATH_FW_FRAME_RTR;
  other.id = 0x300;
  short_dlc.dlc = 5;
  for (const auto& g : {ext, rtr, other}) b.rx.push_back(g);
  b.run_ms(1);
  EXPECT_EQ(b.stats().resyncs + b.stats().malformed + b.stats().crc_errors + b.stats().counter_errors, 0u);
  b.rx.push_back(short_dlc);
  b.tool_at(true, 15);  // counter 15: never sent, encoded as 0 by the codec ...
  b.rx.back().data[1] = 15;
  b.rx.back().data[0] = swath_fw_e2e_crc(b.rx.back().id, b.rx.back().data, b.rx.back().dlc);  // ... CRC made right
  b.run_ms(1);
  EXPECT_EQ(b.stats().malformed, 2u);
  EXPECT_EQ(b.stats().resyncs, 0u);
}

struct InputCase {
  const char* what;
  std::uint8_t swath_fw_inputs::*input;
  swath_fw_fault_code code;
  std::uint8_t bit;
};

TEST(BaseFirmware, EveryFaultInputLatchesAtOnceAndOutlivesTheInput) {
  const InputCase cases[] = {{"estop", &swath_fw_inputs::estop, SWATH_FW_CODE_ESTOP, SWATH_FW_FAULT_ESTOP},
                             {"motor", &swath_fw_inputs::motor_fault, SWATH_FW_CODE_MOTOR, SWATH_FW_FAULT_MOTOR},
                             {"lift", &swath_fw_inputs::lift, SWATH_FW_CODE_LIFT, SWATH_FW_FAULT_LIFT_TILT},
                             {"bumper", &swath_fw_inputs::bumper, SWATH_FW_CODE_BUMPER, SWATH_FW_FAULT_BUMPER}};
  for (const InputCase& c : cases) {
    SCOPED_TRACE(c.what);
    Board b;
    b.boot();
    b.tool_on_at(1500, 1500);
    ASSERT_EQ(b.tool, 1);
    ASSERT_EQ(b.left_mm_s, 1500);
    b.set(c.input, true);
    EXPECT_TRUE(b.faulted());  // at once, not at the next poll
    EXPECT_EQ(b.tool, 0);
    EXPECT_EQ(b.left_mm_s, 0);
    EXPECT_EQ(b.ramp_mm_s2, 6000u);
    EXPECT_EQ(b.last_fault().code, c.code);
    EXPECT_TRUE(b.last_status().fault_bits & c.bit);
    b.host(300, 1500, 1500, Board::kOn);
    b.set(c.input, false);
    b.host(500, 1500, 1500, Board::kOn);
    EXPECT_TRUE(b.faulted()) << "the latch cleared itself";
    EXPECT_TRUE(swath_fw_fault_bits(&b.fw) & c.bit);
    EXPECT_EQ(b.tool, 0);
    EXPECT_EQ(b.left_mm_s, 0);
    EXPECT_EQ(b.stats().tool_enables, 1u);
  }
}

TEST(BaseFirmware, TiltLatchesOnlyBeyondTheLimitAndAFailedSensorCountsAsTilted) {
  Board b;
  b.boot();
  b.tilt(450000);  // 0.45 rad: a steep slope, below 30 deg
  b.tilt(-523599);  // exactly the limit
  b.run_ms(100);
  EXPECT_FALSE(b.faulted());
  b.tilt(-530000);
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.last_fault().code, SWATH_FW_CODE_TILT);
  Board broken;
  broken.boot();
  broken.tilt(INT32_MAX);
  EXPECT_TRUE(broken.faulted());
  Board min;
  min.boot();
  min.tilt(INT32_MIN);
  EXPECT_TRUE(min.faulted());
}

// The reset rule, the same for the button and RearmCmd: refused while any fault input is
// present (counted, FaultFb reset_refused with the input), a press (rising edge) not a held
// button, nothing to do when nothing is latched.
TEST(BaseFirmware, AResetClearsTheLatchOnlyWhenNoFaultInputIsPresent) {
  Board b;
  b.boot();
  b.host(500, 500, 500);
  b.set(&swath_fw_inputs::lift, true);
  b.set(&swath_fw_inputs::bumper, true);
  b.set(&swath_fw_inputs::reset_button, true);
  EXPECT_EQ(b.last_fault().event, SWATH_FW_EVENT_RESET_REFUSED);
  EXPECT_EQ(b.last_fault().code, SWATH_FW_CODE_LIFT);
  b.set(&swath_fw_inputs::reset_button, false);
  b.set(&swath_fw_inputs::lift, false);
  b.rearm();
  b.run_ms(1);  // bumper still pressed
  EXPECT_EQ(b.last_fault().code, SWATH_FW_CODE_BUMPER);
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.stats().rearms_refused, 2u);
  b.set(&swath_fw_inputs::reset_button, true);  // refused again (bumper)
  b.set(&swath_fw_inputs::bumper, false);
  b.run_ms(300);  // the button still held: no new press
  EXPECT_TRUE(b.faulted()) << "a held button acted without a new press";
  EXPECT_EQ(b.stats().rearms_refused, 3u);
  b.set(&swath_fw_inputs::reset_button, false);
  b.set(&swath_fw_inputs::reset_button, true);
  EXPECT_FALSE(b.faulted());
  EXPECT_EQ(b.last_fault().event, SWATH_FW_EVENT_CLEARED_BUTTON);
  EXPECT_EQ(b.last_status().faulted, 0);
  EXPECT_EQ(b.last_status().fault_bits & SWATH_FW_FAULT_BITS_LATCHING, 0);
  EXPECT_EQ(b.stats().resets_button, 1u);
  // A RearmCmd with nothing latched does nothing; after a new latch it clears it.
  b.rearm();
  b.run_ms(1);
  EXPECT_EQ(b.stats().resets_cmd, 0u);
  b.set(&swath_fw_inputs::motor_fault, true);
  b.set(&swath_fw_inputs::motor_fault, false);
  b.rearm();
  b.run_ms(1);
  EXPECT_FALSE(b.faulted());
  EXPECT_EQ(b.last_fault().event, SWATH_FW_EVENT_CLEARED_REARM);
  EXPECT_EQ(b.stats().resets_cmd, 1u);
  EXPECT_EQ(b.stats().rearms, 2u);
  // A replayed RearmCmd (the same counter) is refused as a repeat.
  const auto errors = b.stats().counter_errors;
  b.set(&swath_fw_inputs::motor_fault, true);
  b.set(&swath_fw_inputs::motor_fault, false);
  b.rearm_ctr = static_cast<std::uint8_t>((b.rearm_ctr + 14) % 15);
  b.rearm();
  b.run_ms(1);
  EXPECT_TRUE(b.faulted());
  EXPECT_EQ(b.stats().counter_errors, errors + 1);
}

// ISO 13850: the reset starts nothing. A host that keeps asking for 0.8 m/s and the tool on
// across the fault and the reset gets neither until a zero command and a new off -> on.
TEST(BaseFirmware, AResetStartsNeitherWheelsNorTool) {
  Board b;
  b.boot();
  b.tool_on_at(800, 800);
  ASSERT_EQ(b.tool, 1);
  b.set(&swath_fw_inputs::bumper, true);
  b.host(500, 800, 800, Board::kOn);
  b.set(&swath_fw_inputs::bumper, false);
  b.rearm();
  b.host(1000, 800, 800, Board::kOn);
  EXPECT_FALSE(b.faulted());
  EXPECT_EQ(b.left_mm_s, 0);
  EXPECT_EQ(b.tool, 0);
  EXPECT_GE(b.stats().wheel_cmds_before_ack, 19u);
  b.host(200, 0, 0, Board::kOn);  // the host acknowledges the stop
  EXPECT_EQ(b.tool, 0) << "the stored 'on' came back without off -> on";
  b.host(500, 800, 800, Board::kOn);
  EXPECT_EQ(b.left_mm_s, 800);
  EXPECT_EQ(b.tool, 0);
  b.tool_on_at(800, 800);
  EXPECT_EQ(b.tool, 1);
  EXPECT_EQ(b.stats().tool_enables, 2u);
}

TEST(BaseFirmware, ToolNeedsAFreshOffThenAFreshOnWithTheDriveEnabled) {
  Board b;
  b.boot();
  for (int i = 0; i < 1000; ++i) {  // tool and heartbeats, no wheel command: drive not enabled
    if (i % 100 == 0) {
      b.tool_cmd(i >= 300);
      b.heartbeat(SWATH_FW_HOST_RUNNING);
    }
    b.run_ms(1);
  }
  EXPECT_EQ(b.tool, 0);
  b.host_ms = 0;
  b.host(300, 0, 0, Board::kOn);  // wheel commands start
  EXPECT_EQ(b.tool, 1);
  EXPECT_EQ(b.stats().tool_enables, 1u);

  Board c;  // "on" from the first frame: never
  c.boot();
  c.host(1000, 0, 0, Board::kOn);
  EXPECT_EQ(c.tool, 0);
  EXPECT_GE(c.stats().tool_on_ignored, 8u);
}

// Each event that voids the tool request; after it the host goes on sending "on".
TEST(BaseFirmware, ToolRequestIsClearedByEachVoidingEvent) {
  struct Case {
    const char* what;
    void (*event)(Board&);
  };
  const Case cases[] = {
      {"heartbeat starting", [](Board& b) { b.heartbeat(SWATH_FW_HOST_STARTING); }},
      {"heartbeat resync", [](Board& b) { b.host(700, 0, 0, Board::kOn, false); }},
      {"stale tool counter",
       [](Board& b) { b.tool_at(true, static_cast<std::uint8_t>((swath_fw_counter_tx_next(&b.tool_ctr) + 7) % 15)); }},
      {"tool stream resync", [](Board& b) { b.host(700, 0, 0, Board::kNoTool); }},
      {"bumper and reset", [](Board& b) {
         b.set(&swath_fw_inputs::bumper, true);
         b.set(&swath_fw_inputs::bumper, false);
         b.set(&swath_fw_inputs::reset_button, true);
       }}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Board b;
    b.boot();
    b.host(300, 0, 0, Board::kOff);
    b.host(300, 0, 0, Board::kOn);
    ASSERT_EQ(b.tool, 1);
    c.event(b);
    b.host(1000, 0, 0, Board::kOn);
    EXPECT_EQ(b.tool, 0);
    EXPECT_EQ(b.stats().tool_enables, 1u);
    EXPECT_FALSE(b.faulted());
  }
}

TEST(BaseFirmware, ToolGoesOffWithoutAFreshToolCommandForItsTimeout) {
  Board b;
  b.boot();
  b.host(300, 0, 0, Board::kOff);
  b.host(300, 0, 0, Board::kOn);
  ASSERT_EQ(b.tool, 1);
  // The last "on" was sent at host_ms 500 and read at ms 501.
  b.host(401, 0, 0, Board::kNoTool);  // ms 1001: 500 ms after it
  EXPECT_EQ(b.tool, 1) << "off before the tool timeout";
  b.host(1, 0, 0, Board::kNoTool);  // 501 ms
  EXPECT_EQ(b.tool, 0);
}

TEST(BaseFirmware, TelemetryIsScaledAndWrapsAsTheProtocolSays) {
  Board b;
  b.enc_left = 70000;  // low 16 bits: 4464
  b.enc_right = -40000;  // low 16 bits as i16: 25536
  b.power = {26125, -4505, 675, SWATH_FW_CHARGE_CHARGING};
  b.inputs.charger_contact = 1;
  b.boot();
  std::uint8_t c = 0;
  swath_fw_encoder_fb e{};
  ASSERT_EQ(swath_fw_decode_encoder_fb(b.last(SWATH_FW_ID_ENCODER_FB), &e, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(e.left_ticks, 4464);
  EXPECT_EQ(e.right_ticks, 25536);
  swath_fw_battery_fb bat{};
  ASSERT_EQ(swath_fw_decode_battery_fb(b.last(SWATH_FW_ID_BATTERY_FB), &bat, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(bat.voltage_mv, 26125);
  EXPECT_EQ(bat.current_10ma, -451);  // -45.05 rounds away from zero
  EXPECT_EQ(bat.soc_half_pct, 135);  // 67.5 %
  swath_fw_charger_fb chg{};
  ASSERT_EQ(swath_fw_decode_charger_fb(b.last(SWATH_FW_ID_CHARGER_FB), &chg, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(chg.contact, 1);
  EXPECT_EQ(chg.state, SWATH_FW_CHARGE_CHARGING);
  b.power = {65535, 400000, 1200, 7};  // out of the wire's range: saturated
  b.run_ms(100);
  ASSERT_EQ(swath_fw_decode_battery_fb(b.last(SWATH_FW_ID_BATTERY_FB), &bat, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(bat.current_10ma, 32767);
  EXPECT_EQ(bat.soc_half_pct, 200);
  ASSERT_EQ(swath_fw_decode_charger_fb(b.last(SWATH_FW_ID_CHARGER_FB), &chg, &c), SWATH_FW_DECODE_OK);
  EXPECT_EQ(chg.state, SWATH_FW_CHARGE_FAULT);
  b.set(&swath_fw_inputs::estop, true);
  b.set(&swath_fw_inputs::estop, false);
  b.run_ms(50);
  EXPECT_EQ(b.last_status().estop_input, 0);
  EXPECT_TRUE(b.last_status().fault_bits & SWATH_FW_FAULT_ESTOP);  // latched, not pressed
}

// The millisecond clock wraps after 49.7 days: schedules, the watchdog and counters work across it.
TEST(BaseFirmware, TheClockWrapsWithoutAGlitch) {
  Board b(swath_fw_default_config(), 0xFFFFFFFFu - 500u);
  b.boot();
  b.host(1000, 600, 600);
  EXPECT_LT(b.ms, 1000u) << "the clock did not wrap";
  EXPECT_FALSE(b.faulted());
  EXPECT_EQ(b.left_mm_s, 600);
  EXPECT_EQ(b.sent(SWATH_FW_ID_ENCODER_FB), 101);
  b.wheel(600, 600);
  b.run_ms(1);
  b.run_ms(199);
  EXPECT_FALSE(b.faulted());
  b.run_ms(1);
  EXPECT_TRUE(b.faulted());
}

TEST(BaseFirmware, RefusesAConfigurationTheProtocolRulesOut) {
  swath_fw_config c = swath_fw_default_config();
  c.watchdog_timeout_ms = 250;  // not below the 250 ms WheelCmd resync window
  EXPECT_EQ(Board(c).init_result, SWATH_FW_CONFIG_WATCHDOG);
  c.watchdog_timeout_ms = 0;
  EXPECT_EQ(Board(c).init_result, SWATH_FW_CONFIG_WATCHDOG);
  c = swath_fw_default_config();
  c.tool_timeout_ms = 0;
  EXPECT_EQ(Board(c).init_result, SWATH_FW_CONFIG_TIMES);
  c = swath_fw_default_config();
  c.max_tilt_urad = 2000000;
  EXPECT_EQ(Board(c).init_result, SWATH_FW_CONFIG_TILT);
  c = swath_fw_default_config();
  c.max_wheel_speed_mm_s = 40000;
  EXPECT_EQ(Board(c).init_result, SWATH_FW_CONFIG_SPEED);
  swath_fw_base fw;
  swath_fw_hw none{};
  c = swath_fw_default_config();
  EXPECT_EQ(swath_fw_init(&fw, &c, &none), SWATH_FW_CONFIG_HW);
}

}  // namespace
