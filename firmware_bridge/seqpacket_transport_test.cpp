#include "firmware_bridge/seqpacket_transport.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "firmware_bridge/error_frames.hpp"
#include "firmware_bridge/protocol.hpp"

namespace swath::fw {
namespace {

TEST(SeqpacketTransport, CarriesFramesWithClockTimestamps) {
  std::int64_t sim_us = 5'000'000;
  auto [a, b] = SeqpacketTransport::make_pair([&] { return sim_us; });
  ASSERT_TRUE(a && b);
  const can_frame f = proto::pack(proto::WheelCmd{100, -100}, 3);
  ASSERT_EQ(a->send(f), SendResult::sent);
  sim_us += 1234;
  RxFrame rx;
  ASSERT_EQ(b->receive(rx, 0), RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, f.can_id);
  EXPECT_EQ(rx.frame.len, f.len);
  EXPECT_EQ(0, std::memcmp(rx.frame.data, f.data, f.len));
  EXPECT_EQ(rx.rx_time_us, 5'001'234);
  EXPECT_EQ(b->now_us(), 5'001'234);
  EXPECT_EQ(a->stats().tx_frames, 1u);
  EXPECT_EQ(b->stats().rx_frames, 1u);
  EXPECT_EQ(b->receive(rx, 0), RecvResult::timeout);
}

TEST(SeqpacketTransport, LateFrameIsDroppedNotSent) {
  std::int64_t sim_us = 1'000'000;
  auto [a, b] = SeqpacketTransport::make_pair([&] { return sim_us; });
  const can_frame f = proto::pack(proto::ToolCmd{true}, 0);
  EXPECT_EQ(a->send(f, 999'999), SendResult::late_dropped);
  EXPECT_EQ(a->stats().tx_dropped_deadline, 1u);
  EXPECT_EQ(a->send(f, 1'000'000), SendResult::sent);
  RxFrame rx;
  EXPECT_EQ(b->receive(rx, 0), RecvResult::frame);
  EXPECT_EQ(b->receive(rx, 0), RecvResult::timeout);  // the late one never went out
}

TEST(SeqpacketTransport, FullQueueRetriesThenReportsWouldBlock) {
  auto [a, b] = SeqpacketTransport::make_pair();
  const can_frame f = proto::pack(proto::EncoderFb{}, 0);
  int sent = 0;
  SendResult r = SendResult::sent;
  while ((r = a->send(f)) == SendResult::sent && sent < 100000) ++sent;
  EXPECT_EQ(r, SendResult::would_block);
  EXPECT_GT(sent, 10);
  EXPECT_GT(a->stats().tx_retries, 0u);
  // Draining one frame makes room again.
  RxFrame rx;
  ASSERT_EQ(b->receive(rx, 0), RecvResult::frame);
  EXPECT_EQ(a->send(f), SendResult::sent);
}

TEST(SeqpacketTransport, ErrorFramesUpdateBusState) {
  auto [a, b] = SeqpacketTransport::make_pair();
  RxFrame rx;
  ASSERT_EQ(a->send(make_error_passive_frame()), SendResult::sent);
  ASSERT_EQ(b->receive(rx, 0), RecvResult::error_frame);
  EXPECT_TRUE(b->stats().error_passive);
  ASSERT_EQ(a->send(make_bus_off_frame()), SendResult::sent);
  ASSERT_EQ(a->send(make_tx_timeout_frame()), SendResult::sent);
  ASSERT_EQ(b->receive(rx, 0), RecvResult::error_frame);
  ASSERT_EQ(b->receive(rx, 0), RecvResult::error_frame);
  EXPECT_TRUE(b->stats().bus_off);
  EXPECT_EQ(b->stats().bus_off_events, 1u);
  EXPECT_EQ(b->stats().tx_timeouts, 1u);
  ASSERT_EQ(a->send(make_restarted_frame()), SendResult::sent);
  ASSERT_EQ(b->receive(rx, 0), RecvResult::error_frame);
  EXPECT_FALSE(b->stats().bus_off);
  EXPECT_FALSE(b->stats().error_passive);
  EXPECT_EQ(b->stats().error_frames, 4u);
  EXPECT_EQ(b->stats().rx_frames, 0u);
}

TEST(SeqpacketTransport, TimeoutAndClose) {
  auto [a, b] = SeqpacketTransport::make_pair();
  RxFrame rx;
  const std::int64_t t0 = monotonic_now_us();
  EXPECT_EQ(b->receive(rx, 20'000), RecvResult::timeout);
  EXPECT_GE(monotonic_now_us() - t0, 19'000);
  a.reset();
  EXPECT_EQ(b->receive(rx, 100'000), RecvResult::closed);
  EXPECT_EQ(b->send(proto::pack(proto::ToolCmd{}, 0)), SendResult::error);
}

}  // namespace
}  // namespace swath::fw
