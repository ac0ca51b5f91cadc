// Runs on a virtual CAN interface. Where the vcan kernel module is missing (containers, CI
// machines without it) every test here is skipped with the reason.
#include "firmware_bridge/socketcan_transport.hpp"

#include <gtest/gtest.h>
#include <net/if.h>

#include <cstdlib>
#include <cstring>

#include "firmware_bridge/error_frames.hpp"
#include "firmware_bridge/protocol.hpp"

namespace swath::fw {
namespace {

constexpr const char* kIface = "vcan0";

bool vcan_available(std::string& why) {
  if (if_nametoindex(kIface) == 0) {
    // Needs root and the vcan module; harmless to try.
    (void)std::system("ip link add dev vcan0 type vcan 2>/dev/null && ip link set up vcan0 2>/dev/null");
  }
  if (if_nametoindex(kIface) == 0) {
    why = "declared skip (kernel feature vcan): no vcan0 and `ip link add dev vcan0 type vcan` failed (vcan kernel module missing?)";
    return false;
  }
  std::string err;
  const canid_t none[1] = {0x7FF};
  if (!SocketCanTransport::open(kIface, none, &err)) {
    why = "declared skip (kernel feature vcan): cannot open a CAN_RAW socket on vcan0: " + err;
    return false;
  }
  return true;
}

#define SKIP_WITHOUT_VCAN()                              \
  do {                                                   \
    std::string why;                                     \
    if (!vcan_available(why)) GTEST_SKIP() << why;       \
  } while (0)

TEST(SocketCanTransport, OpenFailsCleanlyOnMissingInterface) {
  std::string err;
  const canid_t ids[1] = {0x100};
  EXPECT_EQ(SocketCanTransport::open("nosuchcan9", ids, &err), nullptr);
  EXPECT_NE(err.find("nosuchcan9"), std::string::npos) << err;
}

TEST(SocketCanTransport, ExactIdFiltersAndTimestamps) {
  SKIP_WITHOUT_VCAN();
  std::string err;
  const canid_t rx_ids[1] = {proto::kEncoderId};
  auto rx = SocketCanTransport::open(kIface, rx_ids, &err);
  auto tx = SocketCanTransport::open(kIface, {}, &err);
  ASSERT_TRUE(rx && tx) << err;
  can_frame good = proto::pack(proto::EncoderFb{1, 2, 3}, 0);
  can_frame eff = good;
  eff.can_id = proto::kEncoderId | CAN_EFF_FLAG;
  can_frame rtr = good;
  rtr.can_id |= CAN_RTR_FLAG;
  can_frame other = proto::pack(proto::BatteryFb{}, 0);
  for (const can_frame& f : {eff, rtr, other, good}) ASSERT_EQ(tx->send(f), SendResult::sent);
  RxFrame got;
  const std::int64_t before = monotonic_now_us();
  ASSERT_EQ(rx->receive(got, 200'000), RecvResult::frame);
  EXPECT_EQ(got.frame.can_id, proto::kEncoderId);
  EXPECT_LE(got.rx_time_us, monotonic_now_us());
  EXPECT_GT(got.rx_time_us, before - 1'000'000);
  EXPECT_EQ(rx->receive(got, 20'000), RecvResult::timeout);  // the other three filtered out
}

TEST(SocketCanTransport, ErrorFramesReportBusOff) {
  SKIP_WITHOUT_VCAN();
  std::string err;
  const canid_t rx_ids[1] = {proto::kEncoderId};
  auto rx = SocketCanTransport::open(kIface, rx_ids, &err);
  auto tx = SocketCanTransport::open(kIface, {}, &err);
  ASSERT_TRUE(rx && tx) << err;
  // vcan has no controller; an error frame written to it is looped back to every socket
  // whose CAN_RAW_ERR_FILTER accepts it, which is how a bus-off reaches us on real hardware.
  ASSERT_EQ(tx->send(make_bus_off_frame()), SendResult::sent);
  RxFrame got;
  ASSERT_EQ(rx->receive(got, 200'000), RecvResult::error_frame);
  EXPECT_TRUE(rx->stats().bus_off);
  ASSERT_EQ(tx->send(make_restarted_frame()), SendResult::sent);
  ASSERT_EQ(rx->receive(got, 200'000), RecvResult::error_frame);
  EXPECT_FALSE(rx->stats().bus_off);
}

TEST(SocketCanTransport, LateFrameIsDropped) {
  SKIP_WITHOUT_VCAN();
  std::string err;
  std::int64_t now = 10'000;
  auto tx = SocketCanTransport::open(kIface, {}, &err, [&] { return now; });
  ASSERT_TRUE(tx) << err;
  EXPECT_EQ(tx->send(proto::pack(proto::ToolCmd{}, 0), 9'999), SendResult::late_dropped);
  EXPECT_EQ(tx->stats().tx_dropped_deadline, 1u);
}

}  // namespace
}  // namespace swath::fw
