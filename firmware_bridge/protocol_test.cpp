#include "firmware_bridge/protocol.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace swath::fw::proto {
namespace {

TEST(Crc8, J1850CheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc8_j1850({reinterpret_cast<const std::uint8_t*>(s), 9}), 0x4B);
  const std::uint8_t zeros[4] = {0, 0, 0, 0};
  EXPECT_EQ(crc8_j1850(zeros), 0x59);  // AUTOSAR SWS_Crc test vectors
  const std::uint8_t v2[3] = {0xF2, 0x01, 0x83};
  EXPECT_EQ(crc8_j1850(v2), 0x37);
}

TEST(Protocol, WheelCmdRoundTripAndLayout) {
  const can_frame f = pack(WheelCmd{-1234, 567}, 9);
  EXPECT_EQ(f.can_id, kWheelCmdId);
  EXPECT_EQ(f.len, 6);
  EXPECT_EQ(f.data[1], 9);
  EXPECT_EQ(f.data[2], 0x2E);  // -1234 = 0xFB2E, little-endian
  EXPECT_EQ(f.data[3], 0xFB);
  WheelCmd m;
  std::uint8_t c = 99;
  ASSERT_EQ(unpack(f, m, c), DecodeError::ok);
  EXPECT_EQ(m.left_mmps, -1234);
  EXPECT_EQ(m.right_mmps, 567);
  EXPECT_EQ(c, 9);
}

TEST(Protocol, FeedbackRoundTrips) {
  std::uint8_t c = 0;
  EncoderFb e;
  ASSERT_EQ(unpack(pack(EncoderFb{-32768, 32767, 65535}, 14), e, c), DecodeError::ok);
  EXPECT_EQ(e.left_ticks, -32768);
  EXPECT_EQ(e.right_ticks, 32767);
  EXPECT_EQ(e.base_time_ms, 65535);
  EXPECT_EQ(c, 14);

  BatteryFb b;
  ASSERT_EQ(unpack(pack(BatteryFb{25.6789, -7.456, 0.4321}, 3), b, c), DecodeError::ok);
  EXPECT_NEAR(b.voltage_v, 25.679, 1e-9);
  EXPECT_NEAR(b.current_a, -7.46, 1e-9);
  EXPECT_NEAR(b.soc, 0.43, 1e-9);
  // Out-of-range physical values saturate instead of wrapping.
  ASSERT_EQ(unpack(pack(BatteryFb{99.0, 1e6, 1.7}, 3), b, c), DecodeError::ok);
  EXPECT_NEAR(b.voltage_v, 65.535, 1e-9);
  EXPECT_NEAR(b.current_a, 327.67, 1e-9);
  EXPECT_NEAR(b.soc, 1.0, 1e-9);

  ChargerFb ch;
  ASSERT_EQ(unpack(pack(ChargerFb{true, ChargeState::full}, 0), ch, c), DecodeError::ok);
  EXPECT_TRUE(ch.contact);
  EXPECT_EQ(ch.state, ChargeState::full);

  StatusFb s;
  StatusFb in{kFaultWatchdog | kFaultMotor, true, false, true, 700, 65535};
  ASSERT_EQ(unpack(pack(in, 5), s, c), DecodeError::ok);
  EXPECT_EQ(s.fault_bits, kFaultWatchdog | kFaultMotor);
  EXPECT_TRUE(s.faulted);
  EXPECT_FALSE(s.tool_on);
  EXPECT_TRUE(s.estop_input);
  EXPECT_EQ(s.crc_errors, 700);
  EXPECT_EQ(s.counter_errors, 65535);

  // Lift/tilt (bit 5) and bumper (bit 6) travel; bit 7 is reserved.
  ASSERT_EQ(unpack(pack(StatusFb{kFaultLiftTilt | kFaultBumper, true, false, false, 0, 0}, 6), s, c),
            DecodeError::ok);
  EXPECT_EQ(s.fault_bits, kFaultLiftTilt | kFaultBumper);
  can_frame reserved = pack(StatusFb{kFaultBumper, true, false, false, 0, 0}, 7);
  reserved.data[2] |= 0x80;
  reserved.data[0] = e2e_crc(reserved.can_id, reserved.data, reserved.len);
  EXPECT_EQ(unpack(reserved, s, c), DecodeError::bad_value);

  BaseHeartbeat hb;
  ASSERT_EQ(unpack(pack(BaseHeartbeat{BaseState::faulted}, 1), hb, c), DecodeError::ok);
  EXPECT_EQ(hb.state, BaseState::faulted);
  ToolCmd t;
  ASSERT_EQ(unpack(pack(ToolCmd{true}, 2), t, c), DecodeError::ok);
  EXPECT_TRUE(t.on);
  RearmCmd r;
  EXPECT_EQ(unpack(pack(RearmCmd{}, 2), r, c), DecodeError::ok);
  HostHeartbeat h;
  ASSERT_EQ(unpack(pack(HostHeartbeat{HostState::stopping}, 2), h, c), DecodeError::ok);
  EXPECT_EQ(h.state, HostState::stopping);
}

TEST(Protocol, EverySingleBitFlipIsRejected) {
  const std::vector<can_frame> frames = {
      pack(WheelCmd{300, -300}, 4),       pack(ToolCmd{true}, 7),
      pack(EncoderFb{1000, -1000, 42}, 1), pack(BatteryFb{25.0, 3.0, 0.8}, 2),
      pack(StatusFb{kFaultEstop, true, false, true, 1, 2}, 3)};
  for (const can_frame& good : frames) {
    for (unsigned bit = 0; bit < good.len * 8u; ++bit) {
      can_frame f = good;
      f.data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      std::uint8_t c = 0;
      DecodeError e = DecodeError::ok;
      WheelCmd w; ToolCmd t; EncoderFb en; BatteryFb b; StatusFb s;
      switch (f.can_id) {
        case kWheelCmdId: e = unpack(f, w, c); break;
        case kToolCmdId: e = unpack(f, t, c); break;
        case kEncoderId: e = unpack(f, en, c); break;
        case kBatteryId: e = unpack(f, b, c); break;
        case kStatusId: e = unpack(f, s, c); break;
        default: FAIL();
      }
      EXPECT_EQ(e, DecodeError::crc) << "id " << f.can_id << " bit " << bit;
    }
  }
}

TEST(Protocol, HeaderChecks) {
  const can_frame good = pack(WheelCmd{1, 2}, 3);
  WheelCmd m;
  std::uint8_t c = 0;
  can_frame f = good;
  f.len = 8;
  EXPECT_EQ(unpack(f, m, c), DecodeError::wrong_dlc);
  f = good;
  f.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(unpack(f, m, c), DecodeError::wrong_id);
  f = good;
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_EQ(unpack(f, m, c), DecodeError::bad_flags);
  ToolCmd t;
  EXPECT_EQ(unpack(good, t, c), DecodeError::wrong_id);

  // The data id is inside the CRC: the same bytes under another id of equal length fail.
  can_frame tool = pack(ToolCmd{false}, 0);
  tool.can_id = kHostHeartbeatId;
  HostHeartbeat h;
  EXPECT_EQ(unpack(tool, h, c), DecodeError::crc);

  // Counter 15 is never sent; with a matching CRC it is still refused.
  f = good;
  f.data[1] = 15;
  f.data[0] = e2e_crc(f.can_id, f.data, f.len);
  EXPECT_EQ(unpack(f, m, c), DecodeError::counter_range);
  // A field outside its values, with a good CRC.
  can_frame tv = pack(ToolCmd{true}, 1);
  tv.data[2] = 2;
  tv.data[0] = e2e_crc(tv.can_id, tv.data, tv.len);
  EXPECT_EQ(unpack(tv, t, c), DecodeError::bad_value);
}

TEST(CounterChecker, FreshRepeatedStaleAndResync) {
  CounterChecker k(5, 100'000);
  EXPECT_EQ(k.check(3, 0), CounterVerdict::resync);     // first frame
  EXPECT_EQ(k.check(4, 20'000), CounterVerdict::fresh);
  EXPECT_EQ(k.check(4, 40'000), CounterVerdict::repeated);
  EXPECT_EQ(k.check(6, 60'000), CounterVerdict::fresh);  // one lost
  EXPECT_EQ(k.lost_frames(), 1u);
  EXPECT_EQ(k.check(5, 80'000), CounterVerdict::stale);   // went backwards (delta 14)
  EXPECT_EQ(k.check(6, 90'000), CounterVerdict::fresh);   // re-anchored on 5
  // Wrap 14 -> 0.
  CounterChecker w(5, 100'000);
  w.check(13, 0);
  EXPECT_EQ(w.check(14, 1), CounterVerdict::fresh);
  EXPECT_EQ(w.check(0, 2), CounterVerdict::fresh);
  EXPECT_EQ(w.check(6, 3), CounterVerdict::stale);        // jump of 6 > max delta
  // After a silence longer than resync_after any new counter is taken as a resync.
  EXPECT_EQ(w.check(1, 200'000), CounterVerdict::resync);
  EXPECT_EQ(w.check(2, 210'000), CounterVerdict::fresh);
  EXPECT_EQ(w.check(2, 900'000), CounterVerdict::repeated);
}

TEST(CounterSender, RunsZeroToFourteen) {
  CounterSender s;
  for (int i = 0; i < 40; ++i) EXPECT_EQ(s.next(), i % 15);
}

}  // namespace
}  // namespace swath::fw::proto
