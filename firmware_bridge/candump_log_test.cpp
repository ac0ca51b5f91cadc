#include "firmware_bridge/candump_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "firmware_bridge/bridge_test_rig.hpp"
#include "firmware_bridge/error_frames.hpp"
#include "firmware_bridge/protocol.hpp"

namespace swath::fw {
namespace {

std::string format(const can_frame& f, std::int64_t t_us, const char* iface = "can0") {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump_line(RxFrame{f, t_us}, iface, buf, sizeof buf);
  return std::string(buf, n);
}

TEST(Candump, FormatsLikeCandump) {
  can_frame f{};
  f.can_id = 0x123;
  f.len = 4;
  const std::uint8_t d[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  std::memcpy(f.data, d, 4);
  EXPECT_EQ(format(f, 1'700'000'000'123'456), "(1700000000.123456) can0 123#DEADBEEF\n");
  f.can_id = 0x1ABCDEF | CAN_EFF_FLAG;
  f.len = 0;
  EXPECT_EQ(format(f, 5), "(0.000005) can0 01ABCDEF#\n");
  f.can_id = 0x7FF | CAN_RTR_FLAG;
  f.len = 2;
  EXPECT_EQ(format(f, 1'000'000), "(1.000000) can0 7FF#R2\n");
  EXPECT_EQ(format(make_bus_off_frame(), 0), "(0.000000) can0 20000040#0000000000000000\n");
}

TEST(Candump, ParseRoundTripsAndRejectsGarbage) {
  const can_frame frames[] = {proto::pack(proto::WheelCmd{-5, 5}, 1),
                              proto::pack(proto::StatusFb{}, 14), make_bus_off_frame()};
  for (const can_frame& f : frames) {
    const std::string line = format(f, 12'345'678'901);
    RxFrame out;
    std::string_view iface;
    ASSERT_TRUE(parse_candump_line(line, out, iface)) << line;
    EXPECT_EQ(iface, "can0");
    EXPECT_EQ(out.rx_time_us, 12'345'678'901);
    EXPECT_EQ(out.frame.can_id, f.can_id);
    EXPECT_EQ(out.frame.len, f.len);
    EXPECT_EQ(0, std::memcmp(out.frame.data, f.data, f.len));
  }
  RxFrame out;
  std::string_view iface;
  EXPECT_TRUE(parse_candump_line("(1.000000) vcan0 00000123#11 T", out, iface));
  EXPECT_EQ(out.frame.can_id, 0x123u | CAN_EFF_FLAG);
  for (const char* bad : {"", "(1.0) can0 123#", "(1.000000)can0 123#", "(1.000000) can0 12#00",
                          "(1.000000) can0 800#00", "(1.000000) can0 123#0", "(x.000000) can0 123#",
                          "(1.000000) can0 123#001122334455667788", "(1.000000) can0 12G#00",
                          "(1.000000) can0 123#R9", "(1.000000) averyveryverylongname 123#"}) {
    EXPECT_FALSE(parse_candump_line(bad, out, iface)) << bad;
  }
}

// A real session's traffic, logged through LoggingTransport, is accepted by two independent
// readers: python3-can's CanutilsLogReader and can-utils' log2asc.
TEST(Candump, IndependentReadersAcceptOurLog) {
  const std::string path = ::testing::TempDir() + "/hcan_candump_" + std::to_string(getpid()) + ".log";
  std::string err;
  std::uint64_t lines = 0;
  {
    auto writer = CandumpWriter::open(path, "can0", &err);
    ASSERT_TRUE(writer) << err;
    testing::Rig rig;
    LoggingTransport logged(*rig.faults, *writer);
    BaseClient client(logged);
    client.set_wheel_speeds(0.2, 0.2);
    for (int i = 0; i < 100; ++i) {
      rig.t_s += 0.01;
      rig.now_us = static_cast<std::int64_t>(rig.t_s * 1e6) + 1'700'000'000'000'000;
      client.step(rig.t_s);
      rig.emulator->step(rig.t_s);
    }
    ASSERT_EQ(rig.base_end->send(make_bus_off_frame()), SendResult::sent);
    client.step(rig.t_s + 0.01);
    writer->flush();
    lines = writer->lines();
  }
  ASSERT_GT(lines, 180u);  // one second: 40 frames sent, 150 received, one error frame

  // Our own reader reads back every line.
  auto reader = CandumpReader::open(path, &err);
  ASSERT_TRUE(reader) << err;
  RxFrame f;
  std::string iface;
  std::uint64_t n = 0, wheel = 0;
  while (reader->next(f, iface)) {
    ++n;
    wheel += f.frame.can_id == proto::kWheelCmdId;
  }
  EXPECT_TRUE(reader->error().empty()) << reader->error();
  EXPECT_EQ(n, lines);
  EXPECT_NEAR(static_cast<double>(wheel), 20, 1);

  ASSERT_EQ(std::system("/usr/bin/python3 -c 'import can' 2>/dev/null"), 0)
      << "python3-can not installed (scripts/install-deps installs it): the independent reader cannot run";
  const std::string py =
      "/usr/bin/python3 -c \"\n"
      "import can\n"
      "msgs = list(can.io.CanutilsLogReader('" + path + "'))\n"
      "w = [m for m in msgs if m.arbitration_id == 0x100 and not m.is_error_frame]\n"
      "e = [m for m in msgs if m.is_extended_id]\n"  // our bus-off error frame

      "print(len(msgs), len(w), w[0].dlc, int(w[0].timestamp), len(e))\n"
      "\" 2>&1";
  FILE* p = popen(py.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = {};
  const std::size_t got = fread(buf, 1, sizeof buf - 1, p);
  EXPECT_EQ(pclose(p), 0) << buf;
  const std::string expect = std::to_string(lines) + " " + std::to_string(wheel) + " 6 1700000000 1\n";
  EXPECT_EQ(std::string(buf, got), expect);

  const std::string asc = path + ".asc";
  const std::string cmd = "log2asc -I " + path + " -O " + asc + " can0 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::FILE* a = std::fopen(asc.c_str(), "r");
  ASSERT_NE(a, nullptr);
  std::uint64_t asc_wheel = 0;
  char line[256];
  while (std::fgets(line, sizeof line, a)) asc_wheel += std::strstr(line, " 100 ") != nullptr;
  std::fclose(a);
  EXPECT_EQ(asc_wheel, wheel);
  std::filesystem::remove(path);
  std::filesystem::remove(asc);
}

// A mission's logged host commands, replayed against a fresh emulator, drive it the same way.
TEST(Candump, ReplayedCommandsDriveAFreshEmulator) {
  const std::string path = ::testing::TempDir() + "/hcan_replay_" + std::to_string(getpid()) + ".log";
  std::string err;
  double speed_recorded = 0;
  {
    auto writer = CandumpWriter::open(path, "can0", &err);
    ASSERT_TRUE(writer) << err;
    testing::Rig rig;
    LoggingTransport logged(*rig.faults, *writer);
    BaseClient client(logged);
    client.set_wheel_speeds(0.7, -0.2);
    for (int i = 0; i < 150; ++i) {
      rig.t_s += 0.01;
      rig.now_us = static_cast<std::int64_t>(std::llround(rig.t_s * 1e6));
      client.step(rig.t_s);
      rig.emulator->step(rig.t_s);
    }
    speed_recorded = rig.emulator->left_speed_mps();
  }
  ASSERT_NEAR(speed_recorded, 0.7, 1e-9);

  auto reader = CandumpReader::open(path, &err);
  ASSERT_TRUE(reader) << err;
  testing::Rig fresh;  // its own client stays idle; only the replayed frames reach the base
  const canid_t host_ids[] = {proto::kWheelCmdId, proto::kToolCmdId, proto::kHostHeartbeatId};
  CandumpReplayer replay(*reader, *fresh.host_end, 10'000, host_ids);  // from the first tick
  for (int i = 0; i < 160; ++i) {
    fresh.t_s += 0.01;
    fresh.now_us = static_cast<std::int64_t>(std::llround(fresh.t_s * 1e6));
    replay.step(fresh.now_us);
    fresh.emulator->step(fresh.t_s);
  }
  EXPECT_TRUE(replay.done());
  EXPECT_NEAR(static_cast<double>(replay.sent()), 1.5 * 40, 3);  // 1.5 s of 20 + 10 + 10 Hz
  EXPECT_TRUE(reader->error().empty()) << reader->error();
  // 0.1 s after the log ends the base is still running on the last replayed command.
  EXPECT_NEAR(fresh.emulator->left_speed_mps(), 0.7, 1e-9);
  EXPECT_NEAR(fresh.emulator->right_speed_mps(), -0.2, 1e-9);
  EXPECT_EQ(fresh.emulator->stats().crc_errors, 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace swath::fw
