// What the host learns from the base firmware's boot and fault events, end to end (BaseClient,
// SEQPACKET link, BaseEmulator running the C firmware): the version frame, the `booting`
// heartbeat of a (re)started base, and one FaultFb per event with its code.
#include <gtest/gtest.h>

#include "firmware_bridge/bridge_test_rig.hpp"
#include "firmware_bridge/firmware/swath_fw_base.h"

namespace swath::fw {
namespace {

using testing::Rig;

TEST(BaseEvents, TheHostSeesTheBootAndTheFirmwareVersion) {
  Rig rig;
  EXPECT_EQ(rig.emulator->base_state(), proto::BaseState::booting);  // before its first step
  rig.tick();
  rig.tick();  // the client reads what the base sent at its boot
  EXPECT_EQ(rig.client->status().base_state, proto::BaseState::booting);
  const proto::VersionFb& v = rig.client->version().version;
  EXPECT_GE(rig.client->version().rx_t_s, 0.0);
  EXPECT_EQ(v.fw_major, SWATH_FW_VERSION_MAJOR);
  EXPECT_EQ(v.fw_minor, SWATH_FW_VERSION_MINOR);
  EXPECT_EQ(v.fw_patch, SWATH_FW_VERSION_PATCH);
  EXPECT_EQ(v.protocol_major, SWATH_FW_PROTOCOL_MAJOR);
  EXPECT_EQ(v.protocol_minor, SWATH_FW_PROTOCOL_MINOR);
  rig.run_for(0.2);
  EXPECT_EQ(rig.client->status().base_state, proto::BaseState::armed);
  EXPECT_EQ(rig.emulator->base_state(), proto::BaseState::armed);
  rig.run_for(2.0);
  EXPECT_GT(rig.client->version().rx_t_s, 1.9) << "VersionFb is not repeated every second";
  EXPECT_EQ(rig.client->fault_events().received, 0u);
  EXPECT_EQ(rig.client->stats().rx_unknown_id, 0u);
}

TEST(BaseEvents, EachFaultEventReachesTheHostWithItsCode) {
  Rig rig;
  rig.client->set_wheel_speeds(0.5, 0.5);
  rig.run_for(1.0);
  rig.emulator->set_tilt_rad(0.7);
  rig.tick();
  const BaseFaultEvents& e = rig.client->fault_events();
  EXPECT_EQ(e.received, 1u);
  EXPECT_EQ(e.last.event, proto::FaultEvent::latched);
  EXPECT_EQ(e.last.code, proto::FaultCode::tilt);
  EXPECT_EQ(e.last.latched_bits, proto::kFaultLiftTilt);
  EXPECT_TRUE(rig.client->status().faulted);
  rig.client->rearm();  // refused: still tilted
  rig.run_for(0.1);
  EXPECT_EQ(e.received, 2u);
  EXPECT_EQ(e.last.event, proto::FaultEvent::reset_refused);
  EXPECT_EQ(e.last.code, proto::FaultCode::tilt);
  rig.emulator->set_tilt_rad(0.1);
  rig.client->set_wheel_speeds(0.0, 0.0);
  rig.client->rearm();
  rig.run_for(0.1);
  EXPECT_EQ(e.received, 3u);
  EXPECT_EQ(e.last.event, proto::FaultEvent::cleared_rearm);
  EXPECT_EQ(e.last.code, proto::FaultCode::none);
  EXPECT_EQ(e.last.latched_bits, 0);
  EXPECT_FALSE(rig.client->status().faulted);
  // The watchdog: the host's commands stop (the base's frames still arrive: FaultFb is an
  // event and is not repeated; the latch itself stays in the cyclic StatusFb).
  rig.run_for(0.5);
  FaultConfig mute_host;
  mute_host.on_send = true;
  mute_host.silence = true;
  rig.faults->set_config(mute_host);
  rig.run_for(0.5);
  EXPECT_EQ(e.received, 4u);
  EXPECT_EQ(e.last.code, proto::FaultCode::watchdog);
  EXPECT_EQ(rig.emulator->stats().watchdog_trips, 1u);
  EXPECT_TRUE(rig.client->status().fault_bits & proto::kFaultWatchdog);
}

}  // namespace
}  // namespace swath::fw
