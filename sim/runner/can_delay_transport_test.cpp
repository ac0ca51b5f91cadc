#include "sim/runner/can_delay_transport.hpp"

#include <gtest/gtest.h>

#include "firmware_bridge/seqpacket_transport.hpp"
#include "sim/runner/safety_stop_tally.hpp"

namespace swath::sim {
namespace {

can_frame frame(std::uint8_t id) {
  can_frame f{};
  f.can_id = id;
  f.len = 1;
  f.data[0] = id;
  return f;
}

// A real SEQPACKET pair on a clock the test sets: a frame sent through the delay reaches the
// far end only once the clock passes its delay, in the order sent; one arriving is handed out
// as late; with no delay frames pass at once.
TEST(CanDelayTransport, HoldsFramesForTheDelayInOrder) {
  std::int64_t now_us = 0;
  auto [near, far] = fw::SeqpacketTransport::make_pair([&now_us] { return now_us; });
  ASSERT_TRUE(near && far);
  CanDelayTransport delay(*near);
  delay.set_delay_s(0.05);
  fw::RxFrame rx;
  ASSERT_EQ(delay.send(frame(1)), fw::SendResult::sent);
  now_us = 20'000;
  ASSERT_EQ(delay.send(frame(2)), fw::SendResult::sent);
  delay.pump();
  EXPECT_EQ(far->receive(rx, 0), fw::RecvResult::timeout) << "frame 1 passed before its 50 ms";
  now_us = 50'000;
  delay.pump();
  ASSERT_EQ(far->receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 1u);
  EXPECT_EQ(far->receive(rx, 0), fw::RecvResult::timeout) << "frame 2 passed before its 50 ms";
  // A shorter delay set now never lets a frame overtake one still held.
  delay.set_delay_s(0.0);
  ASSERT_EQ(delay.send(frame(3)), fw::SendResult::sent);
  EXPECT_EQ(far->receive(rx, 0), fw::RecvResult::timeout);
  now_us = 70'000;
  delay.pump();
  ASSERT_EQ(far->receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 2u);
  ASSERT_EQ(far->receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 3u);
  EXPECT_EQ(delay.frames_delayed(), 3u);
  // Nothing held, no delay: straight through, both ways.
  ASSERT_EQ(delay.send(frame(4)), fw::SendResult::sent);
  ASSERT_EQ(far->receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 4u);
  ASSERT_EQ(far->send(frame(5)), fw::SendResult::sent);
  ASSERT_EQ(delay.receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 5u);
  // Received frames are held too, and stamped when they are handed out.
  delay.set_delay_s(0.1);
  ASSERT_EQ(far->send(frame(6)), fw::SendResult::sent);
  EXPECT_EQ(delay.receive(rx, 0), fw::RecvResult::timeout);
  now_us = 170'000;
  ASSERT_EQ(delay.receive(rx, 0), fw::RecvResult::frame);
  EXPECT_EQ(rx.frame.can_id, 6u);
  EXPECT_EQ(rx.rx_time_us, 170'000);
  EXPECT_EQ(delay.frames_delayed(), 4u);
}

// Stops count once the robot has set off; a stale-sensor stop is one a *_stale fault began or
// joined.
TEST(SafetyStopTally, CountsStopsAfterSettingOffAndTheirFaults) {
  SafetyStopTally t;
  t.on_state("safety_stop", "gnss_stale, lidar_stale");  // the start-up hold
  t.on_state("idle", "");
  t.on_state("undocking", "");
  t.on_state("covering", "");
  t.on_record("/mission/state", R"({"state":"safety_stop","faults":"stop_zone"})");
  t.on_record("/mission/state", R"({"state":"safety_stop","faults":"stop_zone, lidar_stale"})");
  t.on_record("/mission/state", R"({"state":"safety_stop","faults":"lidar_stale"})");
  t.on_record("/goals", R"({"state":"safety_stop","faults":"geofence"})");  // not a state record
  t.on_state("covering", "");
  t.on_state("safety_stop", "estop");
  EXPECT_EQ(t.stops(), 2u);
  EXPECT_EQ(t.stale_sensor_stops(), 1u);
  EXPECT_EQ(t.faults(), (std::vector<std::string>{"estop", "lidar_stale", "stop_zone"}));
  EXPECT_EQ(t.per_stop(), "stop_zone; estop");
}

}  // namespace
}  // namespace swath::sim
